/* Portable float maps: "PF"/"Pf", width, height, scale (its sign gives the
 * byte order), one whitespace byte, then float32 rows from the bottom up. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fs.h"
#include "io/bundle.h"
#include "io/imageio.h"

static int is_ws(int c)
{
	return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

/* Skips one or more whitespace bytes; 0 when there are none. */
static int skip_ws(const uint8_t *b, size_t len, size_t *pos)
{
	size_t p = *pos;

	while (p < len && is_ws(b[p]))
		p++;
	if (p == *pos)
		return 0;
	*pos = p;
	return 1;
}

/* A decimal integer without sign; saturates far above any accepted size so
 * a long run of digits cannot overflow. */
static int read_uint(const uint8_t *b, size_t len, size_t *pos, long *out)
{
	size_t p = *pos;
	long v = 0;

	while (p < len && b[p] >= '0' && b[p] <= '9') {
		v = v * 10 + (b[p] - '0');
		if (v > 1000000000L)
			v = 1000000000L;
		p++;
	}
	if (p == *pos)
		return 0;
	*pos = p;
	*out = v;
	return 1;
}

static int read_scale(const uint8_t *b, size_t len, size_t *pos, double *out)
{
	char tok[40];
	size_t n = 0;
	char *end;

	while (*pos + n < len && !is_ws(b[*pos + n])) {
		if (n + 1 >= sizeof(tok))
			return 0;
		tok[n] = (char)b[*pos + n];
		n++;
	}
	tok[n] = '\0';
	/* strtod also takes "inf", "nan" and hex; the format wants a decimal. */
	if (n == 0 || strspn(tok, "0123456789+-.eE") != n)
		return 0;
	*out = strtod(tok, &end);
	if (*end != '\0')
		return 0;
	*pos += n;
	return 1;
}

static uint32_t load32(const uint8_t *p, int little)
{
	if (little)
		return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 |
		       (uint32_t)p[3] << 24;
	return (uint32_t)p[3] | (uint32_t)p[2] << 8 | (uint32_t)p[1] << 16 | (uint32_t)p[0] << 24;
}

enum rx_status rx_pfm_decode(struct rx_ctx *ctx, const void *buf, size_t len, const char *what,
                             struct rx_image *out)
{
	const uint8_t *b = buf;
	enum rx_status st;
	size_t pos = 2, need, row_bytes;
	long w = 0, h = 0;
	double scale = 0;
	int channels, little;

	memset(out, 0, sizeof(*out));
	if (len < 2 || b[0] != 'P' || (b[1] != 'F' && b[1] != 'f'))
		return rx_error(ctx, RX_ERR_FORMAT, "%s: not a PFM file (no \"PF\" or \"Pf\")",
		                what);
	channels = b[1] == 'F' ? 3 : 1;
	if (!skip_ws(b, len, &pos) || !read_uint(b, len, &pos, &w) || !skip_ws(b, len, &pos) ||
	    !read_uint(b, len, &pos, &h))
		return rx_error(ctx, RX_ERR_FORMAT, "%s: PFM header: bad width or height", what);
	if (w < 1 || h < 1)
		return rx_error(ctx, RX_ERR_FORMAT, "%s: PFM header: size %ldx%ld is empty", what,
		                w, h);
	if (w > RX_IMAGE_MAX_SIDE || h > RX_IMAGE_MAX_SIDE)
		return rx_error(ctx, RX_ERR_LIMIT,
		                "%s: PFM header: size %ldx%ld: each side must be at most %d "
		                "(RX_IMAGE_MAX_SIDE)",
		                what, w, h, RX_IMAGE_MAX_SIDE);
	if (!skip_ws(b, len, &pos) || !read_scale(b, len, &pos, &scale))
		return rx_error(ctx, RX_ERR_FORMAT, "%s: PFM header: bad scale", what);
	if (!isfinite(scale) || scale == 0)
		return rx_error(ctx, RX_ERR_FORMAT,
		                "%s: PFM header: scale %g: must be finite and non-zero", what,
		                scale);
	/* Exactly one whitespace byte ends the header; more would be data. */
	if (pos >= len || !is_ws(b[pos]))
		return rx_error(ctx, RX_ERR_FORMAT, "%s: PFM header: no whitespace after the scale",
		                what);
	pos++;
	little = scale < 0;
	if (rx_mul_size((size_t)w, (size_t)channels * 4, &row_bytes) ||
	    rx_mul_size(row_bytes, (size_t)h, &need))
		return rx_error(ctx, RX_ERR_LIMIT, "%s: PFM header: size %ldx%ld overflows", what,
		                w, h);
	/* Checked before allocating, so a short file cannot claim a huge image. */
	if (len - pos != need)
		return rx_error(ctx, RX_ERR_FORMAT,
		                "%s: PFM data is %zu bytes, %ldx%ldx%d needs %zu", what, len - pos,
		                w, h, channels, need);
	/* After the length check, so a short file is reported as short; one
	 * this large is also over RX_IMAGE_FILE_MAX_BYTES when read from disk. */
	if ((uint64_t)w * (uint64_t)h > RX_IMAGE_MAX_PIXELS)
		return rx_error(ctx, RX_ERR_LIMIT,
		                "%s: PFM header: size %ldx%ld: more than %u pixels "
		                "(RX_IMAGE_MAX_PIXELS)",
		                what, w, h, RX_IMAGE_MAX_PIXELS);
	st = rx_image_alloc(ctx, out, (int)w, (int)h, channels, RX_PIX_F32);
	if (st != RX_OK) {
		rx_ctx_prefix_error(ctx, "%s: ", what);
		return st;
	}
	for (long y = 0; y < h; y++) {
		const uint8_t *src = b + pos + (size_t)(h - 1 - y) * row_bytes;
		float *dst = rx_image_f32(out, 0, (int)y);
		for (size_t i = 0; i < (size_t)w * (size_t)channels; i++) {
			uint32_t u = load32(src + 4 * i, little);
			memcpy(&dst[i], &u, 4);
		}
	}
	return RX_OK;
}

enum rx_status rx_pfm_read(struct rx_ctx *ctx, const char *path, struct rx_image *out)
{
	enum rx_status st;
	void *buf = NULL;
	size_t len = 0;

	memset(out, 0, sizeof(*out));
	st = rx_fs_read(ctx, path, RX_IMAGE_FILE_MAX_BYTES, &buf, &len);
	if (st != RX_OK)
		return st;
	st = rx_pfm_decode(ctx, buf, len, path, out);
	free(buf);
	return st;
}

enum rx_status rx_pfm_write(struct rx_ctx *ctx, const char *path, const struct rx_image *img)
{
	enum rx_status st;
	char head[64];
	uint8_t *buf = NULL;
	size_t row_bytes, total;
	int hn;

	if (!img->data || img->type != RX_PIX_F32 || (img->channels != 1 && img->channels != 3) ||
	    img->width < 1 || img->height < 1)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "%s: PFM needs float samples, 1 or 3 channels", path);
	hn = snprintf(head, sizeof(head), "%s\n%d %d\n-1.0\n", img->channels == 3 ? "PF" : "Pf",
	              img->width, img->height);
	row_bytes = (size_t)img->width * (size_t)img->channels * 4;
	total = (size_t)hn + row_bytes * (size_t)img->height;
	buf = rx_alloc_array(1, total);
	if (!buf)
		return rx_error(ctx, RX_ERR_NOMEM, "%s: out of memory for %zu bytes", path, total);
	memcpy(buf, head, (size_t)hn);
	for (int y = 0; y < img->height; y++) {
		uint8_t *dst = buf + hn + (size_t)(img->height - 1 - y) * row_bytes;
		const float *src = rx_image_f32(img, 0, y);
		for (size_t i = 0; i < (size_t)img->width * (size_t)img->channels; i++) {
			uint32_t u;
			memcpy(&u, &src[i], 4);
			dst[4 * i] = (uint8_t)u;
			dst[4 * i + 1] = (uint8_t)(u >> 8);
			dst[4 * i + 2] = (uint8_t)(u >> 16);
			dst[4 * i + 3] = (uint8_t)(u >> 24);
		}
	}
	st = rx_fs_write(ctx, path, buf, total);
	free(buf);
	return st;
}
