/* Paths in bundle JSON (files.*, image, mask, uv) resolve inside the bundle
 * folder only (docs/formats.md, docs/hardening.md): absolute names, ".."
 * components and symbolic links that lead out of the folder are refused with
 * an error naming the field and the name; a link that stays inside, and a
 * link to a subfolder of the bundle, are fine. */
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "io/bundle.h"
#include "rxtest.h"
#include "rxtest_cli.h"

static char scene[4200], garment[4200], truth[4200], outside[4200];

static const char *at(const char *dir, const char *name)
{
	static char p[4][4400];
	static int k;
	k = (k + 1) % 4;
	snprintf(p[k], sizeof(p[k]), "%s/%s", dir, name);
	return p[k];
}

/* Sets the string at obj[key] (obj: "files" or NULL for the top) of
 * dir/json to value; returns 0 on success. */
static int set_path(const char *dir, const char *json, const char *obj, const char *key,
                    const char *value)
{
	void *buf = NULL;
	size_t n;
	cJSON *root, *o;
	char *text;
	int rc = 1;

	if (rx_fs_read(NULL, at(dir, json), 1 << 20, &buf, &n) != RX_OK)
		return 1;
	root = cJSON_Parse(buf);
	free(buf);
	o = obj ? cJSON_GetObjectItemCaseSensitive(root, obj) : root;
	if (o && cJSON_ReplaceItemInObjectCaseSensitive(o, key, cJSON_CreateString(value)) &&
	    (text = cJSON_Print(root)) != NULL) {
		rc = rx_fs_write(NULL, at(dir, json), text, strlen(text)) != RX_OK;
		free(text);
	}
	cJSON_Delete(root);
	return rc;
}

/* Reads the bundle of kind k (0 scene, 1 garment, 2 truth). */
static enum rx_status read_bundle(struct rx_ctx *ctx, int k)
{
	enum rx_status st;

	if (k == 0) {
		struct rx_scene s = {0};
		st = rx_scene_read(ctx, scene, &s);
		rx_scene_free(&s);
	} else if (k == 1) {
		struct rx_garment g = {0};
		st = rx_garment_read(ctx, garment, &g);
		rx_garment_free(&g);
	} else {
		struct rx_truth t = {0};
		st = rx_truth_read(ctx, truth, 128, 106, &t);
		rx_truth_free(&t);
	}
	return st;
}

struct path_case {
	int bundle; /* 0 scene, 1 garment, 2 truth */
	const char *obj, *key, *value;
	int ok; /* 1: must read; 0: refused with field and value named */
};

int main(void)
{
	static const char *const json[] = {"scene.json", "garment.json", "truth.json"};
	/* Links made below: in/ (inside), out/ (outside). */
	static const struct path_case cases[] = {
	        {0, "files", "color", "/etc/passwd", 0},
	        {0, "files", "color", "../garment/image.png", 0},
	        {0, "files", "depth", "sub/../../scene/depth.png", 0},
	        {0, "files", "ir", "..", 0},
	        {0, "files", "mask", "link_out.png", 0},
	        {0, "files", "color", "outdir/color.png", 0},
	        {0, "files", "color", "link_in.png", 1},
	        {0, "files", "color", "indir/color.png", 1},
	        {0, "files", "color", "./color.png", 1},
	        {1, NULL, "image", "/tmp/image.png", 0},
	        {1, NULL, "image", "link_out.png", 0},
	        {1, NULL, "mask", "../garment/mask.png", 0},
	        {1, NULL, "mask", "outdir/mask.png", 0},
	        {1, NULL, "image", "link_in.png", 1},
	        {2, NULL, "uv", "link_out.pfm", 0},
	        {2, NULL, "uv", "/dev/zero", 0},
	        {2, NULL, "uv", "link_in.pfm", 1},
	};
	static const char *const dirs[] = {scene, garment, truth};
	struct rx_ctx *ctx = NULL;
	char args[20000], *err;

	bin = getenv("RETEX_BIN");
	if (!bin)
		RXT_SKIP("RETEX_BIN not set (run through ctest)");
	RXT_REQUIRE(mkdtemp(tmp) != NULL, "tmpdir");
	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "ctx");
	snprintf(args, sizeof(args),
	         "synth --garment tshirt --seed 3 --size 128x106 --garment-size 160 "
	         "--supersample 1 -o '%s/b'",
	         tmp);
	RXT_REQUIRE(run(args) == 0, "synth");
	snprintf(scene, sizeof(scene), "%s/b/scene", tmp);
	snprintf(garment, sizeof(garment), "%s/b/garment", tmp);
	snprintf(truth, sizeof(truth), "%s/b/truth", tmp);
	/* A copy of every file outside the bundles, reached through links. */
	snprintf(outside, sizeof(outside), "%s/outside", tmp);
	RXT_REQUIRE(rx_fs_mkdir_p(ctx, outside) == RX_OK, "outside");
	snprintf(args, sizeof(args), "cp '%s'/*.png '%s'/image.png '%s'/uv.pfm '%s/'", scene,
	         garment, truth, outside);
	RXT_REQUIRE(system(args) == 0, "copy outside");
	RXT_REQUIRE(symlink(at(outside, "mask.png"), at(scene, "link_out.png")) == 0 &&
	                    symlink("color.png", at(scene, "link_in.png")) == 0 &&
	                    symlink(outside, at(scene, "outdir")) == 0 &&
	                    symlink(".", at(scene, "indir")) == 0 &&
	                    symlink(at(outside, "image.png"), at(garment, "link_out.png")) == 0 &&
	                    symlink("image.png", at(garment, "link_in.png")) == 0 &&
	                    symlink(outside, at(garment, "outdir")) == 0 &&
	                    symlink(at(outside, "uv.pfm"), at(truth, "link_out.pfm")) == 0 &&
	                    symlink("uv.pfm", at(truth, "link_in.pfm")) == 0,
	            "links");
	for (int k = 0; k < 3; k++)
		RXT_REQUIRE(read_bundle(ctx, k) == RX_OK, "%s reads as written: %s", json[k],
		            rx_ctx_errmsg(ctx));

	for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
		const struct path_case *c = &cases[i];
		const char *dir = dirs[c->bundle];
		char field[64], orig[64];
		enum rx_status st;
		snprintf(field, sizeof(field), "%s%s%s", c->obj ? c->obj : "", c->obj ? "." : "",
		         c->key);
		snprintf(orig, sizeof(orig), "%s%s", c->key, c->bundle == 2 ? ".pfm" : ".png");
		RXT_REQUIRE(set_path(dir, json[c->bundle], c->obj, c->key, c->value) == 0, "edit");
		st = read_bundle(ctx, c->bundle);
		if (c->ok) {
			RXT_CHECK(st == RX_OK, "%s %s = \"%s\": %s", json[c->bundle], field,
			          c->value, rx_ctx_errmsg(ctx));
		} else {
			RXT_CHECK(st == RX_ERR_FORMAT, "%s %s = \"%s\": %s", json[c->bundle], field,
			          c->value, st == RX_OK ? "read" : rx_ctx_errmsg(ctx));
			RXT_CHECK(st == RX_OK || (strstr(rx_ctx_errmsg(ctx), field) &&
			                          strstr(rx_ctx_errmsg(ctx), c->value)),
			          "message names %s and \"%s\": %s", field, c->value,
			          rx_ctx_errmsg(ctx));
		}
		rx_ctx_clear_error(ctx);
		RXT_REQUIRE(set_path(dir, json[c->bundle], c->obj, c->key, orig) == 0, "restore");
	}

	/* As a user meets it: one line, exit 2, nothing written. */
	RXT_REQUIRE(set_path(scene, "scene.json", "files", "color", "outdir/color.png") == 0,
	            "edit");
	snprintf(args, sizeof(args), "run --scene '%s' --garment '%s' -o '%s/res' --render cpu",
	         scene, garment, tmp);
	RXT_CHECK(run(args) == 2, "run with a link out of the bundle: exit 2");
	err = slurp("err", NULL);
	RXT_CHECK(lines(err) == 1 && err && strstr(err, "files.color"), "one line: %s",
	          err ? err : "");
	free(err);
	{
		struct stat sb;
		RXT_CHECK(stat(at(tmp, "res"), &sb) != 0, "nothing written");
	}
	rx_ctx_destroy(ctx);
	rx_fs_remove_tree(NULL, tmp);
	return rxt_done();
}
