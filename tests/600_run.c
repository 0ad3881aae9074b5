/* retex run as a user meets it: one scene, two garments (the scene's work
 * done once), every file written, a report of the documented shape, and on
 * any failure one line, exit code 2 and nothing written. */
#include <string.h>
#include <sys/stat.h>

#include <cjson/cJSON.h>

#include "core/vk.h"
#include "rxtest.h"
#include "rxtest_cli.h"

static int exists(const char *rel)
{
	char p[4096];
	struct stat sb;

	snprintf(p, sizeof(p), "%s/%s", tmp, rel);
	return stat(p, &sb) == 0 && sb.st_size > 0;
}

int main(void)
{
	char args[8192];
	char *out, *err;
	cJSON *j, *g;

	bin = getenv("RETEX_BIN");
	if (!bin)
		RXT_SKIP("RETEX_BIN not set (run through ctest)");
	RXT_REQUIRE(mkdtemp(tmp) != NULL, "tmpdir");
	snprintf(args, sizeof(args), "synth --garment tshirt --seed 7 -o '%s/a'", tmp);
	RXT_REQUIRE(run(args) == 0, "synth a");
	snprintf(args, sizeof(args), "synth --garment tshirt --seed 8 -o '%s/b'", tmp);
	RXT_REQUIRE(run(args) == 0, "synth b");

	snprintf(args, sizeof(args),
	         "run --scene '%s/a/scene' --garment '%s/a/garment' --garment '%s/b/garment' -o "
	         "'%s/res' --render cpu --debug",
	         tmp, tmp, tmp, tmp);
	RXT_CHECK(run(args) == 0, "run: %s", (err = slurp("err", NULL)) ? err : "");
	RXT_CHECK(exists("res/1-garment/retextured.png") && exists("res/1-garment/mapping.pfm") &&
	                  exists("res/2-garment/retextured.png") &&
	                  exists("res/2-garment/correspondences.png") &&
	                  exists("res/2-garment/preview.png") &&
	                  exists("res/2-garment/geodesic.png") && exists("res/report.json"),
	          "every file");
	out = slurp("res/report.json", NULL);
	j = out ? cJSON_Parse(out) : NULL;
	g = cJSON_GetObjectItemCaseSensitive(j, "garments");
	RXT_CHECK(cJSON_GetArraySize(g) == 2, "two garments in the report");
	RXT_CHECK(cJSON_IsObject(cJSON_GetObjectItemCaseSensitive(j, "stages_ms")) &&
	                  cJSON_IsObject(cJSON_GetObjectItemCaseSensitive(j, "devices")) &&
	                  cJSON_IsObject(cJSON_GetObjectItemCaseSensitive(j, "params")) &&
	                  cJSON_IsArray(cJSON_GetObjectItemCaseSensitive(j, "warnings")),
	          "report sections");
	for (int i = 0; i < cJSON_GetArraySize(g); i++) {
		cJSON *e = cJSON_GetArrayItem(g, i);
		cJSON *in = cJSON_GetObjectItemCaseSensitive(e, "mapped_inside_garment");
		RXT_CHECK(cJSON_IsNumber(in) && in->valuedouble > 0.9, "garment %d mostly inside",
		          i);
		RXT_CHECK(cJSON_IsObject(cJSON_GetObjectItemCaseSensitive(e, "stages_ms")),
		          "garment %d times", i);
	}
	cJSON_Delete(j);
	free(out);
	/* Two garments go side by side on two CPUs; each result is what a run
	 * with that garment alone gives, byte for byte. */
	snprintf(args, sizeof(args),
	         "run --scene '%s/a/scene' --garment '%s/b/garment' -o '%s/single' --render cpu",
	         tmp, tmp, tmp);
	RXT_CHECK(run(args) == 0, "run with garment b alone");
	{
		const char *files[] = {"retextured.png", "mapping.pfm"};
		for (int f = 0; f < 2; f++) {
			char pa[256], pb[256];
			size_t n1 = 0, n2 = 0;
			char *a, *b;
			snprintf(pa, sizeof(pa), "res/2-garment/%s", files[f]);
			snprintf(pb, sizeof(pb), "single/%s", files[f]);
			a = slurp(pa, &n1);
			b = slurp(pb, &n2);
			RXT_CHECK(a && b && n1 == n2 && memcmp(a, b, n1) == 0,
			          "%s: the catalogue's second garment as it is alone", files[f]);
			free(a);
			free(b);
		}
	}

	/* No --render: the pipeline's rule (docs/render.md), Vulkan only on a
	 * GPU, reported with its reason. What this machine should pick is read
	 * off the Vulkan device this process opens (the same RETEX_VK_DEVICE). */
	snprintf(args, sizeof(args),
	         "run --scene '%s/a/scene' --garment '%s/a/garment' -o '%s/auto'", tmp, tmp, tmp);
	{
		int rc = run(args);
		char *msg = slurp("err", NULL);
		RXT_CHECK(rc == 0, "run, renderer by the rule: %s", msg ? msg : "");
		free(msg);
	}
	{
		struct rx_ctx *vctx = NULL;
		struct rx_vk *vk = NULL;
		int gpu = 0, have = 0;
		cJSON *d, *r, *why;

		if (rx_ctx_create(&vctx) == RX_OK && rx_vk_get(vctx, &vk) == RX_OK) {
			have = 1;
			gpu = rx_vk_info(vk)->type != VK_PHYSICAL_DEVICE_TYPE_CPU;
		}
		rx_ctx_destroy(vctx);
		out = slurp("auto/report.json", NULL);
		j = out ? cJSON_Parse(out) : NULL;
		d = cJSON_GetObjectItemCaseSensitive(j, "devices");
		r = cJSON_GetObjectItemCaseSensitive(d, "render");
		why = cJSON_GetObjectItemCaseSensitive(d, "render_rule");
		printf("auto renderer: %s (%s)\n", cJSON_IsString(r) ? r->valuestring : "?",
		       cJSON_IsString(why) ? why->valuestring : "?");
		RXT_CHECK(cJSON_IsString(r) && !strcmp(r->valuestring, gpu ? "vulkan" : "cpu"),
		          "auto picks %s (Vulkan device: %s)", gpu ? "vulkan" : "cpu",
		          !have ? "none"
		          : gpu ? "a GPU"
		                : "a CPU device");
		RXT_CHECK(cJSON_IsString(why) && !strncmp(why->valuestring, "auto: ", 6),
		          "the rule is reported");
		cJSON_Delete(j);
		free(out);
	}

	/* The video case: a frame read from a recording gives what the same frame
	 * captured into a bundle gives. */
	snprintf(args, sizeof(args),
	         "synth --garment tshirt --seed 4 --size 256x212 --oni '%s/rec.oni' --frames 2",
	         tmp);
	RXT_REQUIRE(run(args) == 0, "synth --oni");
	snprintf(args, sizeof(args), "capture --oni '%s/rec.oni' --frame 1 -o '%s/cap'", tmp, tmp);
	RXT_REQUIRE(run(args) == 0, "capture");
	snprintf(args, sizeof(args),
	         "run --oni '%s/rec.oni' --frames 1-1 --garment '%s/a/garment' -o '%s/v1' --render "
	         "cpu",
	         tmp, tmp, tmp);
	RXT_CHECK(run(args) == 0, "run --oni: %s", (err = slurp("err", NULL)) ? err : "");
	snprintf(args, sizeof(args),
	         "run --scene '%s/cap' --garment '%s/a/garment' -o '%s/v2' --render cpu", tmp, tmp,
	         tmp);
	RXT_CHECK(run(args) == 0, "run on the captured frame");
	{
		size_t n1 = 0, n2 = 0;
		char *a = slurp("v1/frame-00001/retextured.png", &n1),
		     *b = slurp("v2/retextured.png", &n2);
		RXT_CHECK(a && b && n1 == n2 && memcmp(a, b, n1) == 0, "same result from both");
		free(a);
		free(b);
		a = slurp("v1/frame-00001/mapping.pfm", &n1);
		b = slurp("v2/mapping.pfm", &n2);
		RXT_CHECK(a && b && n1 == n2 && memcmp(a, b, n1) == 0, "same mapping from both");
		free(a);
		free(b);
	}
	snprintf(args, sizeof(args),
	         "run --oni '%s/rec.oni' --frames 1-5 --garment '%s/a/garment' -o '%s/v3' --render "
	         "cpu",
	         tmp, tmp, tmp);
	RXT_CHECK(run(args) == 2, "frames past the end");

	/* Failures: one line, exit 2, no output folder. */
	snprintf(args, sizeof(args),
	         "run --scene '%s/a/scene' --garment '%s/a/garment' --garment '%s/nowhere' -o "
	         "'%s/bad' --render cpu",
	         tmp, tmp, tmp, tmp);
	RXT_CHECK(run(args) == 2, "a missing garment");
	err = slurp("err", NULL);
	RXT_CHECK(err && lines(err) == 1 && strstr(err, "nowhere"), "one line: %s", err ? err : "");
	free(err);
	RXT_CHECK(!exists("bad/report.json") && !exists("bad/1-garment/retextured.png"),
	          "nothing written");
	snprintf(args, sizeof(args),
	         "run --scene '%s/a/scene' --garment '%s/a/garment' -o '%s/c' "
	         "--method bogus",
	         tmp, tmp, tmp);
	RXT_CHECK(run(args) == 2, "an unknown method is a usage error");
	snprintf(args, sizeof(args), "run --scene '%s/a/scene' -o '%s/c'", tmp, tmp);
	RXT_CHECK(run(args) == 2, "no garment");
	rx_fs_remove_tree(NULL, tmp);
	return rxt_done();
}
