/* PNG (and JPEG) inputs as the bundle readers see them: the header check
 * (signature, declared size against the limits) and OpenCV's decoder
 * (rx_png_decode, what rx_png_read runs on the file's bytes), then each
 * check a bundle applies to a decoded image: scene colour, depth, IR and
 * mask (type, channels, size), garment photo (to RGB) and garment mask. */
#include "fuzz.h"
#include "core/image.h"
#include "io/bundle_decode.h"
#include "io/imageio.h"

static void check_as(struct rx_ctx *ctx, const struct rx_image *img, enum rx_pixtype type,
                     int channels, int w, int h, int garment)
{
	struct rx_image copy;
	enum rx_status st;

	if (rx_image_alloc(ctx, &copy, img->width, img->height, img->channels, img->type) != RX_OK)
		return;
	memcpy(copy.data, img->data, rx_image_bytes(img));
	st = rx_bundle_check_decoded(ctx, "fuzz.png", type, channels, w, h, "the test says", &copy);
	if (st == RX_OK && garment)
		st = rx_garment_to_rgb(ctx, "fuzz.png", &copy);
	fuzz_check_error(ctx, st);
	if (st == RX_OK && (copy.type != type || (channels && copy.channels != channels) ||
	                    (garment && copy.channels != 3)))
		abort();
	rx_image_free(&copy);
}

/* A PNG header declaring a legal but large image (up to RX_IMAGE_MAX_PIXELS,
 * 2^26) makes the decoder allocate and fill it from a few bytes: correct,
 * but seconds per input and gigabytes under ASan. Such inputs are skipped,
 * except when the size is beyond the limits (the refusal is what to test). */
static int too_slow(const uint8_t *d, size_t n)
{
	uint64_t w, h;

	if (n < 24 || memcmp(d + 1, "PNG", 3) != 0 || memcmp(d + 12, "IHDR", 4) != 0)
		return 0;
	w = (uint64_t)d[16] << 24 | (uint64_t)d[17] << 16 | (uint64_t)d[18] << 8 | d[19];
	h = (uint64_t)d[20] << 24 | (uint64_t)d[21] << 16 | (uint64_t)d[22] << 8 | d[23];
	return w * h > (1u << 22) && w <= RX_IMAGE_MAX_SIDE && h <= RX_IMAGE_MAX_SIDE &&
	       w * h <= RX_IMAGE_MAX_PIXELS;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct rx_ctx *ctx = NULL;
	struct rx_image img = {0};
	enum rx_status st;

	if (too_slow(data, size) || rx_ctx_create(&ctx) != RX_OK)
		return 0;
	st = rx_png_decode(ctx, data, size, "fuzz.png", &img);
	fuzz_check_error(ctx, st);
	if (st == RX_OK) {
		if (!img.data || img.width < 1 || img.height < 1 || img.width > RX_IMAGE_MAX_SIDE ||
		    img.height > RX_IMAGE_MAX_SIDE || img.channels < 1 || img.channels > 4)
			abort();
		check_as(ctx, &img, RX_PIX_U8, 3, img.width, img.height, 0);  /* scene colour */
		check_as(ctx, &img, RX_PIX_U16, 1, img.width, img.height, 0); /* depth, IR */
		check_as(ctx, &img, RX_PIX_U8, 1, 512, 424, 0);               /* scene mask */
		check_as(ctx, &img, RX_PIX_U8, 0, 0, 0, 1);                   /* garment photo */
		check_as(ctx, &img, RX_PIX_U8, 1, img.width, img.height, 0);  /* garment mask */
	}
	rx_image_free(&img);
	rx_ctx_destroy(ctx);
	return 0;
}
