/* truth.json bundles (synthetic ground truth): reader and writer. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fs.h"
#include "io/bundle_decode.h"
#include "io/bundle_impl.h"
#include "io/imageio.h"
#include "io/json.h"
#include "io/landmarks.h"

/* uv holds garment x, y, 1 on garment pixels and 0, 0, 0 elsewhere; anything
 * else means the file is not what the format says. st is the status to
 * report (FORMAT reading, INVALID_ARG writing). */
static enum rx_status check_uv(struct rx_ctx *ctx, const char *what, const struct rx_image *uv,
                               enum rx_status st)
{
	for (int y = 0; y < uv->height; y++)
		for (int x = 0; x < uv->width; x++) {
			const float *p = rx_image_f32(uv, x, y);
			if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]))
				return rx_error(ctx, st, "%s: pixel (%d, %d): not finite", what, x,
				                y);
			if (p[2] != 0 && p[2] != 1)
				return rx_error(
				        ctx, st,
				        "%s: pixel (%d, %d): third channel %g, must be 0 or 1",
				        what, x, y, p[2]);
			if (p[2] == 0 && (p[0] != 0 || p[1] != 0))
				return rx_error(ctx, st,
				                "%s: pixel (%d, %d): off garment (third channel 0) "
				                "but x, y not 0",
				                what, x, y);
		}
	return RX_OK;
}

enum rx_status rx_truth_parse_json(struct rx_ctx *ctx, const char *file, const cJSON *root,
                                   struct rx_truth *out)
{
	enum rx_status st;
	double *pts = NULL;

	if ((st = rx_json_check_header(ctx, file, root, "retex-truth")) != RX_OK ||
	    (st = rx_landmarks_read(ctx, file, root, 1, 3, &pts, &out->n_landmarks)) != RX_OK)
		return st;
	out->landmarks = (double(*)[3])pts;
	return RX_OK;
}

enum rx_status rx_truth_check_uv(struct rx_ctx *ctx, const char *uv, const struct rx_image *img,
                                 int width, int height)
{
	char got[32];

	if (img->type != RX_PIX_F32 || img->channels != 3)
		return rx_error(ctx, RX_ERR_FORMAT, "%s: %s, expected float 3-channel", uv,
		                rx_bundle_pixdesc(got, sizeof(got), img->type, img->channels));
	if (img->width != width || img->height != height)
		return rx_error(ctx, RX_ERR_FORMAT, "%s: size %dx%d, the scene is %dx%d", uv,
		                img->width, img->height, width, height);
	return check_uv(ctx, uv, img, RX_ERR_FORMAT);
}

enum rx_status rx_truth_read(struct rx_ctx *ctx, const char *dir, int width, int height,
                             struct rx_truth *out)
{
	char file[RX_PATH_MAX], uv[RX_PATH_MAX];
	cJSON *root = NULL;
	enum rx_status st;

	if (!out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_truth_read: no output");
	memset(out, 0, sizeof(*out));
	if (!dir || width < 1 || height < 1)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_truth_read: no folder or bad size");
	if ((st = rx_fs_join(ctx, file, sizeof(file), dir, "truth.json")) != RX_OK ||
	    (st = rx_json_load(ctx, file, &root)) != RX_OK ||
	    (st = rx_truth_parse_json(ctx, file, root, out)) != RX_OK ||
	    (st = rx_json_get_path(ctx, file, root, NULL, "uv", 1, dir, uv, sizeof(uv))) != RX_OK)
		goto fail;
	st = rx_pfm_read(ctx, uv, &out->uv);
	if (st != RX_OK) {
		rx_ctx_prefix_error(ctx, "%s: uv: ", file);
		goto fail;
	}
	if ((st = rx_truth_check_uv(ctx, uv, &out->uv, width, height)) != RX_OK)
		goto fail;
	cJSON_Delete(root);
	return RX_OK;
fail:
	cJSON_Delete(root);
	rx_truth_free(out);
	return st;
}

enum rx_status rx_truth_write(struct rx_ctx *ctx, const char *dir, const struct rx_truth *t)
{
	struct rx_fs_stage stage;
	cJSON *root = NULL;
	enum rx_status st;
	int ok;

	stage.tmp[0] = '\0';
	if (!dir || !t)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_truth_write: no folder or truth");
	if ((st = rx_bundle_check_image(ctx, "truth uv", &t->uv, RX_PIX_F32, 3, 0, 0)) != RX_OK ||
	    (st = check_uv(ctx, "truth uv", &t->uv, RX_ERR_INVALID_ARG)) != RX_OK ||
	    (st = rx_landmarks_check(ctx, "truth", (const double *)t->landmarks, t->n_landmarks,
	                             3)) != RX_OK)
		return st;
	root = cJSON_CreateObject();
	ok = root && rx_json_add(root, "format", cJSON_CreateString("retex-truth")) &&
	     rx_json_add(root, "version", cJSON_CreateNumber(1)) &&
	     rx_json_add(root, "uv", cJSON_CreateString("uv.pfm")) &&
	     rx_landmarks_add(root, (const double *)t->landmarks, t->n_landmarks, 3);
	if (!ok)
		st = rx_error(ctx, RX_ERR_NOMEM, "%s: out of memory building truth.json", dir);
	else if ((st = rx_fs_stage_begin(ctx, dir, &stage)) == RX_OK)
		st = rx_bundle_stage_image(ctx, &stage, "uv.pfm", &t->uv);
	return rx_bundle_stage_finish(ctx, &stage, "truth.json", root, st);
}
