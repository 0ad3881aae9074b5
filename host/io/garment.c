/* garment.json bundles: reader and writer. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fs.h"
#include "io/bundle_decode.h"
#include "io/bundle_impl.h"
#include "io/imageio.h"
#include "io/json.h"
#include "io/landmarks.h"
#include "io/names.h"

/* Photos come as gray, RGB or RGBA; retex works on RGB, so gray is
 * replicated and alpha dropped (the mask, not alpha, says what is garment). */
enum rx_status rx_garment_to_rgb(struct rx_ctx *ctx, const char *path, struct rx_image *img)
{
	struct rx_image rgb;
	enum rx_status st;
	char got[32];

	if (img->channels == 3)
		return RX_OK;
	if (img->channels != 1 && img->channels != 4)
		return rx_error(ctx, RX_ERR_FORMAT, "%s: %s, expected 8-bit 1-, 3- or 4-channel",
		                path,
		                rx_bundle_pixdesc(got, sizeof(got), img->type, img->channels));
	if (img->type != RX_PIX_U8)
		return rx_error(ctx, RX_ERR_FORMAT, "%s: %s, expected 8-bit", path,
		                rx_bundle_pixdesc(got, sizeof(got), img->type, img->channels));
	st = rx_image_alloc(ctx, &rgb, img->width, img->height, 3, RX_PIX_U8);
	if (st != RX_OK)
		return st;
	for (size_t i = 0, n = (size_t)img->width * (size_t)img->height; i < n; i++) {
		const uint8_t *s = (const uint8_t *)img->data + i * (size_t)img->channels;
		uint8_t *d = (uint8_t *)rgb.data + i * 3;
		d[0] = s[0];
		d[1] = img->channels == 1 ? s[0] : s[1];
		d[2] = img->channels == 1 ? s[0] : s[2];
	}
	rx_image_free(img);
	*img = rgb;
	return RX_OK;
}

enum rx_status rx_garment_parse_json(struct rx_ctx *ctx, const char *file, const cJSON *root,
                                     struct rx_garment *out)
{
	const cJSON *type;
	enum rx_status st;
	double *pts = NULL;
	int t;

	if ((st = rx_json_check_header(ctx, file, root, "retex-garment")) != RX_OK ||
	    (st = rx_json_get(ctx, file, root, NULL, "type", cJSON_String, 1, &type)) != RX_OK)
		return st;
	t = rx_garment_type_lookup(type->valuestring);
	if (t < 0)
		return rx_error(ctx, RX_ERR_FORMAT, "%s: type: \"%.64s\" unknown (%s)", file,
		                type->valuestring, rx_garment_type_names_list());
	out->type = (enum rx_garment_type)t;
	if ((st = rx_landmarks_read(ctx, file, root, 0, 2, &pts, &out->n_landmarks)) != RX_OK)
		return st;
	out->landmarks = (double(*)[2])pts;
	return RX_OK;
}

enum rx_status rx_garment_read(struct rx_ctx *ctx, const char *dir, struct rx_garment *out)
{
	char file[RX_PATH_MAX], image[RX_PATH_MAX], mask[RX_PATH_MAX];
	cJSON *root = NULL;
	enum rx_status st;

	if (!out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_garment_read: no output");
	memset(out, 0, sizeof(*out));
	if (!dir)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_garment_read: no folder");
	if ((st = rx_fs_join(ctx, file, sizeof(file), dir, "garment.json")) != RX_OK ||
	    (st = rx_json_load(ctx, file, &root)) != RX_OK ||
	    (st = rx_garment_parse_json(ctx, file, root, out)) != RX_OK ||
	    (st = rx_json_get_path(ctx, file, root, NULL, "image", 1, dir, image, sizeof(image))) !=
	            RX_OK ||
	    (st = rx_json_get_path(ctx, file, root, NULL, "mask", 0, dir, mask, sizeof(mask))) !=
	            RX_OK)
		goto fail;
	if ((st = rx_bundle_read_image(ctx, file, "image", image, RX_PIX_U8, 0, 0, 0, NULL,
	                               &out->image)) != RX_OK ||
	    (st = rx_garment_to_rgb(ctx, image, &out->image)) != RX_OK)
		goto fail;
	if (mask[0] && (st = rx_bundle_read_image(ctx, file, "mask", mask, RX_PIX_U8, 1,
	                                          out->image.width, out->image.height,
	                                          "the garment image is", &out->mask)) != RX_OK)
		goto fail;
	cJSON_Delete(root);
	return RX_OK;
fail:
	cJSON_Delete(root);
	rx_garment_free(out);
	return st;
}

enum rx_status rx_garment_write(struct rx_ctx *ctx, const char *dir, const struct rx_garment *g)
{
	struct rx_fs_stage stage;
	cJSON *root = NULL;
	enum rx_status st;
	int ok;

	stage.tmp[0] = '\0';
	if (!dir || !g)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_garment_write: no folder or garment");
	if (g->type <= RX_GARMENT_NONE || g->type > RX_GARMENT_PANTS)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "garment: type %d: must be a garment type",
		                (int)g->type);
	if ((st = rx_bundle_check_image(ctx, "garment image", &g->image, RX_PIX_U8, 3, 0, 0)) !=
	            RX_OK ||
	    (g->mask.data &&
	     (st = rx_bundle_check_image(ctx, "garment mask", &g->mask, RX_PIX_U8, 1,
	                                 g->image.width, g->image.height)) != RX_OK) ||
	    (st = rx_landmarks_check(ctx, "garment", (const double *)g->landmarks, g->n_landmarks,
	                             2)) != RX_OK)
		return st;
	root = cJSON_CreateObject();
	ok = root && rx_json_add(root, "format", cJSON_CreateString("retex-garment")) &&
	     rx_json_add(root, "version", cJSON_CreateNumber(1)) &&
	     rx_json_add(root, "type", cJSON_CreateString(rx_garment_type_name(g->type))) &&
	     rx_json_add(root, "image", cJSON_CreateString("image.png")) &&
	     (!g->mask.data || rx_json_add(root, "mask", cJSON_CreateString("mask.png"))) &&
	     (!g->n_landmarks ||
	      rx_landmarks_add(root, (const double *)g->landmarks, g->n_landmarks, 2));
	if (!ok)
		st = rx_error(ctx, RX_ERR_NOMEM, "%s: out of memory building garment.json", dir);
	else if ((st = rx_fs_stage_begin(ctx, dir, &stage)) == RX_OK &&
	         (st = rx_bundle_stage_image(ctx, &stage, "image.png", &g->image)) == RX_OK &&
	         g->mask.data)
		st = rx_bundle_stage_image(ctx, &stage, "mask.png", &g->mask);
	return rx_bundle_stage_finish(ctx, &stage, "garment.json", root, st);
}
