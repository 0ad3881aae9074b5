/* PFM as rx_pfm_read sees it (rx_pfm_decode on the file's bytes), then the
 * truth reader's check of a uv map (3 channels, the scene's size, garment
 * x, y, 1 or 0, 0, 0 per pixel). */
#include "fuzz.h"
#include "core/image.h"
#include "io/bundle_decode.h"
#include "io/imageio.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct rx_ctx *ctx = NULL;
	struct rx_image img = {0};
	enum rx_status st;

	if (rx_ctx_create(&ctx) != RX_OK)
		return 0;
	st = rx_pfm_decode(ctx, data, size, "fuzz.pfm", &img);
	fuzz_check_error(ctx, st);
	if (st == RX_OK) {
		if (!img.data || img.type != RX_PIX_F32 || (img.channels != 1 && img.channels != 3))
			abort();
		fuzz_check_error(
		        ctx, st = rx_truth_check_uv(ctx, "fuzz.pfm", &img, img.width, img.height));
		fuzz_check_error(ctx, st = rx_truth_check_uv(ctx, "fuzz.pfm", &img, 512, 424));
	}
	rx_image_free(&img);
	rx_ctx_destroy(ctx);
	return 0;
}
