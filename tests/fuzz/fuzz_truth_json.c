/* truth.json as rx_truth_read sees it: cJSON, header, landmarks (required,
 * visible 0/1) and the "uv" file name (validated, not read). */
#include "fuzz.h"
#include "io/bundle_decode.h"
#include "io/bundle_impl.h"
#include "io/json.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct rx_ctx *ctx = NULL;
	struct rx_truth t;
	cJSON *root = NULL;
	char uv[RX_PATH_MAX];
	char *text = fuzz_strdup(data, size);
	enum rx_status st;

	memset(&t, 0, sizeof(t));
	if (!text || rx_ctx_create(&ctx) != RX_OK)
		goto out;
	if ((st = rx_json_parse(ctx, "truth.json", text, size, &root)) == RX_OK &&
	    (st = rx_truth_parse_json(ctx, "truth.json", root, &t)) == RX_OK)
		st = rx_json_get_path(ctx, "truth.json", root, NULL, "uv", 1, "/nonexistent-bundle",
		                      uv, sizeof(uv));
	fuzz_check_error(ctx, st);
	if (st == RX_OK) {
		if (t.n_landmarks > RX_LANDMARKS_MAX || (t.n_landmarks && !t.landmarks))
			abort();
		for (size_t i = 0; i < t.n_landmarks; i++)
			if (t.landmarks[i][2] != 0 && t.landmarks[i][2] != 1)
				abort();
	}
out:
	cJSON_Delete(root);
	rx_truth_free(&t);
	rx_ctx_destroy(ctx);
	free(text);
	return 0;
}
