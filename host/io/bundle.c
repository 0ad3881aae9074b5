#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/bundle_decode.h"
#include "io/bundle_impl.h"
#include "io/json.h"
#include "io/imageio.h"

enum rx_status rx_bundle_path_inside(struct rx_ctx *ctx, const char *file, const char *field,
                                     const char *dir, const char *name, const char *path)
{
	char rdir[PATH_MAX], rpath[PATH_MAX];
	size_t n;

	if (!realpath(dir, rdir))
		return rx_error(ctx, RX_ERR_IO, "%s: bundle folder %s: %s", file, dir,
		                strerror(errno));
	/* Nothing there (or a link to nothing): the reader says it cannot open
	 * it; any other failure to resolve is a refusal. */
	if (!realpath(path, rpath))
		return errno == ENOENT
		               ? RX_OK
		               : rx_error(ctx, RX_ERR_FORMAT, "%s: %s: \"%s\": cannot resolve: %s",
		                          file, field, name, strerror(errno));
	n = strlen(rdir);
	if (n == 1) /* the bundle is "/" */
		n = 0;
	if (strncmp(rpath, rdir, n) != 0 || rpath[n] != '/')
		return rx_error(
		        ctx, RX_ERR_FORMAT,
		        "%s: %s: \"%s\": a symbolic link leads out of the bundle folder (to %s)",
		        file, field, name, rpath);
	return RX_OK;
}

const char *rx_bundle_pixdesc(char *buf, size_t n, enum rx_pixtype type, int channels)
{
	const char *t = type == RX_PIX_U8 ? "8-bit" : type == RX_PIX_U16 ? "16-bit" : "float";

	snprintf(buf, n, "%s %d-channel", t, channels);
	return buf;
}

enum rx_status rx_bundle_read_image(struct rx_ctx *ctx, const char *json_file, const char *field,
                                    const char *path, enum rx_pixtype type, int channels, int w,
                                    int h, const char *size_from, struct rx_image *out)
{
	enum rx_status st = rx_png_read(ctx, path, out);

	if (st != RX_OK) {
		rx_ctx_prefix_error(ctx, "%s: %s: ", json_file, field);
		return st;
	}
	return rx_bundle_check_decoded(ctx, path, type, channels, w, h, size_from, out);
}

enum rx_status rx_bundle_check_decoded(struct rx_ctx *ctx, const char *path, enum rx_pixtype type,
                                       int channels, int w, int h, const char *size_from,
                                       struct rx_image *out)
{
	char got[32], want[32];
	enum rx_status st;

	if (out->type != type || (channels && out->channels != channels)) {
		rx_bundle_pixdesc(got, sizeof(got), out->type, out->channels);
		if (channels)
			rx_bundle_pixdesc(want, sizeof(want), type, channels);
		else
			rx_bundle_pixdesc(want, sizeof(want), type, out->channels);
		st = rx_error(ctx, RX_ERR_FORMAT, "%s: %s, expected %s", path, got, want);
		goto fail;
	}
	if (w > 0 && (out->width != w || out->height != h)) {
		st = rx_error(ctx, RX_ERR_FORMAT, "%s: size %dx%d, %s %dx%d", path, out->width,
		              out->height, size_from, w, h);
		goto fail;
	}
	return RX_OK;
fail:
	rx_image_free(out);
	return st;
}

enum rx_status rx_bundle_check_image(struct rx_ctx *ctx, const char *what,
                                     const struct rx_image *img, enum rx_pixtype type, int channels,
                                     int w, int h)
{
	char got[32], want[32];

	if (!img->data)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "%s: no pixel data", what);
	if (img->type != type || img->channels != channels)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "%s: %s, expected %s", what,
		                rx_bundle_pixdesc(got, sizeof(got), img->type, img->channels),
		                rx_bundle_pixdesc(want, sizeof(want), type, channels));
	if (img->width < 1 || img->height < 1 || img->width > RX_IMAGE_MAX_SIDE ||
	    img->height > RX_IMAGE_MAX_SIDE)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "%s: size %dx%d: each side must be 1..%d",
		                what, img->width, img->height, RX_IMAGE_MAX_SIDE);
	if (w > 0 && (img->width != w || img->height != h))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "%s: size %dx%d, expected %dx%d", what,
		                img->width, img->height, w, h);
	return RX_OK;
}

void rx_scene_free(struct rx_scene *s)
{
	if (!s)
		return;
	rx_image_free(&s->color);
	rx_image_free(&s->depth);
	rx_image_free(&s->ir);
	rx_image_free(&s->mask);
	memset(s, 0, sizeof(*s));
}

void rx_garment_free(struct rx_garment *g)
{
	if (!g)
		return;
	rx_image_free(&g->image);
	rx_image_free(&g->mask);
	free(g->landmarks);
	memset(g, 0, sizeof(*g));
}

void rx_truth_free(struct rx_truth *t)
{
	if (!t)
		return;
	rx_image_free(&t->uv);
	free(t->landmarks);
	memset(t, 0, sizeof(*t));
}

enum rx_status rx_bundle_stage_image(struct rx_ctx *ctx, const struct rx_fs_stage *stage,
                                     const char *name, const struct rx_image *img)
{
	char path[RX_PATH_MAX];
	enum rx_status st = rx_fs_join(ctx, path, sizeof(path), stage->tmp, name);

	if (st != RX_OK)
		return st;
	return img->type == RX_PIX_F32 ? rx_pfm_write(ctx, path, img)
	                               : rx_png_write(ctx, path, img);
}

enum rx_status rx_bundle_stage_finish(struct rx_ctx *ctx, struct rx_fs_stage *stage,
                                      const char *name, cJSON *root, enum rx_status st)
{
	char path[RX_PATH_MAX];

	if (st == RX_OK && (st = rx_fs_join(ctx, path, sizeof(path), stage->tmp, name)) == RX_OK &&
	    (st = rx_json_save(ctx, path, root)) == RX_OK)
		st = rx_fs_stage_commit(ctx, stage);
	if (st != RX_OK)
		rx_fs_stage_abort(stage);
	cJSON_Delete(root);
	return st;
}
