/* PNG (and JPEG) files through OpenCV, with the declared size checked before
 * OpenCV allocates anything. */
#include <stdlib.h>
#include <string.h>

#include "core/cvwrap.h"
#include "core/fs.h"
#include "io/bundle.h"
#include "io/imageio.h"

static uint32_t be32(const uint8_t *p)
{
	return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

static unsigned be16(const uint8_t *p)
{
	return (unsigned)p[0] << 8 | p[1];
}

/* The width and height a JPEG's frame header declares; 0 when none is found
 * before the scan data. */
static int jpeg_size(const uint8_t *b, size_t len, uint32_t *w, uint32_t *h)
{
	size_t i = 2;

	while (i + 4 <= len) {
		unsigned m, seg;
		if (b[i] != 0xFF)
			return 0;
		while (i < len && b[i] == 0xFF)
			i++;
		if (i >= len)
			return 0;
		m = b[i++];
		if (m == 0x01 || (m >= 0xD0 && m <= 0xD8))
			continue; /* markers without a length */
		if (m == 0xD9 || m == 0xDA || i + 2 > len)
			return 0;
		seg = be16(b + i);
		if (seg < 2 || i + seg > len)
			return 0;
		/* SOF0..SOF15 except DHT (C4), JPG (C8) and DAC (CC). */
		if (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC) {
			if (seg < 7)
				return 0;
			*h = be16(b + i + 3);
			*w = be16(b + i + 5);
			return 1;
		}
		i += seg;
	}
	return 0;
}

/* Only PNG and JPEG: OpenCV decodes many more formats, each more code an
 * untrusted file can reach. */
static enum rx_status check_header(struct rx_ctx *ctx, const char *path, const uint8_t *b,
                                   size_t len)
{
	static const uint8_t png_sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
	uint32_t w = 0, h = 0;

	if (len >= 24 && memcmp(b, png_sig, 8) == 0 && memcmp(b + 12, "IHDR", 4) == 0) {
		w = be32(b + 16);
		h = be32(b + 20);
	} else if (len >= 4 && b[0] == 0xFF && b[1] == 0xD8) {
		if (!jpeg_size(b, len, &w, &h))
			return rx_error(ctx, RX_ERR_FORMAT, "%s: JPEG without a frame header",
			                path);
	} else {
		return rx_error(ctx, RX_ERR_FORMAT, "%s: not a PNG or JPEG file", path);
	}
	if (w == 0 || h == 0)
		return rx_error(ctx, RX_ERR_FORMAT, "%s: declares an empty image (%ux%u)", path,
		                (unsigned)w, (unsigned)h);
	if (w > RX_IMAGE_MAX_SIDE || h > RX_IMAGE_MAX_SIDE)
		return rx_error(ctx, RX_ERR_LIMIT,
		                "%s: size %ux%u: each side must be at most %d (RX_IMAGE_MAX_SIDE)",
		                path, (unsigned)w, (unsigned)h, RX_IMAGE_MAX_SIDE);
	if ((uint64_t)w * h > RX_IMAGE_MAX_PIXELS)
		return rx_error(ctx, RX_ERR_LIMIT,
		                "%s: size %ux%u: more than %u pixels (RX_IMAGE_MAX_PIXELS)", path,
		                (unsigned)w, (unsigned)h, RX_IMAGE_MAX_PIXELS);
	return RX_OK;
}

enum rx_status rx_png_decode(struct rx_ctx *ctx, const void *buf, size_t len, const char *what,
                             struct rx_image *out)
{
	enum rx_status st;

	memset(out, 0, sizeof(*out));
	if ((st = check_header(ctx, what, buf, len)) != RX_OK)
		return st;
	return rx_cv_decode(ctx, buf, len, what, out);
}

enum rx_status rx_png_read(struct rx_ctx *ctx, const char *path, struct rx_image *out)
{
	enum rx_status st;
	void *buf = NULL;
	size_t len = 0;

	memset(out, 0, sizeof(*out));
	st = rx_fs_read(ctx, path, RX_IMAGE_FILE_MAX_BYTES, &buf, &len);
	if (st != RX_OK)
		return st;
	st = rx_png_decode(ctx, buf, len, path, out);
	free(buf);
	return st;
}

enum rx_status rx_png_write(struct rx_ctx *ctx, const char *path, const struct rx_image *img)
{
	enum rx_status st;
	void *buf = NULL;
	size_t len = 0;

	st = rx_png_encode(ctx, img, &buf, &len);
	if (st != RX_OK) {
		rx_ctx_prefix_error(ctx, "%s: ", path);
		return st;
	}
	st = rx_fs_write(ctx, path, buf, len);
	free(buf);
	return st;
}
