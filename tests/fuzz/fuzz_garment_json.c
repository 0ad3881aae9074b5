/* garment.json as rx_garment_read sees it: cJSON, header, type, landmarks
 * and the "image" / "mask" file names (validated, not read). */
#include "fuzz.h"
#include "io/bundle_decode.h"
#include "io/bundle_impl.h"
#include "io/json.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct rx_ctx *ctx = NULL;
	struct rx_garment g;
	cJSON *root = NULL;
	char image[RX_PATH_MAX], mask[RX_PATH_MAX];
	char *text = fuzz_strdup(data, size);
	enum rx_status st;

	memset(&g, 0, sizeof(g));
	if (!text || rx_ctx_create(&ctx) != RX_OK)
		goto out;
	if ((st = rx_json_parse(ctx, "garment.json", text, size, &root)) == RX_OK &&
	    (st = rx_garment_parse_json(ctx, "garment.json", root, &g)) == RX_OK &&
	    (st = rx_json_get_path(ctx, "garment.json", root, NULL, "image", 1,
	                           "/nonexistent-bundle", image, sizeof(image))) == RX_OK)
		st = rx_json_get_path(ctx, "garment.json", root, NULL, "mask", 0,
		                      "/nonexistent-bundle", mask, sizeof(mask));
	fuzz_check_error(ctx, st);
	/* What the reader hands on must be what it promised. */
	if (st == RX_OK && (g.n_landmarks > RX_LANDMARKS_MAX || (g.n_landmarks && !g.landmarks)))
		abort();
out:
	cJSON_Delete(root);
	rx_garment_free(&g);
	rx_ctx_destroy(ctx);
	free(text);
	return 0;
}
