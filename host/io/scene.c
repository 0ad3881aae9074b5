/* scene.json bundles: reader and writer. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/fs.h"
#include "io/bundle_decode.h"
#include "io/bundle_impl.h"
#include "io/imageio.h"
#include "io/json.h"
#include "io/names.h"

enum rx_status rx_scene_parse_joints(struct rx_ctx *ctx, const char *file, const cJSON *root,
                                     struct rx_scene *out)
{
	const cJSON *joints, *it;
	uint32_t seen = 0; /* every Kinect v2 name, used or not, at most once */
	enum rx_status st = rx_json_get(ctx, file, root, NULL, "joints", cJSON_Object, 0, &joints);

	if (st != RX_OK || !joints)
		return st;
	cJSON_ArrayForEach(it, joints)
	{
		char field[128];
		int j = rx_joint_lookup(it->string);
		snprintf(field, sizeof(field), "joints.%.100s", it->string);
		double xy[2];
		if (j < 0)
			return rx_error(ctx, RX_ERR_FORMAT, "%s: %s: unknown joint (known: %s)",
			                file, field, rx_joint_names_list());
		if (seen & (1u << j))
			return rx_error(ctx, RX_ERR_FORMAT, "%s: %s: given twice", file, field);
		seen |= 1u << j;
		/* A joint retex does not use is checked like the others (a
		 * malformed file is one) and then dropped. */
		st = rx_json_vec(ctx, file, field, it, 2, j < RX_JOINT_COUNT ? out->joints[j] : xy);
		if (st != RX_OK)
			return st;
		if (j < RX_JOINT_COUNT)
			out->joints_present |= 1u << j;
	}
	return RX_OK;
}

/* Everything in scene.json except the images. */
enum rx_status rx_scene_parse_json(struct rx_ctx *ctx, const char *file, const cJSON *root,
                                   struct rx_scene *out)
{
	struct rx_intrinsics *k = &out->intrinsics;
	const cJSON *intr, *gt;
	enum rx_status st;

	if ((st = rx_json_check_header(ctx, file, root, "retex-scene")) != RX_OK ||
	    (st = rx_json_get_int(ctx, file, root, NULL, "width", 1, RX_IMAGE_MAX_SIDE,
	                          RX_ERR_LIMIT, &out->width)) != RX_OK ||
	    (st = rx_json_get_int(ctx, file, root, NULL, "height", 1, RX_IMAGE_MAX_SIDE,
	                          RX_ERR_LIMIT, &out->height)) != RX_OK ||
	    (st = rx_json_get(ctx, file, root, NULL, "intrinsics", cJSON_Object, 1, &intr)) !=
	            RX_OK ||
	    (st = rx_json_get_num(ctx, file, intr, "intrinsics", "fx", 1, &k->fx)) != RX_OK ||
	    (st = rx_json_get_num(ctx, file, intr, "intrinsics", "fy", 1, &k->fy)) != RX_OK ||
	    (st = rx_json_get_num(ctx, file, intr, "intrinsics", "cx", 0, &k->cx)) != RX_OK ||
	    (st = rx_json_get_num(ctx, file, intr, "intrinsics", "cy", 0, &k->cy)) != RX_OK ||
	    (st = rx_json_get_num(ctx, file, root, NULL, "depth_unit_m", 1, &out->depth_unit_m)) !=
	            RX_OK)
		return st;
	if (out->depth_unit_m > 1)
		return rx_error(ctx, RX_ERR_FORMAT,
		                "%s: depth_unit_m: %g: must be at most 1 (metres)", file,
		                out->depth_unit_m);
	if ((st = rx_scene_parse_joints(ctx, file, root, out)) != RX_OK ||
	    (st = rx_json_get(ctx, file, root, NULL, "garment_type", cJSON_String, 0, &gt)) !=
	            RX_OK)
		return st;
	if (gt) {
		int t = rx_garment_type_lookup(gt->valuestring);
		if (t < 0)
			return rx_error(ctx, RX_ERR_FORMAT,
			                "%s: garment_type: \"%.64s\" unknown (%s)", file,
			                gt->valuestring, rx_garment_type_names_list());
		out->garment_type = (enum rx_garment_type)t;
	}
	return RX_OK;
}

struct scene_file {
	const char *key;
	int required;
	enum rx_pixtype type;
	int channels;
};

static const struct scene_file scene_files[4] = {
        {"color", 1, RX_PIX_U8, 3},
        {"depth", 1, RX_PIX_U16, 1},
        {"ir", 0, RX_PIX_U16, 1},
        {"mask", 0, RX_PIX_U8, 1},
};

static struct rx_image *scene_image(struct rx_scene *s, int i)
{
	struct rx_image *imgs[4] = {&s->color, &s->depth, &s->ir, &s->mask};
	return imgs[i];
}

enum rx_status rx_scene_read(struct rx_ctx *ctx, const char *dir, struct rx_scene *out)
{
	char file[RX_PATH_MAX], path[4][RX_PATH_MAX];
	cJSON *root = NULL;
	const cJSON *files;
	enum rx_status st;

	if (!out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_scene_read: no output");
	memset(out, 0, sizeof(*out));
	if (!dir)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_scene_read: no folder");
	if ((st = rx_fs_join(ctx, file, sizeof(file), dir, "scene.json")) != RX_OK ||
	    (st = rx_json_load(ctx, file, &root)) != RX_OK ||
	    (st = rx_scene_parse_json(ctx, file, root, out)) != RX_OK ||
	    (st = rx_json_get(ctx, file, root, NULL, "files", cJSON_Object, 1, &files)) != RX_OK)
		goto fail;
	/* All names first, so a bad one is reported before any image is read. */
	for (int i = 0; i < 4; i++) {
		st = rx_json_get_path(ctx, file, files, "files", scene_files[i].key,
		                      scene_files[i].required, dir, path[i], sizeof(path[i]));
		if (st != RX_OK)
			goto fail;
	}
	for (int i = 0; i < 4; i++) {
		const struct scene_file *f = &scene_files[i];
		char field[32];
		if (!path[i][0])
			continue;
		snprintf(field, sizeof(field), "files.%s", f->key);
		st = rx_bundle_read_image(ctx, file, field, path[i], f->type, f->channels,
		                          out->width, out->height, "scene.json says",
		                          scene_image(out, i));
		if (st != RX_OK)
			goto fail;
	}
	cJSON_Delete(root);
	return RX_OK;
fail:
	cJSON_Delete(root);
	rx_scene_free(out);
	return st;
}

enum rx_status rx_scene_check(struct rx_ctx *ctx, const struct rx_scene *s)
{
	const struct rx_intrinsics *k = &s->intrinsics;
	enum rx_status st;

	if (s->width < 1 || s->height < 1 || s->width > RX_IMAGE_MAX_SIDE ||
	    s->height > RX_IMAGE_MAX_SIDE)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "scene: size %dx%d out of range", s->width,
		                s->height);
	if (!isfinite(k->fx) || !isfinite(k->fy) || !isfinite(k->cx) || !isfinite(k->cy) ||
	    !(k->fx > 0) || !(k->fy > 0))
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "scene: intrinsics must be finite with fx, fy > 0");
	if (!isfinite(s->depth_unit_m) || !(s->depth_unit_m > 0) || s->depth_unit_m > 1)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "scene: depth_unit_m %g not in (0, 1]",
		                s->depth_unit_m);
	if (s->joints_present >> RX_JOINT_COUNT)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "scene: joints_present has unknown bits");
	for (int j = 0; j < RX_JOINT_COUNT; j++)
		if ((s->joints_present & (1u << j)) &&
		    (!isfinite(s->joints[j][0]) || !isfinite(s->joints[j][1])))
			return rx_error(ctx, RX_ERR_INVALID_ARG, "scene: joint %s not finite",
			                rx_joint_name((enum rx_joint)j));
	if ((int)s->garment_type < RX_GARMENT_NONE || s->garment_type > RX_GARMENT_PANTS)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "scene: garment_type %d unknown",
		                (int)s->garment_type);
	for (int i = 0; i < 4; i++) {
		const struct scene_file *f = &scene_files[i];
		const struct rx_image *img = scene_image((struct rx_scene *)s, i);
		char what[32];
		if (!f->required && !img->data)
			continue;
		snprintf(what, sizeof(what), "scene %s", f->key);
		st = rx_bundle_check_image(ctx, what, img, f->type, f->channels, s->width,
		                           s->height);
		if (st != RX_OK)
			return st;
	}
	return RX_OK;
}

/* The scene.json document, keys in the documented order. NULL: no memory.
 * Children are attached to root as soon as they exist, so deleting root
 * frees everything. */
static cJSON *scene_json(const struct rx_scene *s)
{
	cJSON *root = cJSON_CreateObject(), *intr, *files, *joints, *xy;
	int ok;

	if (!root)
		return NULL;
	ok = rx_json_add(root, "format", cJSON_CreateString("retex-scene")) &&
	     rx_json_add(root, "version", cJSON_CreateNumber(1)) &&
	     rx_json_add(root, "width", cJSON_CreateNumber(s->width)) &&
	     rx_json_add(root, "height", cJSON_CreateNumber(s->height)) &&
	     (intr = cJSON_AddObjectToObject(root, "intrinsics")) != NULL &&
	     rx_json_add(intr, "fx", rx_json_double(s->intrinsics.fx)) &&
	     rx_json_add(intr, "fy", rx_json_double(s->intrinsics.fy)) &&
	     rx_json_add(intr, "cx", rx_json_double(s->intrinsics.cx)) &&
	     rx_json_add(intr, "cy", rx_json_double(s->intrinsics.cy)) &&
	     rx_json_add(root, "depth_unit_m", rx_json_double(s->depth_unit_m)) &&
	     (files = cJSON_AddObjectToObject(root, "files")) != NULL;
	for (int i = 0; ok && i < 4; i++) {
		char name[32];
		if (!scene_image((struct rx_scene *)s, i)->data)
			continue;
		snprintf(name, sizeof(name), "%s.png", scene_files[i].key);
		ok = rx_json_add(files, scene_files[i].key, cJSON_CreateString(name));
	}
	if (ok && s->joints_present) {
		ok = (joints = cJSON_AddObjectToObject(root, "joints")) != NULL;
		for (int j = 0; ok && j < RX_JOINT_COUNT; j++) {
			if (!(s->joints_present & (1u << j)))
				continue;
			ok = (xy = cJSON_AddArrayToObject(joints,
			                                  rx_joint_name((enum rx_joint)j))) &&
			     rx_json_add_to_array(xy, rx_json_double(s->joints[j][0])) &&
			     rx_json_add_to_array(xy, rx_json_double(s->joints[j][1]));
		}
	}
	if (ok && s->garment_type != RX_GARMENT_NONE)
		ok = rx_json_add(root, "garment_type",
		                 cJSON_CreateString(rx_garment_type_name(s->garment_type)));
	if (!ok) {
		cJSON_Delete(root);
		return NULL;
	}
	return root;
}

enum rx_status rx_scene_write(struct rx_ctx *ctx, const char *dir, const struct rx_scene *s)
{
	struct rx_fs_stage stage;
	cJSON *root = NULL;
	enum rx_status st;

	stage.tmp[0] = '\0';
	if (!dir || !s)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_scene_write: no folder or scene");
	if ((st = rx_scene_check(ctx, s)) != RX_OK)
		return st;
	root = scene_json(s);
	if (!root)
		return rx_error(ctx, RX_ERR_NOMEM, "%s: out of memory building scene.json", dir);
	st = rx_fs_stage_begin(ctx, dir, &stage);
	for (int i = 0; i < 4 && st == RX_OK; i++) {
		const struct rx_image *img = scene_image((struct rx_scene *)s, i);
		char name[32];
		if (!img->data)
			continue;
		snprintf(name, sizeof(name), "%s.png", scene_files[i].key);
		st = rx_bundle_stage_image(ctx, &stage, name, img);
	}
	return rx_bundle_stage_finish(ctx, &stage, "scene.json", root, st);
}
