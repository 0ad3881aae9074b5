/* retex register on contour files: the pairs it writes against the known
 * warp, the picture, and bad input with exit code 2 and one line. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include <cjson/cJSON.h>

#include "core/fs.h"
#include "bench/reg_shapes.h"
#include "rxtest.h"

static char tmp[] = "/tmp/rx063.XXXXXX";
static const char *bin;

/* The scene and garment pixel frames of the shirt space. */
static void scene_px(const double q[2], double out[2])
{
	out[0] = 100 + 300 * q[0];
	out[1] = 50 + 400 * q[1];
}
static void garment_px(const double q[2], double out[2])
{
	out[0] = 20 + 520 * q[0];
	out[1] = 30 + 610 * q[1];
}

static int run(const char *args)
{
	char cmd[8192];
	int rc;

	snprintf(cmd, sizeof(cmd), "'%s' register %s >'%s/out' 2>'%s/err'", bin, args, tmp, tmp);
	rc = system(cmd);
	return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

static void write_text(const char *name, const char *text)
{
	char path[4096];

	snprintf(path, sizeof(path), "%s/%s", tmp, name);
	RXT_OK((struct rx_ctx *)NULL, rx_fs_write(NULL, path, text, strlen(text)));
}

static void write_contour(const char *name, size_t n, double phase, int garment)
{
	size_t cap = 64 + n * 64, len = 0;
	char *s = malloc(cap);

	RXT_CHECK(s != NULL, "memory");
	if (!s)
		return;
	len += (size_t)snprintf(s + len, cap - len, "{\"points\": [");
	for (size_t i = 0; i < n; i++) {
		double q[2], p[2];
		shirt_at((i + phase) * shirt_length() / n, q);
		if (garment) {
			known_warp(q, q);
			garment_px(q, p);
		} else {
			scene_px(q, p);
		}
		len += (size_t)snprintf(s + len, cap - len, "%s[%.17g, %.17g]", i ? ", " : "", p[0],
		                        p[1]);
	}
	snprintf(s + len, cap - len, "]}\n");
	write_text(name, s);
	free(s);
}

static void check_output(void)
{
	char path[4096];
	void *buf = NULL;
	size_t len = 0;
	cJSON *root = NULL, *sc, *ga;
	double mean = 0, worst = 0;
	int n = 0;

	snprintf(path, sizeof(path), "%s/res/correspondences.json", tmp);
	RXT_OK((struct rx_ctx *)NULL, rx_fs_read(NULL, path, 1u << 24, &buf, &len));
	root = buf ? cJSON_Parse(buf) : NULL;
	sc = cJSON_GetObjectItemCaseSensitive(root, "scene");
	ga = cJSON_GetObjectItemCaseSensitive(root, "garment");
	RXT_CHECK(cJSON_GetArraySize(sc) == 120 && cJSON_GetArraySize(ga) == 120,
	          "120 pairs: %d, %d", cJSON_GetArraySize(sc), cJSON_GetArraySize(ga));
	for (int j = 0; j < cJSON_GetArraySize(sc) && j < cJSON_GetArraySize(ga); j++) {
		cJSON *s = cJSON_GetArrayItem(sc, j), *g = cJSON_GetArrayItem(ga, j);
		double q[2], want[2], got[2];
		/* Back to shirt space, through the known warp, into garment pixels. */
		q[0] = (cJSON_GetArrayItem(s, 0)->valuedouble - 100) / 300;
		q[1] = (cJSON_GetArrayItem(s, 1)->valuedouble - 50) / 400;
		known_warp(q, q);
		garment_px(q, want);
		got[0] = cJSON_GetArrayItem(g, 0)->valuedouble;
		got[1] = cJSON_GetArrayItem(g, 1)->valuedouble;
		mean += hypot(got[0] - want[0], got[1] - want[1]);
		worst = fmax(worst, hypot(got[0] - want[0], got[1] - want[1]));
		n++;
	}
	mean /= n ? n : 1;
	fprintf(stderr, "cli pairs: mean err %.3f px, max %.3f px (garment ~520x610 px)\n", mean,
	        worst);
	/* Both contours are resampled uniformly in their own pixel arc length
	 * here, so point densities do not follow the warp and the mixtures pull
	 * points along the contour a little (~0.25% of the garment's size,
	 * against ~0.04% when the target sampling follows the warp, as in
	 * 062): allow 0.5% on average, 2% at worst. */
	RXT_CHECK(n == 120 && mean <= 3.0 && worst <= 12.0, "pairs vs truth: mean %g, max %g px",
	          mean, worst);
	cJSON_Delete(root);
	free(buf);
	snprintf(path, sizeof(path), "%s/res/correspondences.png", tmp);
	buf = NULL;
	RXT_CHECK(rx_fs_read(NULL, path, 1u << 24, &buf, &len) == RX_OK && len > 1000 &&
	                  !memcmp(buf, "\x89PNG", 4),
	          "a PNG picture: %zu bytes", len);
	free(buf);
}

static void check_bad(const char *what, const char *args, const char *needle)
{
	char path[4096];
	void *err = NULL;
	size_t len = 0;
	int rc = run(args);

	snprintf(path, sizeof(path), "%s/err", tmp);
	rx_fs_read(NULL, path, 1u << 20, &err, &len);
	RXT_CHECK(rc == 2 && err && strstr(err, needle), "%s: exit %d, stderr: %s", what, rc,
	          err ? (char *)err : "");
	free(err);
}

int main(void)
{
	char args[8192];

	bin = getenv("RETEX_BIN");
	if (!bin)
		RXT_SKIP("RETEX_BIN is not set (run through ctest)");
	RXT_REQUIRE(mkdtemp(tmp) != NULL, "temporary folder");
	write_contour("scene.json", 400, 0.0, 0);
	write_contour("garment.json", 700, 0.37, 1);
	snprintf(args, sizeof(args),
	         "--scene-contour '%s/scene.json' --garment-contour '%s/garment.json' -o '%s/res'",
	         tmp, tmp, tmp);
	if (run(args) != 0) {
		char path[4096];
		void *err = NULL;
		size_t len;
		snprintf(path, sizeof(path), "%s/err", tmp);
		rx_fs_read(NULL, path, 1u << 20, &err, &len);
		RXT_CHECK(0, "register runs: %s", err ? (char *)err : "");
		free(err);
	}
	check_output();
	/* The same through OpenCL, where there is a device: the same pairs (the
	 * checks above apply to its output too). */
	snprintf(args, sizeof(args),
	         "--scene-contour '%s/scene.json' --garment-contour '%s/garment.json' -o '%s/res' "
	         "--impl opencl",
	         tmp, tmp, tmp);
	{
		int rc = run(args);
		if (rc == 3)
			fprintf(stderr, "SKIP --impl opencl: no usable OpenCL device\n");
		else {
			RXT_CHECK(rc == 0, "register --impl opencl: exit %d", rc);
			check_output();
		}
	}

	write_text("few.json", "{\"points\": [[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 2]]}\n");
	write_text("bad.json", "{\"points\": [[0, 0], [1, \"x\"]]}\n");
	write_text("broken.json", "{\"points\": [[0, 0],\n");
	snprintf(args, sizeof(args),
	         "--scene-contour '%s/none.json' --garment-contour '%s/garment.json' -o '%s/o2'",
	         tmp, tmp, tmp);
	check_bad("missing file", args, "none.json");
	snprintf(args, sizeof(args),
	         "--scene-contour '%s/bad.json' --garment-contour '%s/garment.json' -o '%s/o2'",
	         tmp, tmp, tmp);
	check_bad("not a number", args, "points[1]");
	snprintf(args, sizeof(args),
	         "--scene-contour '%s/scene.json' --garment-contour '%s/broken.json' -o '%s/o2'",
	         tmp, tmp, tmp);
	check_bad("syntax error", args, "broken.json: line 2");
	snprintf(args, sizeof(args),
	         "--scene-contour '%s/few.json' --garment-contour '%s/garment.json' -o '%s/o2' "
	         "--reg-points 5",
	         tmp, tmp, tmp);
	check_bad("too few registration points", args, "--reg-points");
	snprintf(args, sizeof(args),
	         "--scene-contour '%s/scene.json' --garment-contour '%s/garment.json' -o '%s/o2' "
	         "--stop-delta -1",
	         tmp, tmp, tmp);
	check_bad("negative --stop-delta", args, "--stop-delta");
	/* Only the evaluation caps (the paper's schedule as written): the same
	 * checks hold. */
	snprintf(args, sizeof(args),
	         "--scene-contour '%s/scene.json' --garment-contour '%s/garment.json' -o '%s/res' "
	         "--stop-delta 0",
	         tmp, tmp, tmp);
	RXT_CHECK(run(args) == 0, "register --stop-delta 0");
	check_output();
	snprintf(args, sizeof(args), "--scene-contour '%s/scene.json' -o '%s/o2'", tmp, tmp);
	check_bad("no garment", args, "required");
	check_bad("unknown option", "--frobnicate", "unknown");
	rx_fs_remove_tree(NULL, tmp);
	return rxt_done();
}
