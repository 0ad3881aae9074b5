/* retex eval as a user meets it: the table on generated t-shirt scenes, the
 * documented JSON, the per-landmark chart as a PNG of the stated size, a
 * --set triple (the same numbers as the scene generated in memory), a scene
 * where every method fails counted rather than dropped, a method that is not
 * built reported by name, and bad options as one line with exit code 2. */
#include <math.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "eval/table.h"
#include "io/imageio.h"
#include "rxtest.h"
#include "rxtest_cli.h"

static double num(const cJSON *o, const char *key)
{
	const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
	return cJSON_IsNumber(v) ? v->valuedouble : NAN;
}

static const cJSON *result(const cJSON *root, const char *type, const char *method)
{
	const cJSON *r;
	cJSON_ArrayForEach(r, cJSON_GetObjectItemCaseSensitive(root, "results"))
	{
		const cJSON *t = cJSON_GetObjectItemCaseSensitive(r, "garment_type"),
		            *m = cJSON_GetObjectItemCaseSensitive(r, "method");
		if (cJSON_IsString(t) && cJSON_IsString(m) && !strcmp(t->valuestring, type) &&
		    !strcmp(m->valuestring, method))
			return r;
	}
	return NULL;
}

static cJSON *run_json(const char *args)
{
	char *out;
	cJSON *j;
	int rc = run(args);

	out = slurp("out", NULL);
	j = out ? cJSON_Parse(out) : NULL;
	RXT_CHECK(rc == 0 && j, "eval %s: rc %d, JSON: %s", args, rc, out ? out : "(none)");
	free(out);
	return j;
}

/* Table row "TYPE METHOD scenes failed n/v mean mse dense inside". */
static int table_row(const char *out, const char *type, const char *method, double v[8])
{
	char pat[128];
	const char *p;
	unsigned long s, f, n, vis;

	snprintf(pat, sizeof(pat), "\n%-11s %-10s ", type, method);
	if (!out || !(p = strstr(out, pat)))
		return -1;
	if (sscanf(p + strlen(pat), "%lu %lu %lu/%lu %lf %lf %lf %lf", &s, &f, &n, &vis, &v[4],
	           &v[5], &v[6], &v[7]) != 8)
		return -1;
	v[0] = (double)s;
	v[1] = (double)f;
	v[2] = (double)n;
	v[3] = (double)vis;
	return 0;
}

static void check_bad(const char *args)
{
	char *err;
	int rc = run(args);

	err = slurp("err", NULL);
	RXT_CHECK(rc == 2 && lines(err) == 1 && err && strstr(err, "retex eval: usage error"),
	          "eval %s: rc %d, one usage line: %s", args, rc, err ? err : "(none)");
	free(err);
}

int main(void)
{
	char args[8192], path[4096];
	struct rx_ctx *ctx = NULL;
	struct rx_image img = {0};
	char *out, *err;
	double geo[8], euc[8];
	cJSON *j;
	const cJSON *r, *sk;

	bin = getenv("RETEX_BIN");
	if (!bin)
		RXT_SKIP("RETEX_BIN not set (run through ctest)");
	RXT_REQUIRE(mkdtemp(tmp) != NULL, "tmpdir");
	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");

	/* The table on two generated scenes. */
	snprintf(args, sizeof(args),
	         "eval --garment-types tshirt --seeds 1-2 --methods geodesic,euclidean --chart "
	         "'%s/chart/lm.png'",
	         tmp);
	{
		int rc = run(args);
		err = slurp("err", NULL);
		RXT_CHECK(rc == 0, "eval table: %s", err ? err : "");
		free(err);
	}
	out = slurp("out", NULL);
	RXT_CHECK(out && strstr(out, "garment") && strstr(out, "mse px^2"), "table header: %s",
	          out ? out : "(none)");
	RXT_CHECK(table_row(out, "tshirt", "geodesic", geo) == 0 &&
	                  table_row(out, "tshirt", "euclidean", euc) == 0,
	          "two rows: %s", out ? out : "(none)");
	RXT_CHECK(geo[0] == 2 && geo[1] == 0 && euc[0] == 2, "2 scenes, none failed");
	/* 16 landmarks per garment; a landmark is measured only when visible */
	RXT_CHECK(geo[2] >= 20 && geo[2] <= geo[3] && geo[3] <= 32, "landmarks %g of %g", geo[2],
	          geo[3]);
	RXT_CHECK(geo[4] > 0.5 && geo[4] < 30 && euc[4] > 0.5 && euc[4] < 30,
	          "mean landmark distance %g, %g px", geo[4], euc[4]);
	/* the mean of squares is at least the square of the mean */
	RXT_CHECK(geo[5] >= geo[4] * geo[4] - 0.1 && euc[5] >= euc[4] * euc[4] - 0.1,
	          "mse %g >= %g^2", geo[5], geo[4]);
	RXT_CHECK(geo[6] > 0 && geo[6] < 100 && geo[7] > 0.7 && geo[7] <= 1, "dense %g, inside %g",
	          geo[6], geo[7]);
	RXT_CHECK(out && strstr(out, "chart/lm.png"), "chart path printed");
	free(out);

	/* The chart: one panel for one garment type, both methods' colours. */
	snprintf(path, sizeof(path), "%s/chart/lm.png", tmp);
	RXT_OK(ctx, rx_png_read(ctx, path, &img));
	RXT_CHECK(img.width == RX_EVAL_CHART_WIDTH && img.height == RX_EVAL_CHART_PANEL_H &&
	                  img.channels == 3,
	          "chart %dx%dx%d", img.width, img.height, img.channels);
	if (img.data && img.channels == 3) {
		size_t blue = 0, orange = 0;
		for (size_t i = 0; i < (size_t)img.width * img.height; i++) {
			const uint8_t *p = (const uint8_t *)img.data + 3 * i;
			blue += p[0] == 31 && p[1] == 119 && p[2] == 180;
			orange += p[0] == 255 && p[1] == 127 && p[2] == 14;
		}
		RXT_CHECK(blue > 2000 && orange > 2000, "bars of both methods: %zu, %zu px", blue,
		          orange);
	}
	rx_image_free(&img);

	/* JSON on one scene: the documented keys, plausible values. */
	snprintf(args, sizeof(args),
	         "eval --garment-types tshirt --seeds 1 --methods geodesic,euclidean --json "
	         "--chart '%s/c1.png'",
	         tmp);
	j = run_json(args);
	RXT_CHECK(cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(j, "results")) == 2,
	          "two results");
	r = result(j, "tshirt", "geodesic");
	RXT_CHECK(r && num(r, "scenes") == 1 && num(r, "landmark_mean_px") > 0.5 &&
	                  num(r, "landmark_mean_px") < 30 &&
	                  num(r, "landmark_mse_px2") >= pow(num(r, "landmark_mean_px"), 2) - 1e-9 &&
	                  num(r, "dense_err_px") > 0 && num(r, "dense_err_px") < 100 &&
	                  num(r, "failed") == 0,
	          "geodesic result keys and values");
	RXT_CHECK(r && cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(r, "per_landmark_px")) ==
	                          16,
	          "16 per-landmark means");
	RXT_CHECK(cJSON_IsString(cJSON_GetObjectItemCaseSensitive(j, "chart")), "chart in JSON");

	/* --set: a written seed-1 scene gives the same numbers; a scene whose mask
	 * is empty fails every method and is counted. */
	snprintf(args, sizeof(args), "synth --garment tshirt --seed 1 -o '%s/good'", tmp);
	RXT_REQUIRE(run(args) == 0, "synth good");
	snprintf(args, sizeof(args), "synth --garment tshirt --seed 2 -o '%s/bad'", tmp);
	RXT_REQUIRE(run(args) == 0, "synth bad");
	snprintf(path, sizeof(path), "%s/bad/scene/mask.png", tmp);
	RXT_OK(ctx, rx_png_read(ctx, path, &img));
	if (img.data) {
		memset(img.data, 0, rx_image_bytes(&img));
		RXT_OK(ctx, rx_png_write(ctx, path, &img));
	}
	rx_image_free(&img);
	snprintf(args, sizeof(args),
	         "eval --set '%s/good' --set '%s/bad' --methods geodesic,euclidean --json --chart "
	         "'%s/c2.png'",
	         tmp, tmp, tmp);
	{
		cJSON *js = run_json(args);
		const cJSON *g = result(js, "tshirt", "geodesic");
		err = slurp("err", NULL);
		RXT_CHECK(g && num(g, "scenes") == 1 && num(g, "failed") == 1,
		          "--set: one measured, one failed");
		RXT_CHECK(g && r &&
		                  fabs(num(g, "landmark_mean_px") - num(r, "landmark_mean_px")) <
		                          1e-9 &&
		                  fabs(num(g, "dense_err_px") - num(r, "dense_err_px")) < 1e-9,
		          "--set seed 1 = generated seed 1");
		RXT_CHECK(cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(js, "failures")) == 2,
		          "a failure per method");
		RXT_CHECK(err && strstr(err, "bad") && strstr(err, "failed"),
		          "failures named on stderr: %s", err ? err : "(none)");
		free(err);
		cJSON_Delete(js);
	}
	/* --photo: a flat photo worn by the synthetic body gets a row of its own;
	 * the written garment photo stands in for a shop's (no files needed). The
	 * same through retex synth --photo: the bundle's image is the photo. */
	snprintf(
	        args, sizeof(args),
	        "eval --garment-types pants --seeds 1 --methods default --json --chart '%s/c3.png' "
	        "--photo '%s/good/garment/image.png:tshirt:along'",
	        tmp, tmp);
	{
		cJSON *js = run_json(args);
		const cJSON *g = result(js, "tshirt photo", "isometric");
		RXT_CHECK(g && num(g, "scenes") == 1 && num(g, "failed") == 0 &&
		                  num(g, "landmark_mean_px") < 40,
		          "--photo: a 'tshirt photo' row by the default (%g px)",
		          g ? num(g, "landmark_mean_px") : -1.0);
		RXT_CHECK(result(js, "pants", "isometric") != NULL,
		          "--photo: beside the procedural rows");
		cJSON_Delete(js);
	}
	snprintf(args, sizeof(args),
	         "synth --garment tshirt --seed 3 --photo '%s/good/garment/image.png' -o '%s/ph'",
	         tmp, tmp);
	RXT_CHECK(run(args) == 0, "synth --photo");
	{
		struct rx_image a = {0}, b = {0};
		snprintf(path, sizeof(path), "%s/ph/garment/image.png", tmp);
		rx_png_read(ctx, path, &a);
		snprintf(path, sizeof(path), "%s/good/garment/image.png", tmp);
		rx_png_read(ctx, path, &b);
		RXT_CHECK(a.data && b.data && rx_image_bytes(&a) == rx_image_bytes(&b) &&
		                  !memcmp(a.data, b.data, rx_image_bytes(&a)),
		          "synth --photo: the garment bundle is the photo");
		rx_image_free(&a);
		rx_image_free(&b);
		rx_ctx_clear_error(ctx);
	}
	cJSON_Delete(j);

	/* cpd: skipped with its reason while it is not built; once it is, a result. */
	snprintf(args, sizeof(args),
	         "eval --garment-types tshirt --seeds 1 --methods geodesic,cpd --json --chart "
	         "'%s/c3.png'",
	         tmp);
	j = run_json(args);
	err = slurp("err", NULL);
	sk = cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(j, "skipped"), 0);
	if (!result(j, "tshirt", "cpd")) {
		const cJSON *m = cJSON_GetObjectItemCaseSensitive(sk, "method");
		RXT_CHECK(cJSON_IsString(m) && !strcmp(m->valuestring, "cpd") &&
		                  cJSON_IsString(cJSON_GetObjectItemCaseSensitive(sk, "reason")),
		          "cpd listed as skipped, with a reason");
		RXT_CHECK(err && strstr(err, "method cpd skipped"), "warning names cpd: %s",
		          err ? err : "(none)");
	}
	RXT_CHECK(result(j, "tshirt", "geodesic") != NULL, "geodesic still measured");
	free(err);
	cJSON_Delete(j);

	/* Bad usage: one line, exit 2, nothing run. */
	check_bad("eval --seeds 5-1");
	check_bad("eval --seeds x");
	check_bad("eval --methods geodesic,foo");
	check_bad("eval --garment-types hat");
	check_bad("eval --chart");
	check_bad("eval --bogus 1");
	check_bad("eval --stop-delta 1");
	check_bad("eval --stop-delta -0.1");
	check_bad("eval --reg-points 3");
	snprintf(args, sizeof(args), "eval --set '%s/nosuch'", tmp);
	check_bad(args);
	snprintf(args, sizeof(args), "eval --set '%s/good' --seeds 1", tmp);
	check_bad(args);

	rx_fs_remove_tree(NULL, tmp);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
