/* The retex command as a user meets it: help, usage errors with exit code
 * 2 and one line, byte-identical synth output for a seed, nothing left
 * behind by a failed write, bench JSON of the documented shape, the demo. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cjson/cJSON.h>

#include "core/fs.h"
#include "core/simd.h"
#include "core/image.h"
#include "io/imageio.h"
#include "rxtest.h"
#include "rxtest_cli.h"

static void same_file(const char *a, const char *b)
{
	size_t na = 0, nb = 0;
	char *x = slurp(a, &na), *y = slurp(b, &nb);
	RXT_CHECK(x && y && na == nb && memcmp(x, y, na) == 0, "%s and %s identical", a, b);
	free(x);
	free(y);
}

int main(void)
{
	char *out, *err;
	char args[4096];
	struct stat sb;

	bin = getenv("RETEX_BIN");
	if (!bin)
		RXT_SKIP("RETEX_BIN not set (run through ctest)");
	RXT_REQUIRE(mkdtemp(tmp) != NULL, "tmpdir");

	RXT_CHECK(run("--help") == 0, "help");
	out = slurp("out", NULL);
	RXT_CHECK(out && strstr(out, "synth") && strstr(out, "bench") &&
	                  strstr(out, "RETEX_CL_DEVICE"),
	          "help lists commands and environment");
	free(out);
	RXT_CHECK(run("synth --help") == 0, "synth help");
	RXT_CHECK(run("nosuch") == 2, "unknown command");

	/* Usage errors: exit 2 and one line naming the problem. */
	RXT_CHECK(run("synth") == 2, "synth without options");
	err = slurp("err", NULL);
	RXT_CHECK(err && lines(err) == 1 && strstr(err, "--garment"), "one line: %s", err);
	free(err);
	snprintf(args, sizeof(args), "synth --garment dress --seed 1 -o '%s/x'", tmp);
	RXT_CHECK(run(args) == 2, "bad garment type");
	snprintf(args, sizeof(args), "synth --garment tshirt --seed -4 -o '%s/x'", tmp);
	RXT_CHECK(run(args) == 2, "negative seed");
	snprintf(args, sizeof(args), "synth --garment tshirt --seed 1 --distance 12 -o '%s/x'",
	         tmp);
	RXT_CHECK(run(args) == 2, "distance out of range");
	err = slurp("err", NULL);
	RXT_CHECK(err && lines(err) == 1 && strstr(err, "distance"), "one line: %s", err);
	free(err);
	snprintf(args, sizeof(args), "%s/x", tmp);
	RXT_CHECK(stat(args, &sb) != 0, "nothing written");

	/* A write that cannot succeed leaves nothing behind. */
	{
		char file[4096];
		snprintf(file, sizeof(file), "%s/plain", tmp);
		RXT_OK(NULL, rx_fs_write(NULL, file, "x", 1));
		snprintf(args, sizeof(args), "synth --garment tshirt --seed 1 -o '%s/plain/out'",
		         tmp);
		RXT_CHECK(run(args) != 0, "output under a regular file fails");
		err = slurp("err", NULL);
		RXT_CHECK(err && lines(err) == 1, "one line: %s", err);
		free(err);
	}

	/* Same seed, same bytes, through the files. */
	for (int i = 0; i < 2; i++) {
		snprintf(args, sizeof(args), "synth --garment longsleeve --seed 5 -o '%s/s%d'", tmp,
		         i);
		RXT_CHECK(run(args) == 0, "synth %d", i);
	}
	{
		static const char *files[] = {"scene/scene.json",  "scene/color.png",
		                              "scene/depth.png",   "scene/ir.png",
		                              "scene/mask.png",    "garment/garment.json",
		                              "garment/image.png", "garment/mask.png",
		                              "truth/truth.json",  "truth/uv.pfm"};
		for (size_t i = 0; i < sizeof(files) / sizeof(files[0]); i++) {
			char a[256], b[256];
			snprintf(a, sizeof(a), "s0/%s", files[i]);
			snprintf(b, sizeof(b), "s1/%s", files[i]);
			same_file(a, b);
		}
	}

	/* --simd: an unknown level is a usage error (2), one the CPU lacks a
	 * device error (3), each with one line; a level it has is reported in
	 * the bench JSON, as RETEX_SIMD's. */
	RXT_CHECK(run("bench synth --json --runs 1 --warmup 0 --simd nope") == 2 &&
	                  (err = slurp("err", NULL)) && strstr(err, "unknown level"),
	          "--simd nope: exit 2 and a message");
	free(err);
	for (int l = 0; l < RX_SIMD_COUNT; l++) {
		const enum rx_simd lv = (enum rx_simd)l;
		int rc;
		snprintf(args, sizeof(args), "bench synth --json --runs 1 --warmup 0 --simd %s",
		         rx_simd_name(lv));
		rc = run(args);
		if (!rx_simd_supported(lv)) {
			RXT_CHECK(rc == 3, "--simd %s on a CPU without it: exit %d, want 3",
			          rx_simd_name(lv), rc);
			continue;
		}
		out = slurp("out", NULL);
		{
			cJSON *j = rc == 0 && out ? cJSON_Parse(out) : NULL;
			cJSON *sv = cJSON_GetObjectItemCaseSensitive(
			        cJSON_GetObjectItemCaseSensitive(j, "device"), "simd");
			RXT_CHECK(cJSON_IsString(sv) && !strcmp(sv->valuestring, rx_simd_name(lv)),
			          "--simd %s: device.simd in the JSON", rx_simd_name(lv));
			cJSON_Delete(j);
		}
		free(out);
	}

	/* Bench JSON has the documented shape. */
	RXT_CHECK(run("bench synth --json --runs 1 --warmup 0") == 0, "bench synth");
	out = slurp("out", NULL);
	{
		cJSON *j = out ? cJSON_Parse(out) : NULL, *res, *dev;
		RXT_CHECK(j != NULL, "bench output is JSON: %s", out ? out : "(none)");
		dev = cJSON_GetObjectItemCaseSensitive(j, "device");
		res = cJSON_GetObjectItemCaseSensitive(j, "results");
		RXT_CHECK(cJSON_IsString(cJSON_GetObjectItemCaseSensitive(j, "bench")), "bench");
		RXT_CHECK(cJSON_IsString(cJSON_GetObjectItemCaseSensitive(dev, "opencl")) &&
		                  cJSON_IsString(cJSON_GetObjectItemCaseSensitive(dev, "vulkan")) &&
		                  cJSON_IsNumber(cJSON_GetObjectItemCaseSensitive(dev, "cpus")) &&
		                  cJSON_IsString(cJSON_GetObjectItemCaseSensitive(dev, "cpu")) &&
		                  cJSON_IsString(cJSON_GetObjectItemCaseSensitive(dev, "simd")),
		          "device");
		RXT_CHECK(cJSON_GetArraySize(res) == 6, "6 results");
		for (int i = 0; i < cJSON_GetArraySize(res); i++) {
			cJSON *r = cJSON_GetArrayItem(res, i);
			cJSON *ms = cJSON_GetObjectItemCaseSensitive(r, "median_ms");
			RXT_CHECK(
			        cJSON_IsString(cJSON_GetObjectItemCaseSensitive(r, "case")) &&
			                cJSON_IsString(
			                        cJSON_GetObjectItemCaseSensitive(r, "impl")) &&
			                cJSON_IsNumber(ms) && ms->valuedouble > 0 &&
			                cJSON_IsNumber(cJSON_GetObjectItemCaseSensitive(r, "runs")),
			        "result %d", i);
		}
		cJSON_Delete(j);
	}
	free(out);
	/* --impl naming none of a stage's implementations: nothing runs, and
	 * nothing after a run is attempted on what did not run. */
	RXT_CHECK(run("bench register --json --runs 1 --warmup 0 --impl nosuch") == 0,
	          "bench register --impl nosuch");
	RXT_CHECK(run("bench synth --json --runs 1 --warmup 0 --impl nosuch") == 0,
	          "bench synth --impl nosuch");
	RXT_CHECK(run("bench nosuch") == 2, "unknown bench");
	RXT_CHECK(run("bench --help") == 0, "bench help");
	out = slurp("out", NULL);
	RXT_CHECK(out && strstr(out, "pipeline"), "bench help lists pipeline");
	free(out);
	RXT_CHECK(run("--help") == 0, "help");
	out = slurp("out", NULL);
	RXT_CHECK(out && strstr(out, "\n  eval "), "help lists eval");
	free(out);

	/* retex map on a written scene: the two files, whole; usage errors. */
	snprintf(args, sizeof(args),
	         "map --scene '%s/s0/scene' --garment '%s/s0/garment' -o '%s/m'", tmp, tmp, tmp);
	{
		int rc = run(args);
		err = slurp("err", NULL);
		RXT_CHECK(rc == 0, "map: %s", err ? err : "");
		free(err);
	}
	{
		char p[4096];
		snprintf(p, sizeof(p), "%s/m/mapping.pfm", tmp);
		RXT_CHECK(stat(p, &sb) == 0 && sb.st_size > 512 * 424 * 12, "mapping.pfm written");
		snprintf(p, sizeof(p), "%s/m/preview.png", tmp);
		RXT_CHECK(stat(p, &sb) == 0, "preview.png written");
	}
	/* retex register on bundles segments them first. */
	snprintf(args, sizeof(args),
	         "register --scene '%s/s0/scene' --garment '%s/s0/garment' --segment -o '%s/r'",
	         tmp, tmp, tmp);
	RXT_CHECK(run(args) == 0, "register on bundles");
	{
		char p[4096];
		snprintf(p, sizeof(p), "%s/r/correspondences.json", tmp);
		RXT_CHECK(stat(p, &sb) == 0 && sb.st_size > 1000, "correspondences.json written");
	}
	snprintf(args, sizeof(args), "map --scene '%s/s0/scene' -o '%s/m2'", tmp, tmp);
	RXT_CHECK(run(args) == 2, "map without --garment");
	snprintf(args, sizeof(args),
	         "map --scene '%s/s0/scene' --garment '%s/s0/garment' --method affine -o '%s/m2'",
	         tmp, tmp, tmp);
	RXT_CHECK(run(args) == 2, "map with an unknown method");
	snprintf(args, sizeof(args),
	         "map --scene '%s/nowhere' --garment '%s/s0/garment' -o '%s/m2'", tmp, tmp, tmp);
	RXT_CHECK(run(args) == 2, "map of a missing scene");
	err = slurp("err", NULL);
	RXT_CHECK(err && lines(err) == 1 && strstr(err, "nowhere"), "one line: %s", err ? err : "");
	free(err);
	snprintf(args, sizeof(args), "%s/m2", tmp);
	RXT_CHECK(stat(args, &sb) != 0, "nothing written on failure");

	snprintf(args, sizeof(args), "demo -o '%s/demo' --render cpu", tmp);
	RXT_CHECK(run(args) == 0, "demo");
	out = slurp("out", NULL);
	RXT_CHECK(out && strstr(out, "sheet.png") && strstr(out, "landmark error") &&
	                  strstr(out, "the paper's geodesic spline"),
	          "demo says: %s", out ? out : "");
	free(out);
	{
		char p[4096];
		snprintf(p, sizeof(p), "%s/demo/sheet.png", tmp);
		RXT_CHECK(stat(p, &sb) == 0 && sb.st_size > 10000, "sheet written");
		snprintf(p, sizeof(p), "%s/demo/longsleeve/retextured.png", tmp);
		RXT_CHECK(stat(p, &sb) == 0, "retextured written");
		/* The last column: the scene in another garment, not its own again. */
		snprintf(p, sizeof(p), "%s/demo/tshirt/other-garment.png", tmp);
		RXT_CHECK(stat(p, &sb) == 0, "another garment written");
		snprintf(p, sizeof(p), "%s/demo/tshirt", tmp);
		{
			struct rx_image a = {0}, b = {0};
			char q[4200];
			snprintf(q, sizeof(q), "%s/retextured.png", p);
			rx_png_read(NULL, q, &a);
			snprintf(q, sizeof(q), "%s/other-garment.png", p);
			rx_png_read(NULL, q, &b);
			RXT_CHECK(a.data && b.data && rx_image_bytes(&a) == rx_image_bytes(&b) &&
			                  memcmp(a.data, b.data, rx_image_bytes(&a)) != 0,
			          "another garment differs from the scene's own");
			rx_image_free(&a);
			rx_image_free(&b);
		}
	}
	rx_fs_remove_tree(NULL, tmp);
	return rxt_done();
}
