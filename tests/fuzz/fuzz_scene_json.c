/* scene.json as rx_scene_read sees it: cJSON, the header and field checks,
 * and the file names in "files" (checked against a bundle folder that does
 * not exist: the names are validated, no image is read). */
#include "fuzz.h"
#include "io/bundle_decode.h"
#include "io/bundle_impl.h"
#include "io/json.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static const struct {
		const char *key;
		int required;
	} files[4] = {{"color", 1}, {"depth", 1}, {"ir", 0}, {"mask", 0}};
	struct rx_ctx *ctx = NULL;
	struct rx_scene s;
	cJSON *root = NULL;
	const cJSON *fo;
	char path[RX_PATH_MAX];
	char *text = fuzz_strdup(data, size);
	enum rx_status st;

	memset(&s, 0, sizeof(s));
	if (!text || rx_ctx_create(&ctx) != RX_OK)
		goto out;
	if ((st = rx_json_parse(ctx, "scene.json", text, size, &root)) == RX_OK &&
	    (st = rx_scene_parse_json(ctx, "scene.json", root, &s)) == RX_OK &&
	    (st = rx_json_get(ctx, "scene.json", root, NULL, "files", cJSON_Object, 1, &fo)) ==
	            RX_OK)
		for (int i = 0; i < 4 && st == RX_OK; i++)
			st = rx_json_get_path(ctx, "scene.json", fo, "files", files[i].key,
			                      files[i].required, "/nonexistent-bundle", path,
			                      sizeof(path));
	fuzz_check_error(ctx, st);
out:
	cJSON_Delete(root);
	rx_scene_free(&s);
	rx_ctx_destroy(ctx);
	free(text);
	return 0;
}
