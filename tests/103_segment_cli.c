/* retex segment as a user meets it: the three files for a scene and a
 * garment, --points, byte-identical output for the same input, usage errors
 * and bad bundles with exit code 2 and one line, nothing written on error. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cjson/cJSON.h>

#include "core/fs.h"
#include "io/imageio.h"
#include "rxtest.h"

static char tmp[] = "/tmp/rx053.XXXXXX";
static const char *bin;

static int run(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int run(const char *fmt, ...)
{
	char args[4096], cmd[8192];
	va_list ap;
	int rc;

	va_start(ap, fmt);
	vsnprintf(args, sizeof(args), fmt, ap);
	va_end(ap);
	snprintf(cmd, sizeof(cmd), "cd '%s' && '%s' %s >out 2>err", tmp, bin, args);
	rc = system(cmd);
	return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

static char *slurp(const char *name, size_t *len)
{
	char path[4096];
	void *buf = NULL;
	size_t n = 0;

	snprintf(path, sizeof(path), "%s/%s", tmp, name);
	if (rx_fs_read(NULL, path, 64u << 20, &buf, &n) != RX_OK)
		return NULL;
	if (len)
		*len = n;
	return buf;
}

/* stderr is one line that contains text. */
static void one_line(const char *text, const char *what)
{
	char *err = slurp("err", NULL);
	int lines = 0;
	for (const char *p = err; p && *p; p++)
		lines += *p == '\n';
	RXT_CHECK(err && lines == 1 && strstr(err, text), "%s: one line with '%s': %s", what, text,
	          err ? err : "(none)");
	free(err);
}

static int exists(const char *name)
{
	char path[4096];
	struct stat sb;
	snprintf(path, sizeof(path), "%s/%s", tmp, name);
	return stat(path, &sb) == 0;
}

/* OUT has mask.png (the size given), overlay.png, and contour.json with k
 * points inside the frame and the seeds named. */
static void check_out(const char *out, int w, int h, int k, const char *seed)
{
	char name[256], path[4096];
	struct rx_image m = {0};
	char *js;
	cJSON *j, *pts;
	int inside = 1;

	snprintf(path, sizeof(path), "%s/%s/mask.png", tmp, out);
	RXT_OK(NULL, rx_png_read(NULL, path, &m));
	RXT_CHECK(m.width == w && m.height == h && m.channels == 1 && m.type == RX_PIX_U8,
	          "%s: mask.png 8-bit 1-channel %dx%d", out, w, h);
	rx_image_free(&m);
	snprintf(path, sizeof(path), "%s/%s/overlay.png", tmp, out);
	RXT_OK(NULL, rx_png_read(NULL, path, &m));
	RXT_CHECK(m.width == w && m.height == h && m.channels == 3, "%s: overlay.png RGB", out);
	rx_image_free(&m);
	snprintf(name, sizeof(name), "%s/contour.json", out);
	js = slurp(name, NULL);
	j = js ? cJSON_Parse(js) : NULL;
	pts = cJSON_GetObjectItemCaseSensitive(j, "points");
	RXT_CHECK(cJSON_GetArraySize(pts) == k, "%s: %d points", out, k);
	for (int i = 0; i < cJSON_GetArraySize(pts); i++) {
		cJSON *p = cJSON_GetArrayItem(pts, i);
		cJSON *x = cJSON_GetArrayItem(p, 0), *y = cJSON_GetArrayItem(p, 1);
		inside = inside && cJSON_GetArraySize(p) == 2 && cJSON_IsNumber(x) &&
		         cJSON_IsNumber(y) && x->valuedouble >= 0 && x->valuedouble <= w - 1 &&
		         y->valuedouble >= 0 && y->valuedouble <= h - 1;
	}
	RXT_CHECK(inside, "%s: points are [x, y] in the frame", out);
	RXT_CHECK(cJSON_IsString(cJSON_GetObjectItemCaseSensitive(j, "seed")) &&
	                  !strcmp(cJSON_GetObjectItemCaseSensitive(j, "seed")->valuestring, seed),
	          "%s: seeds %s", out, seed);
	cJSON_Delete(j);
	free(js);
}

static void same_file(const char *a, const char *b)
{
	size_t na = 0, nb = 0;
	char *x = slurp(a, &na), *y = slurp(b, &nb);
	RXT_CHECK(x && y && na == nb && memcmp(x, y, na) == 0, "%s and %s identical", a, b);
	free(x);
	free(y);
}

static void write_file(const char *name, const char *text)
{
	char path[8192];
	snprintf(path, sizeof(path), "%s/%s", tmp, name);
	RXT_OK(NULL, rx_fs_write(NULL, path, text, strlen(text)));
}

/* A garment bundle whose image is img. */
static void garment_with(const char *dir, const struct rx_image *img)
{
	char path[4096];
	snprintf(path, sizeof(path), "%s/%s", tmp, dir);
	RXT_OK(NULL, rx_fs_mkdir_p(NULL, path));
	snprintf(path, sizeof(path), "%s/%s/image.png", tmp, dir);
	RXT_OK(NULL, rx_png_write(NULL, path, img));
	snprintf(path, sizeof(path), "%s/garment.json", dir);
	write_file(path, "{\"format\": \"retex-garment\", \"version\": 1, \"type\": \"tshirt\", "
	                 "\"image\": \"image.png\"}");
}

int main(void)
{
	struct rx_image img = {0}, g16 = {0};

	bin = getenv("RETEX_BIN");
	if (!bin)
		RXT_SKIP("RETEX_BIN not set (run through ctest)");
	RXT_REQUIRE(mkdtemp(tmp) != NULL, "tmpdir");
	RXT_REQUIRE(run("synth --garment longsleeve --seed 4 -o s") == 0, "synth");

	RXT_CHECK(run("segment --scene s/scene -o o1") == 0, "scene with its mask");
	check_out("o1", 512, 424, 400, "given");
	RXT_CHECK(run("segment --scene s/scene --ignore-mask -o o2") == 0, "scene by GrabCut");
	check_out("o2", 512, 424, 400, "joints");
	RXT_CHECK(run("segment --scene s/scene --ignore-mask --no-joints --points 120 -o o3") == 0,
	          "scene without joints");
	check_out("o3", 512, 424, 120, "depth");
	RXT_CHECK(run("segment --garment s/garment --ignore-mask -o o4") == 0, "garment");
	{
		char path[4096];
		snprintf(path, sizeof(path), "%s/s/garment/image.png", tmp);
		RXT_OK(NULL, rx_png_read(NULL, path, &img));
	}
	check_out("o4", img.width, img.height, 400, "border");
	RXT_CHECK(run("segment --scene s/scene --ignore-mask -o o5") == 0, "scene again");
	same_file("o2/contour.json", "o5/contour.json");
	same_file("o2/mask.png", "o5/mask.png");

	/* Usage errors. */
	RXT_CHECK(run("segment") == 2, "no options");
	one_line("--scene", "no options");
	RXT_CHECK(run("segment --scene s/scene --garment s/garment -o x") == 2, "both inputs");
	one_line("one of", "both inputs");
	RXT_CHECK(run("segment --scene s/scene --points 2 -o x") == 2, "--points 2");
	one_line("--points", "--points 2");
	RXT_CHECK(run("segment --scene s/scene") == 2, "no -o");
	RXT_CHECK(!exists("x"), "nothing written");

	/* Bad bundles. */
	{
		struct rx_image m = {0};
		char path[4096];
		RXT_OK(NULL, rx_image_alloc(NULL, &m, 512, 424, 1, RX_PIX_U8));
		snprintf(path, sizeof(path), "%s/s/scene/mask.png", tmp);
		RXT_OK(NULL, rx_png_write(NULL, path, &m));
		rx_image_free(&m);
	}
	RXT_CHECK(run("segment --scene s/scene -o x") == 2, "empty mask.png");
	one_line("s/scene: scene mask: mask is empty", "empty mask.png");
	RXT_CHECK(!exists("x"), "nothing written on error");

	/* A gray photo is converted to RGB by the reader and segments. */
	{
		struct rx_image gray = {0};
		RXT_OK(NULL, rx_image_alloc(NULL, &gray, img.width, img.height, 1, RX_PIX_U8));
		for (size_t i = 0; i < (size_t)img.width * img.height; i++)
			((uint8_t *)gray.data)[i] = ((uint8_t *)img.data)[3 * i + 1];
		garment_with("gray", &gray);
		rx_image_free(&gray);
	}
	RXT_CHECK(run("segment --garment gray -o o6") == 0, "gray photo");
	check_out("o6", img.width, img.height, 400, "border");
	/* 16-bit photo: refused by the reader. */
	RXT_OK(NULL, rx_image_alloc(NULL, &g16, 64, 64, 3, RX_PIX_U16));
	garment_with("g16", &g16);
	RXT_CHECK(run("segment --garment g16 -o x") == 2, "16-bit photo");
	one_line("8-bit", "16-bit photo");
	/* A PNG that declares 20000 x 20000: refused before decoding. */
	{
		char path[4096];
		size_t len = 0;
		unsigned char *png;
		snprintf(path, sizeof(path), "%s/g16/image.png", tmp);
		png = (unsigned char *)slurp("g16/image.png", &len);
		if (png && len > 24) {
			const unsigned char side[4] = {0, 0, 0x4e, 0x20};
			memcpy(png + 16, side, 4);
			memcpy(png + 20, side, 4);
			RXT_OK(NULL, rx_fs_write(NULL, path, png, len));
		}
		free(png);
	}
	RXT_CHECK(run("segment --garment g16 -o x") == 2, "20000 x 20000 photo");
	one_line("20000", "20000 x 20000 photo");
	RXT_CHECK(!exists("x"), "nothing written on error");

	rx_image_free(&img);
	rx_image_free(&g16);
	rx_fs_remove_tree(NULL, tmp);
	return rxt_done();
}
