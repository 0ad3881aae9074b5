/* Scenes and garments from images as users have them (inputs.h). */
#include <stdio.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "core/par.h"
#include "io/bundle_decode.h"
#include "io/imageio.h"
#include "io/inputs.h"
#include "io/json.h"
#include "io/names.h"

int rx_blob_given(const struct rx_blob *b)
{
	return b && ((b->path && b->path[0]) || b->data);
}

/* The image of b, named what in messages (its path where it has one). */
static enum rx_status read_blob(struct rx_ctx *ctx, const struct rx_blob *b, const char *what,
                                struct rx_image *out)
{
	if (b->path && b->path[0])
		return rx_png_read(ctx, b->path, out);
	if (!b->size)
		return rx_error(ctx, RX_ERR_FORMAT, "%s: empty", what);
	return rx_png_decode(ctx, b->data, b->size, what, out);
}

/* Reads b (unless decoded: in out already) and checks it: type, channels
 * (0: any), the size w x h (w > 0). */
static enum rx_status read_checked(struct rx_ctx *ctx, int decoded, const struct rx_blob *b,
                                   const char *what, enum rx_pixtype type, int channels, int w,
                                   int h, const char *size_from, struct rx_image *out)
{
	const char *name = b->path && b->path[0] ? b->path : what;
	enum rx_status st = decoded ? RX_OK : read_blob(ctx, b, what, out);

	if (st == RX_OK)
		st = rx_bundle_check_decoded(ctx, name, type, channels, w, h, size_from, out);
	if (st != RX_OK && name != what) /* else the message starts with what */
		rx_ctx_prefix_error(ctx, "%s: ", what);
	return st;
}

/* A scene's images decoded on two threads, the colour on one and the rest
 * on the other (a try-on's 512x424 colour, depth and IR: ~10 ms on one, a
 * served request's latency beside its frame). No context: where one fails,
 * the caller decodes again on its own for the message. */
struct decode_job {
	const struct rx_blob *b[3];
	const char *what[3];
	struct rx_image *out[3];
	enum rx_status st;
};

static void decode_run(void *arg)
{
	struct decode_job *j = arg;

	j->st = RX_OK;
	for (int k = 0; k < 3 && j->b[k] && j->st == RX_OK; k++)
		if (rx_blob_given(j->b[k]))
			j->st = read_blob(NULL, j->b[k], j->what[k], j->out[k]);
}

/* 1 when d's images are all in out (unchecked), 0 when not (out freed). */
static int decode_parallel(struct rx_ctx *ctx, const struct rx_capture_desc *d,
                           struct rx_scene *out)
{
	struct decode_job jobs[2] = {
	        {{&d->color}, {"color"}, {&out->color}, RX_OK},
	        {{&d->depth, &d->ir, &d->mask},
	         {"depth", "ir", "mask"},
	         {&out->depth, &out->ir, &out->mask},
	         RX_OK},
	};

	if (rx_ctx_threads(ctx) < 2)
		return 0;
	rx_par_run(2, decode_run, jobs, sizeof(jobs[0]));
	if (jobs[0].st == RX_OK && jobs[1].st == RX_OK)
		return 1;
	rx_scene_free(out);
	memset(out, 0, sizeof(*out));
	return 0;
}

static enum rx_status parse_joints(struct rx_ctx *ctx, const char *text, struct rx_scene *s)
{
	cJSON *obj = NULL, *root = NULL;
	enum rx_status st;

	if (!text || !text[0])
		return RX_OK;
	if ((st = rx_json_parse(ctx, "joints", text, strlen(text), &obj)) != RX_OK)
		return st;
	if (!(root = cJSON_CreateObject()) || !cJSON_AddItemToObject(root, "joints", obj)) {
		cJSON_Delete(obj);
		cJSON_Delete(root);
		return rx_error(ctx, RX_ERR_NOMEM, "joints: out of memory");
	}
	st = rx_scene_parse_joints(ctx, "joints", root, s);
	cJSON_Delete(root);
	return st;
}

enum rx_status rx_scene_from_desc(struct rx_ctx *ctx, const struct rx_capture_desc *d,
                                  struct rx_scene *out)
{
	struct rx_intrinsics *k;
	enum rx_status st;
	int dec;

	if (!out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_scene_from_desc: no output");
	memset(out, 0, sizeof(*out));
	if (!d || !rx_blob_given(&d->color) || !rx_blob_given(&d->depth))
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "scene: a colour and a depth image are needed");
	/* decoded or not, the same checks in the same order: a scene that
	 * fails to decode is decoded again one image at a time, for the
	 * message of the first failure */
	dec = decode_parallel(ctx, d, out);
	if (!dec && (st = read_blob(ctx, &d->color, "color", &out->color)) != RX_OK) {
		if (d->color.path && d->color.path[0]) /* else the message starts with color */
			rx_ctx_prefix_error(ctx, "color: ");
		goto fail;
	}
	if ((st = rx_garment_to_rgb(ctx, "color", &out->color)) != RX_OK)
		goto fail;
	out->width = out->color.width;
	out->height = out->color.height;
	/* An 8-bit depth is a picture of depth, not a measurement: refused. */
	if ((st = read_checked(ctx, dec, &d->depth, "depth", RX_PIX_U16, 1, out->width, out->height,
	                       "the colour image is", &out->depth)) != RX_OK ||
	    (rx_blob_given(&d->ir) &&
	     (st = read_checked(ctx, dec, &d->ir, "ir", RX_PIX_U16, 1, out->width, out->height,
	                        "the colour image is", &out->ir)) != RX_OK) ||
	    (rx_blob_given(&d->mask) &&
	     (st = read_checked(ctx, dec, &d->mask, "mask", RX_PIX_U8, 1, out->width, out->height,
	                        "the colour image is", &out->mask)) != RX_OK))
		goto fail;
	k = &out->intrinsics;
	if (d->has_intrinsics) {
		*k = (struct rx_intrinsics){d->fx, d->fy, d->cx, d->cy};
	} else if (out->width == RX_KINECT2_WIDTH && out->height == RX_KINECT2_HEIGHT) {
		*k = (struct rx_intrinsics){RX_KINECT2_FX, RX_KINECT2_FY, RX_KINECT2_CX,
		                            RX_KINECT2_CY};
	} else {
		st = rx_error(ctx, RX_ERR_INVALID_ARG,
		              "intrinsics: needed for a %dx%d depth image (fx,fy,cx,cy; only "
		              "Kinect v2's 512x424 has defaults)",
		              out->width, out->height);
		goto fail;
	}
	out->depth_unit_m = d->depth_unit_m != 0 ? d->depth_unit_m : 0.001;
	if ((st = parse_joints(ctx, d->joints_json, out)) != RX_OK ||
	    (st = rx_scene_check(ctx, out)) != RX_OK)
		goto fail;
	return RX_OK;
fail:
	rx_scene_free(out);
	return st;
}

enum rx_status rx_garment_from_photo(struct rx_ctx *ctx, const struct rx_blob *photo,
                                     enum rx_garment_type t, const struct rx_blob *mask,
                                     struct rx_garment *out)
{
	enum rx_status st;

	if (!out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_garment_from_photo: no output");
	memset(out, 0, sizeof(*out));
	if (!rx_blob_given(photo))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "photo: not given");
	if (t <= RX_GARMENT_NONE || t > RX_GARMENT_PANTS)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "type: a garment type is needed (%s)",
		                rx_garment_type_names_list());
	out->type = t;
	if ((st = read_blob(ctx, photo, "photo", &out->image)) != RX_OK) {
		if (photo->path && photo->path[0]) /* else the message starts with photo */
			rx_ctx_prefix_error(ctx, "photo: ");
		goto fail;
	}
	if ((st = rx_garment_to_rgb(ctx, "photo", &out->image)) != RX_OK)
		goto fail;
	if (rx_blob_given(mask) &&
	    (st = read_checked(ctx, 0, mask, "mask", RX_PIX_U8, 1, out->image.width,
	                       out->image.height, "the photo is", &out->mask)) != RX_OK)
		goto fail;
	return RX_OK;
fail:
	rx_garment_free(out);
	return st;
}
