/* retex segment: a garment mask and its outer contour for a scene or a
 * garment bundle, with an overlay to look at. */
#include <stdio.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "cli/cli.h"
#include "core/cvwrap.h"
#include "core/fs.h"
#include "io/imageio.h"
#include "io/json.h"
#include "segment/contour.h"
#include "segment/segment.h"

void rx_usage_segment(void)
{
	printf("usage: retex segment --scene DIR | --garment DIR -o OUT [options]\n"
	       "\n"
	       "Segments the garment with GrabCut (seeded by the scene's joints and depth, or by\n"
	       "the photo's border; a mask.png in the bundle is used as is) and writes\n"
	       "OUT/mask.png (0/255), OUT/contour.json ({\"points\": [[x, y], ...]} in pixels,\n"
	       "closed, counter-clockwise as displayed, from the canonical start) and\n"
	       "OUT/overlay.png (mask edge green, contour points red, start blue).\n"
	       "\n"
	       "options:\n"
	       "  --points K        contour points, 3..%d (400; the inner mapping uses 120)\n"
	       "  --no-joints       seed a scene from depth only, as if it had no joints\n"
	       "  --ignore-mask     run GrabCut even when the bundle has a mask.png\n"
	       "  --max-side PX     GrabCut on the image shrunk to this long side, 0 = full size "
	       "(1024)\n",
	       RX_SEGMENT_POINTS_MAX);
}

static enum rx_status write_contour(struct rx_ctx *ctx, const char *path, const char *source,
                                    const struct rx_image *mask, const struct rx_segment_info *info,
                                    const struct rx_segment_contour *c)
{
	cJSON *root = cJSON_CreateObject(), *pts = cJSON_CreateArray();
	int ok = root && pts;
	enum rx_status st;

	ok = ok && cJSON_AddStringToObject(root, "format", "retex-contour") &&
	     cJSON_AddNumberToObject(root, "version", 1) &&
	     cJSON_AddStringToObject(root, "source", source) &&
	     cJSON_AddStringToObject(root, "seed", rx_segment_seed_name(info->seed)) &&
	     cJSON_AddNumberToObject(root, "width", mask->width) &&
	     cJSON_AddNumberToObject(root, "height", mask->height);
	for (size_t i = 0; ok && i < c->n; i++) {
		cJSON *p = cJSON_CreateArray();
		ok = p && rx_json_add_to_array(p, rx_json_double(c->pts[i][0])) &&
		     rx_json_add_to_array(p, rx_json_double(c->pts[i][1]));
		if (ok)
			ok = rx_json_add_to_array(pts, p);
		else
			cJSON_Delete(p);
	}
	if (ok) {
		ok = rx_json_add(root, "points", pts);
		pts = NULL;
	}
	st = ok ? rx_json_save(ctx, path, root)
	        : rx_error(ctx, RX_ERR_NOMEM, "contour.json: out of memory");
	cJSON_Delete(pts);
	cJSON_Delete(root);
	return st;
}

static enum rx_status write_overlay(struct rx_ctx *ctx, const char *path,
                                    const struct rx_image *rgb, const struct rx_image *mask,
                                    const struct rx_segment_contour *c)
{
	static const uint8_t green[3] = {0, 255, 0}, red[3] = {255, 0, 0}, blue[3] = {0, 64, 255};
	struct rx_image o = {0};
	int side = rgb->width > rgb->height ? rgb->width : rgb->height;
	double r = side > 600 ? 2.5 : 1.5;
	enum rx_status st = rx_image_alloc(ctx, &o, rgb->width, rgb->height, 3, RX_PIX_U8);

	if (st != RX_OK)
		return st;
	memcpy(o.data, rgb->data, rx_image_bytes(rgb));
	st = rx_cv_draw_mask_edge(ctx, &o, mask, 1, green);
	for (size_t i = 0; st == RX_OK && i < c->n; i++)
		st = rx_cv_circle(ctx, &o, c->pts[i], r, 1, red);
	if (st == RX_OK)
		st = rx_cv_circle(ctx, &o, c->pts[0], 2 * r + 1, 1, blue);
	if (st == RX_OK)
		st = rx_png_write(ctx, path, &o);
	rx_image_free(&o);
	return st;
}

int rx_cmd_segment(struct rx_ctx *ctx, int argc, char **argv)
{
	struct rx_segment_opts o;
	struct rx_segment_info info;
	struct rx_scene scene = {0};
	struct rx_garment garment = {0};
	struct rx_image mask = {0};
	struct rx_segment_contour full = {0}, c = {0};
	const char *scene_dir = NULL, *garment_dir = NULL, *out = NULL, *in;
	const struct rx_image *rgb;
	char path[4096];
	long k = RX_SEGMENT_POINTS_REGISTER, n;
	enum rx_status st;

	rx_segment_defaults(&o);
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		if (!strcmp(a, "--no-joints")) {
			o.use_joints = 0;
			continue;
		}
		if (!strcmp(a, "--ignore-mask")) {
			o.use_given_mask = 0;
			continue;
		}
		if (!v || !*v)
			return rx_cli_usage_error("segment", "'%s' takes a value", a);
		if (!strcmp(a, "--scene"))
			scene_dir = v;
		else if (!strcmp(a, "--garment"))
			garment_dir = v;
		else if (!strcmp(a, "-o") || !strcmp(a, "--output"))
			out = v;
		else if (!strcmp(a, "--points")) {
			if (rx_cli_parse_long(v, 3, RX_SEGMENT_POINTS_MAX, &k))
				return rx_cli_usage_error("segment", "--points takes 3..%d",
				                          RX_SEGMENT_POINTS_MAX);
		} else if (!strcmp(a, "--max-side")) {
			if (rx_cli_parse_long(v, 0, RX_IMAGE_MAX_SIDE, &n) || (n > 0 && n < 16))
				return rx_cli_usage_error("segment", "--max-side takes 0 or 16..%d",
				                          RX_IMAGE_MAX_SIDE);
			o.max_side = (int)n;
		} else
			return rx_cli_usage_error("segment", "unknown option '%s'", a);
		i++;
	}
	if (!scene_dir == !garment_dir)
		return rx_cli_usage_error("segment", "give one of --scene DIR or --garment DIR");
	if (!out)
		return rx_cli_usage_error("segment", "-o OUT is required");
	if (rx_cli_parse_only)
		return 0;
	in = scene_dir ? scene_dir : garment_dir;

	if (scene_dir) {
		st = rx_scene_read(ctx, scene_dir, &scene);
		if (st == RX_OK)
			st = rx_segment_scene(ctx, &scene, &o, &mask, &info);
		rgb = &scene.color;
	} else {
		st = rx_garment_read(ctx, garment_dir, &garment);
		if (st == RX_OK)
			st = rx_segment_garment(ctx, &garment, &o, &mask, &info);
		rgb = &garment.image;
	}
	if (st == RX_OK)
		st = rx_segment_contour(ctx, &mask, &full);
	if (st == RX_OK)
		st = rx_segment_resample(ctx, &full, (size_t)k, &c);
	if (st != RX_OK && st != RX_ERR_IO)
		rx_ctx_prefix_error(ctx, "%s: ", in);
	/* Everything is computed before the first file is written; each file
	 * is written atomically. */
	if (st == RX_OK)
		st = rx_fs_mkdir_p(ctx, out);
	if (st == RX_OK)
		st = rx_fs_join(ctx, path, sizeof(path), out, "mask.png");
	if (st == RX_OK)
		st = rx_png_write(ctx, path, &mask);
	if (st == RX_OK)
		st = rx_fs_join(ctx, path, sizeof(path), out, "contour.json");
	if (st == RX_OK)
		st = write_contour(ctx, path, scene_dir ? "scene" : "garment", &mask, &info, &c);
	if (st == RX_OK)
		st = rx_fs_join(ctx, path, sizeof(path), out, "overlay.png");
	if (st == RX_OK)
		st = write_overlay(ctx, path, rgb, &mask, &c);
	if (st == RX_OK)
		printf("retex segment: %s -> %s/{mask.png,contour.json,overlay.png} (seeds: %s%s, "
		       "%zu "
		       "garment pixels, %zu points)\n",
		       in, out, rx_segment_seed_name(info.seed),
		       info.fallback ? ", joints unusable" : "", info.area, c.n);
	rx_segment_contour_free(&full);
	rx_segment_contour_free(&c);
	rx_image_free(&mask);
	rx_scene_free(&scene);
	rx_garment_free(&garment);
	return st == RX_OK ? 0 : rx_cli_fail(ctx, st);
}
