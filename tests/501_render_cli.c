/* retex render and retex bench render as a user meets them: a rendered
 * frame that leaves the non-garment pixels alone, usage and input errors
 * with exit code 2 and one line, bench JSON with both implementations. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include <cjson/cJSON.h>

#include "core/fs.h"
#include "io/bundle.h"
#include "io/imageio.h"
#include "rxtest.h"
#include "rxtest_cli.h"

/* The written frame: the scene's size, identical outside the mask, and
 * changed somewhere inside (a mirrored photo cannot give the same colours). */
static void check_output(struct rx_ctx *ctx, const struct rx_scene *s, const char *name)
{
	struct rx_image img = {0};
	char path[4096];
	size_t outside = 0, inside = 0;

	snprintf(path, sizeof(path), "%s/%s", tmp, name);
	RXT_OK(ctx, rx_png_read(ctx, path, &img));
	if (!img.data)
		return;
	RXT_CHECK(img.width == s->width && img.height == s->height && img.channels == 3, "%s: size",
	          name);
	for (int y = 0; y < s->height && img.width == s->width; y++)
		for (int x = 0; x < s->width; x++) {
			int same =
			        !memcmp(rx_image_u8(&img, x, y), rx_image_u8(&s->color, x, y), 3);
			if (*rx_image_u8(&s->mask, x, y))
				inside += !same;
			else
				outside += !same;
		}
	RXT_CHECK(outside == 0, "%s: %zu pixels outside the garment changed", name, outside);
	RXT_CHECK(inside > 1000, "%s: only %zu garment pixels changed", name, inside);
	rx_image_free(&img);
}

/* The results in the JSON report of `retex ARGS` (with --json), or -1 when
 * it fails or writes no report. */
static int bench_results(const char *args)
{
	char *out;
	cJSON *j;
	int n = -1;

	if (run(args) != 0)
		return -1;
	out = slurp("out", NULL);
	j = out ? cJSON_Parse(out) : NULL;
	if (cJSON_IsArray(cJSON_GetObjectItemCaseSensitive(j, "results")))
		n = cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(j, "results"));
	cJSON_Delete(j);
	free(out);
	return n;
}

int main(void)
{
	struct rx_ctx *ctx = NULL;
	struct rx_scene scene;
	char args[8192], dir[4096];
	char *out, *err;
	int rc;

	bin = getenv("RETEX_BIN");
	if (!bin)
		RXT_SKIP("RETEX_BIN not set (run through ctest)");
	RXT_REQUIRE(mkdtemp(tmp) != NULL, "tmpdir");
	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	memset(&scene, 0, sizeof(scene));
	snprintf(args, sizeof(args), "synth --garment tshirt --seed 4 -o '%s/s'", tmp);
	RXT_REQUIRE(run(args) == 0, "synth");
	snprintf(args, sizeof(args), "synth --garment pants --seed 4 --size 256x212 -o '%s/small'",
	         tmp);
	RXT_REQUIRE(run(args) == 0, "synth small");
	snprintf(dir, sizeof(dir), "%s/s/scene", tmp);
	RXT_OK(ctx, rx_scene_read(ctx, dir, &scene));

	/* The other garment's photo through this scene's mapping (cpu, vulkan). */
	snprintf(args, sizeof(args),
	         "render --scene '%s/s/scene' --garment '%s/small/garment' --mapping "
	         "'%s/s/truth/uv.pfm' -o '%s/cpu.png' --render cpu",
	         tmp, tmp, tmp, tmp);
	RXT_CHECK(run(args) == 0, "render cpu: %s", slurp("err", NULL));
	out = slurp("out", NULL);
	RXT_CHECK(out && strstr(out, "shading IR") && lines(out) == 1, "says: %s", out ? out : "");
	free(out);
	if (scene.color.data)
		check_output(ctx, &scene, "cpu.png");
	snprintf(args, sizeof(args),
	         "render --scene '%s/s/scene' --garment '%s/small/garment' --mapping "
	         "'%s/s/truth/uv.pfm' -o '%s/vk.png' --render vulkan",
	         tmp, tmp, tmp, tmp);
	rc = run(args);
	RXT_CHECK(rc == 0 || rc == 3, "render vulkan: exit %d", rc);
	err = slurp("err", NULL);
	RXT_CHECK(!err || !strstr(err, "validation"), "render vulkan: validation says: %s", err);
	free(err);
	if (rc == 0 && scene.color.data)
		check_output(ctx, &scene, "vk.png");

	/* Usage and input errors: exit 2, one line naming the problem. */
	RXT_CHECK(run("render") == 2, "no options");
	err = slurp("err", NULL);
	RXT_CHECK(err && lines(err) == 1 && strstr(err, "--mapping"), "one line: %s", err);
	free(err);
	snprintf(args, sizeof(args),
	         "render --scene '%s/s/scene' --garment '%s/s/garment' --mapping "
	         "'%s/s/truth/uv.pfm' -o '%s/x.png' --render opencl",
	         tmp, tmp, tmp, tmp);
	RXT_CHECK(run(args) == 2, "--render opencl");
	snprintf(args, sizeof(args),
	         "render --scene '%s/s/scene' --garment '%s/s/garment' --mapping "
	         "'%s/small/truth/uv.pfm' -o '%s/x.png' --render cpu",
	         tmp, tmp, tmp, tmp);
	RXT_CHECK(run(args) == 2, "mapping of another size");
	err = slurp("err", NULL);
	RXT_CHECK(err && lines(err) == 1 && strstr(err, "uv.pfm"), "one line: %s", err);
	free(err);
	snprintf(args, sizeof(args),
	         "render --scene '%s/s/scene' --garment '%s/s/nosuch' --mapping "
	         "'%s/s/truth/uv.pfm' -o '%s/x.png' --render cpu",
	         tmp, tmp, tmp, tmp);
	RXT_CHECK(run(args) == 2, "missing garment");

	/* Bench: case frame512, cpu always, vulkan where there is a device. */
	RXT_CHECK(run("bench render --json --runs 1 --warmup 0") == 0, "bench render");
	out = slurp("out", NULL);
	{
		cJSON *j = out ? cJSON_Parse(out) : NULL;
		cJSON *res = cJSON_GetObjectItemCaseSensitive(j, "results");
		int cpu = 0;
		RXT_CHECK(j != NULL, "bench output is JSON: %s", out ? out : "(none)");
		for (int i = 0; i < cJSON_GetArraySize(res); i++) {
			cJSON *r = cJSON_GetArrayItem(res, i);
			cJSON *c = cJSON_GetObjectItemCaseSensitive(r, "case");
			cJSON *im = cJSON_GetObjectItemCaseSensitive(r, "impl");
			cJSON *ms = cJSON_GetObjectItemCaseSensitive(r, "median_ms");
			cJSON *su = cJSON_GetObjectItemCaseSensitive(r, "setup_ms");
			RXT_CHECK(cJSON_IsString(c) && !strcmp(c->valuestring, "frame512") &&
			                  cJSON_IsString(im) && cJSON_IsNumber(ms) &&
			                  ms->valuedouble > 0 && cJSON_IsNumber(su),
			          "result %d", i);
			cpu += cJSON_IsString(im) && !strcmp(im->valuestring, "cpu");
		}
		RXT_CHECK(cpu == 1 && cJSON_GetArraySize(res) <= 2, "cpu and at most vulkan");
		cJSON_Delete(j);
	}
	free(out);
	/* --impl keeps one implementation's results. */
	RXT_CHECK(run("bench render --json --runs 1 --warmup 0 --impl cpu") == 0, "bench --impl");
	out = slurp("out", NULL);
	{
		cJSON *j = out ? cJSON_Parse(out) : NULL;
		cJSON *res = cJSON_GetObjectItemCaseSensitive(j, "results");
		cJSON *im = cJSON_GetObjectItemCaseSensitive(cJSON_GetArrayItem(res, 0), "impl");
		RXT_CHECK(cJSON_GetArraySize(res) == 1 && cJSON_IsString(im) &&
		                  !strcmp(im->valuestring, "cpu"),
		          "--impl cpu: one cpu result: %s", out ? out : "(none)");
		cJSON_Delete(j);
	}
	free(out);
	RXT_CHECK(bench_results("bench render --json --runs 1 --warmup 0 --impl nosuch") == 0,
	          "--impl nosuch: exit 0 and no results");
	/* --case keeps one case's; a case not in the stage keeps none. min <=
	 * median <= max on every result. */
	RXT_CHECK(run("bench render --json --runs 3 --warmup 0 --impl cpu --case frame512") == 0,
	          "bench --case");
	out = slurp("out", NULL);
	{
		cJSON *j = out ? cJSON_Parse(out) : NULL;
		cJSON *r0 = cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(j, "results"), 0);
		cJSON *lo = cJSON_GetObjectItemCaseSensitive(r0, "min_ms");
		cJSON *me = cJSON_GetObjectItemCaseSensitive(r0, "median_ms");
		cJSON *hi = cJSON_GetObjectItemCaseSensitive(r0, "max_ms");
		cJSON *cpu = cJSON_GetObjectItemCaseSensitive(r0, "cpu_median_ms");
		RXT_CHECK(cJSON_IsNumber(cpu) && cpu->valuedouble > 0, "cpu_median_ms: %s",
		          out ? out : "(none)");
		RXT_CHECK(cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(j, "results")) == 1 &&
		                  cJSON_IsNumber(lo) && cJSON_IsNumber(me) && cJSON_IsNumber(hi) &&
		                  lo->valuedouble <= me->valuedouble &&
		                  me->valuedouble <= hi->valuedouble,
		          "--case frame512: one result, min <= median <= max: %s",
		          out ? out : "(none)");
		cJSON_Delete(j);
	}
	free(out);
	RXT_CHECK(bench_results("bench render --json --runs 1 --warmup 0 --case nosuch") == 0,
	          "--case nosuch: exit 0 and no results");
	RXT_CHECK(run("bench render --case") == 2, "--case without a name");
	RXT_CHECK(run("bench render --impl") == 2, "--impl without a name");
	rx_scene_free(&scene);
	rx_ctx_destroy(ctx);
	rx_fs_remove_tree(NULL, tmp);
	return rxt_done();
}
