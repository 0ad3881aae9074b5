/* The bad-input catalogue (docs/hardening.md): broken bundles derived from
 * one small `retex synth` output, each run through `retex run`. A case is
 * either refused (exit code 1-125, exactly one line on stderr, nothing
 * written to OUT) or, where the docs define a fallback, a correct result:
 * report.json, retextured.png of the scene's size and mapping.pfm exist,
 * stderr is silent and most of the garment maps inside the flat garment. */
#include <dirent.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "core/image.h"
#include "io/imageio.h"
#include "rxtest.h"
#include "rxtest_cli.h"

/* The table below leaves trailing fields zero. */
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

enum op {
	SET,      /* JSON key (dotted) set to raw JSON text (NULL: deleted) */
	RAW,      /* the JSON file replaced by value */
	CUT,      /* the JSON file cut to half its length */
	WRITE,    /* file replaced by value's bytes */
	REMOVE,   /* file removed */
	IMAGE,    /* file replaced by a w×h image, channels, 8/16-bit, fill */
	LINK,     /* file replaced by a link to value */
	NOJOINTS, /* SET on scene.json and the scene mask dropped, so GrabCut runs */
	BARE      /* a capture as it comes: no joints, no IR, no mask */
};

enum fill { BLANK, FULL, ONE, STRIPES };

struct bad_case {
	const char *name;
	char bundle; /* 's' scene, 'g' garment */
	enum op op;
	const char *file, *key, *value;
	int w, h, ch, bits;
	enum fill fill;
	int ok; /* 1: a documented fallback, must give a correct result */
};

#define SJ "scene.json"
#define GJ "garment.json"

static const struct bad_case cases[] = {
        {"scene.json missing", 's', REMOVE, SJ},
        {"scene.json empty", 's', WRITE, SJ, NULL, ""},
        {"scene.json garbage", 's', WRITE, SJ, NULL, "\x89PNG\r\n\x1a\nnot json at all"},
        {"scene.json truncated", 's', CUT, SJ},
        {"scene.json an array", 's', RAW, SJ, NULL, "[1, 2, 3]"},
        {"format wrong", 's', SET, SJ, "format", "\"retex-garment\""},
        {"version 2", 's', SET, SJ, "version", "2"},
        {"width 0", 's', SET, SJ, "width", "0"},
        {"width huge", 's', SET, SJ, "width", "1e30"},
        {"width not the images'", 's', SET, SJ, "width", "129"},
        {"width a string", 's', SET, SJ, "width", "\"128\""},
        {"height negative", 's', SET, SJ, "height", "-106"},
        {"fx zero", 's', SET, SJ, "intrinsics.fx", "0"},
        {"fx negative", 's', SET, SJ, "intrinsics.fx", "-91.3"},
        {"fy NaN", 's', SET, SJ, "intrinsics.fy", "NaN"},
        {"fy infinite (1e999)", 's', SET, SJ, "intrinsics.fy", "1e999"},
        {"cx missing", 's', SET, SJ, "intrinsics.cx", NULL},
        {"cy huge", 's', SET, SJ, "intrinsics.cy", "1e308"},
        {"intrinsics a number", 's', SET, SJ, "intrinsics", "5"},
        {"depth unit zero", 's', SET, SJ, "depth_unit_m", "0"},
        {"depth unit negative", 's', SET, SJ, "depth_unit_m", "-0.001"},
        {"depth unit over 1 m", 's', SET, SJ, "depth_unit_m", "2"},
        {"depth unit NaN", 's', SET, SJ, "depth_unit_m", "nan"},
        {"files missing", 's', SET, SJ, "files", NULL},
        {"files.color absolute", 's', SET, SJ, "files.color", "\"/etc/passwd\""},
        {"files.depth escapes", 's', SET, SJ, "files.depth", "\"../truth/uv.pfm\""},
        {"files.color link out", 's', LINK, "color.png", NULL, "/etc/hostname"},
        {"color.png missing", 's', REMOVE, "color.png"},
        {"color.png empty", 's', WRITE, "color.png", NULL, ""},
        {"color.png garbage", 's', WRITE, "color.png", NULL, "\x89PNG\r\n\x1a\ngarbage"},
        {"color.png wrong size", 's', IMAGE, "color.png", NULL, NULL, 64, 53, 3, 8, STRIPES},
        {"color.png gray", 's', IMAGE, "color.png", NULL, NULL, 128, 106, 1, 8, STRIPES},
        {"color.png 16-bit", 's', IMAGE, "color.png", NULL, NULL, 128, 106, 3, 16, STRIPES},
        {"depth.png 8-bit", 's', IMAGE, "depth.png", NULL, NULL, 128, 106, 1, 8, STRIPES},
        {"depth.png wrong size", 's', IMAGE, "depth.png", NULL, NULL, 128, 105, 1, 16, STRIPES},
        {"depth.png all zero", 's', IMAGE, "depth.png", NULL, NULL, 128, 106, 1, 16, BLANK},
        {"depth.png 1x1", 's', IMAGE, "depth.png", NULL, NULL, 1, 1, 1, 16, FULL},
        {"ir.png listed, missing", 's', REMOVE, "ir.png"},
        {"ir.png 8-bit", 's', IMAGE, "ir.png", NULL, NULL, 128, 106, 1, 8, STRIPES},
        {"scene mask empty", 's', IMAGE, "mask.png", NULL, NULL, 128, 106, 1, 8, BLANK},
        {"scene mask one pixel", 's', IMAGE, "mask.png", NULL, NULL, 128, 106, 1, 8, ONE},
        {"scene mask full", 's', IMAGE, "mask.png", NULL, NULL, 128, 106, 1, 8, FULL},
        {"scene mask 3-channel", 's', IMAGE, "mask.png", NULL, NULL, 128, 106, 3, 8, FULL},
        {"joints a string", 's', SET, SJ, "joints", "\"none\""},
        {"joint of the wrong type", 's', SET, SJ, "joints.ElbowLeft", "{\"x\": 1}"},
        {"joint with one number", 's', SET, SJ, "joints.ShoulderLeft", "[12]"},
        {"joint unknown name", 's', SET, SJ, "joints.Hed", "[10, 10]"},
        {"joint Kinect v2 but unused: ignored", 's', SET, SJ, "joints.Head", "[10, 10]", 0, 0, 0, 0,
         BLANK, 1},
        {"joint unused, malformed", 's', SET, SJ, "joints.HandTipLeft", "[10]"},
        {"garment_type unknown", 's', SET, SJ, "garment_type", "\"hat\""},
        {"garment_type a number", 's', SET, SJ, "garment_type", "3"},
        {"garment.json missing", 'g', REMOVE, GJ},
        {"garment.json truncated", 'g', CUT, GJ},
        {"garment type unknown", 'g', SET, GJ, "type", "\"scarf\""},
        {"garment type missing", 'g', SET, GJ, "type", NULL},
        {"garment image missing", 'g', REMOVE, "image.png"},
        {"garment image escapes", 'g', SET, GJ, "image", "\"../scene/color.png\""},
        {"garment image 1x1", 'g', IMAGE, "image.png", NULL, NULL, 1, 1, 3, 8, FULL},
        {"garment image 16-bit", 'g', IMAGE, "image.png", NULL, NULL, 0, 0, 3, 16, STRIPES},
        {"garment image garbage", 'g', WRITE, "image.png", NULL, "\xff\xd8\xff garbage"},
        {"garment mask empty", 'g', IMAGE, "mask.png", NULL, NULL, 0, 0, 1, 8, BLANK},
        {"garment mask one pixel", 'g', IMAGE, "mask.png", NULL, NULL, 0, 0, 1, 8, ONE},
        {"garment mask wrong size", 'g', IMAGE, "mask.png", NULL, NULL, 50, 50, 1, 8, FULL},
        {"garment landmarks infinite", 'g', SET, GJ, "landmarks", "[[1e999, -1e999]]"},
        {"garment landmarks wrong type", 'g', SET, GJ, "landmarks", "[\"a\"]"},
        /* Documented fallbacks (docs/segment.md, docs/render.md). */
        {"no ir: Lambert shading", 's', SET, SJ, "files.ir", NULL, 0, 0, 0, 0, BLANK, 1},
        {"no joints: depth seeds", 's', NOJOINTS, SJ, "joints", NULL, 0, 0, 0, 0, BLANK, 1},
        {"joints out of frame: depth seeds", 's', NOJOINTS, SJ, "joints",
         "{\"ShoulderLeft\": [-500, -500], \"ShoulderRight\": [-400, -500], \"HipLeft\": "
         "[-500, -300], \"HipRight\": [-400, -300]}",
         0, 0, 0, 0, BLANK, 1},
        {"no joints, no ir, no mask", 's', BARE, SJ, NULL, NULL, 0, 0, 0, 0, BLANK, 1},
        {"no garment mask: border seeds", 'g', SET, GJ, "mask", NULL, 0, 0, 0, 0, BLANK, 1},
};

static char good[1000];
static int gw, gh; /* the garment photo's size */

static const char *at(const char *dir, const char *name)
{
	static char p[4][4400];
	static int k;
	char t[4400];
	k = (k + 1) % 4;
	snprintf(t, sizeof(t), "%s/%s", dir, name); /* dir may be an earlier p[] */
	memcpy(p[k], t, sizeof(t));
	return p[k];
}

static int write_text(const char *path, const char *text, size_t n)
{
	unlink(path);
	return rx_fs_write(NULL, path, text, n) != RX_OK;
}

/* obj's dotted key set to raw JSON text (through a marker, so text cJSON
 * would not take, like NaN, gets in), or deleted when raw is NULL. */
static int set_key(const char *path, const char *key, const char *raw)
{
	void *buf = NULL;
	size_t n;
	cJSON *root, *o;
	char k[128], *dot, *text = NULL, *mark, *out;
	int rc = 1;

	if (rx_fs_read(NULL, path, 1 << 20, &buf, &n) != RX_OK)
		return 1;
	root = cJSON_Parse(buf);
	free(buf);
	snprintf(k, sizeof(k), "%s", key);
	o = root;
	if ((dot = strchr(k, '.')) != NULL) {
		*dot = '\0';
		o = cJSON_GetObjectItemCaseSensitive(root, k);
		memmove(k, dot + 1, strlen(dot + 1) + 1);
	}
	if (!o)
		goto out;
	cJSON_DeleteItemFromObjectCaseSensitive(o, k);
	if (raw)
		cJSON_AddStringToObject(o, k, "@@RAW@@");
	if (!(text = cJSON_Print(root)))
		goto out;
	if (raw && (mark = strstr(text, "\"@@RAW@@\"")) != NULL) {
		size_t len = strlen(text) + strlen(raw) + 1;
		if (!(out = malloc(len)))
			goto out;
		*mark = '\0';
		snprintf(out, len, "%s%s%s", text, raw, mark + 9);
		free(text);
		text = out;
	}
	rc = write_text(path, text, strlen(text));
out:
	free(text);
	cJSON_Delete(root);
	return rc;
}

static int make_image(const char *path, const struct bad_case *c)
{
	struct rx_image img = {0};
	int w = c->w ? c->w : gw, h = c->h ? c->h : gh, rc;
	size_t n;

	if (rx_image_alloc(NULL, &img, w, h, c->ch, c->bits == 16 ? RX_PIX_U16 : RX_PIX_U8) !=
	    RX_OK)
		return 1;
	n = (size_t)w * h * c->ch;
	for (size_t i = 0; i < n; i++) {
		unsigned v = c->fill == FULL ? 0xffffu
		             : c->fill == STRIPES
		                     ? (unsigned)((i / c->ch % w) / 8 % 2 ? 0xffff : 900)
		                     : 0;
		if (c->fill == ONE && i / c->ch == (size_t)(h / 2) * w + w / 2)
			v = 0xffff;
		if (c->bits == 16)
			((uint16_t *)img.data)[i] = (uint16_t)v;
		else
			((uint8_t *)img.data)[i] = (uint8_t)v;
	}
	unlink(path);
	rc = rx_png_write(NULL, path, &img) != RX_OK;
	rx_image_free(&img);
	return rc;
}

static int apply(const char *dir, const struct bad_case *c)
{
	const char *p = at(dir, c->file);

	switch (c->op) {
	case SET: return set_key(p, c->key, c->value);
	case RAW: return write_text(p, c->value, strlen(c->value));
	case CUT: {
		void *buf = NULL;
		size_t n;
		int rc;
		if (rx_fs_read(NULL, p, 1 << 20, &buf, &n) != RX_OK)
			return 1;
		rc = write_text(p, buf, n / 2);
		free(buf);
		return rc;
	}
	case WRITE: return write_text(p, c->value, strlen(c->value));
	case REMOVE: return unlink(p) != 0;
	case IMAGE: return make_image(p, c);
	case LINK: unlink(p); return symlink(c->value, p) != 0;
	case NOJOINTS:
		return set_key(p, "files.mask", NULL) || set_key(p, c->key, c->value) ||
		       unlink(at(dir, "mask.png")) != 0;
	case BARE:
		return set_key(p, "files.mask", NULL) || set_key(p, "files.ir", NULL) ||
		       set_key(p, "joints", NULL) || unlink(at(dir, "mask.png")) != 0 ||
		       unlink(at(dir, "ir.png")) != 0;
	}
	return 1;
}

static int exists(const char *path)
{
	struct stat sb;
	return lstat(path, &sb) == 0;
}

static int leftovers(const char *dir)
{
	DIR *d = opendir(dir);
	struct dirent *e;
	int found = 0;

	while (d && (e = readdir(d)) != NULL)
		found |= strstr(e->d_name, ".tmp.") != NULL;
	if (d)
		closedir(d);
	return found;
}

/* A fallback's result: the files and a sane report. */
static void check_result(const struct bad_case *c, const char *out, const char *err)
{
	struct rx_image img = {0};
	char *text = NULL;
	size_t n;
	cJSON *j, *g;

	RXT_CHECK(lines(err) == 0, "%s: stderr: %s", c->name, err ? err : "");
	RXT_CHECK(exists(at(out, "mapping.pfm")), "%s: no mapping.pfm", c->name);
	RXT_CHECK(rx_png_read(NULL, at(out, "retextured.png"), &img) == RX_OK && img.width == 128 &&
	                  img.height == 106,
	          "%s: retextured.png %dx%d", c->name, img.width, img.height);
	rx_image_free(&img);
	rx_fs_read(NULL, at(out, "report.json"), 1 << 20, (void **)&text, &n);
	j = text ? cJSON_Parse(text) : NULL;
	g = cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(j, "garments"), 0);
	g = cJSON_GetObjectItemCaseSensitive(g, "mapped_inside_garment");
	RXT_CHECK(cJSON_IsNumber(g) && g->valuedouble > 0.8, "%s: mapped inside %g", c->name,
	          cJSON_IsNumber(g) ? g->valuedouble : -1.0);
	cJSON_Delete(j);
	free(text);
}

int main(void)
{
	struct rx_image photo = {0};
	char args[8000], dir[1200], out[1200], *err;
	int n_ok = 0, n_refused = 0;

	bin = getenv("RETEX_BIN");
	if (!bin)
		RXT_SKIP("RETEX_BIN not set (run through ctest)");
	RXT_REQUIRE(mkdtemp(tmp) != NULL, "tmpdir");
	snprintf(good, sizeof(good), "%s/good", tmp);
	snprintf(args, sizeof(args),
	         "synth --garment tshirt --seed 3 --size 128x106 --garment-size 160 "
	         "--supersample 1 -o '%s'",
	         good);
	RXT_REQUIRE(run(args) == 0, "synth");
	RXT_REQUIRE(rx_png_read(NULL, at(good, "garment/image.png"), &photo) == RX_OK, "photo");
	gw = photo.width;
	gh = photo.height;
	rx_image_free(&photo);

	for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
		const struct bad_case *c = &cases[i];
		int rc;
		snprintf(dir, sizeof(dir), "%s/case", tmp);
		snprintf(out, sizeof(out), "%s/res", tmp);
		rx_fs_remove_tree(NULL, dir);
		rx_fs_remove_tree(NULL, out);
		snprintf(args, sizeof(args), "cp -r '%s' '%s'", good, dir);
		RXT_REQUIRE(system(args) == 0, "copy");
		RXT_REQUIRE(apply(at(dir, c->bundle == 's' ? "scene" : "garment"), c) == 0,
		            "%s: making the case", c->name);
		snprintf(args, sizeof(args),
		         "run --scene '%s/scene' --garment '%s/garment' -o '%s' --render cpu", dir,
		         dir, out);
		rc = run(args);
		err = slurp("err", NULL);
		if (c->ok) {
			RXT_CHECK(rc == 0, "%s: a fallback, exit %d: %s", c->name, rc,
			          err ? err : "");
			if (rc == 0)
				check_result(c, out, err);
			n_ok++;
		} else {
			RXT_CHECK(rc >= 1 && rc <= 125, "%s: exit %d, want a refusal: %s", c->name,
			          rc, err ? err : "");
			RXT_CHECK(lines(err) == 1, "%s: %d lines on stderr, want one: %s", c->name,
			          lines(err), err ? err : "");
			RXT_CHECK(!exists(out), "%s: OUT written", c->name);
			/* The message names the input it is about, and only that one. */
			RXT_CHECK(err &&
			                  strstr(err, c->bundle == 's' ? "case/scene"
			                                               : "case/garment") &&
			                  !strstr(err,
			                          c->bundle == 's' ? "case/garment" : "case/scene"),
			          "%s: the message names the %s's folder only: %s", c->name,
			          c->bundle == 's' ? "scene" : "garment", err ? err : "");
			n_refused++;
		}
		RXT_CHECK(!leftovers(tmp), "%s: a temporary file left", c->name);
		printf("%-34s exit %d: %s", c->name, rc, err && *err ? err : "(silent)\n");
		free(err);
	}
	printf("catalogue: %d refusals, %d fallbacks\n", n_refused, n_ok);
	rx_fs_remove_tree(NULL, tmp);
	return rxt_done();
}
