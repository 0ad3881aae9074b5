/* A real flat photo as the garment (rx_synth_params.photo): the procedural
 * flat of the same type and layout is draped as always, and every one of its
 * points shows the photo pixel B(q) of its procedural pixel q. B is a smooth
 * map of the procedural mask onto the photo's mask (non-rigid CPD of the two
 * masks' points, the displacements blended between them), so the photo's
 * sleeves go where the procedural sleeves go. The alpha test is the photo's
 * mask at B(q), and the truth is B(q) wherever the garment is drawn: the
 * ground truth stays exact, whatever B's own accuracy, because it is what
 * the renderer draws. */
#include <stdlib.h>
#include <string.h>

#include "register/cpd.h"
#include "synth/synth_impl.h"

#define PHOTO_POINTS 600 /* per mask, on a square grid */
#define PHOTO_NEAR   8

/* About n points on a grid over the set pixels of mask (U8, non-zero). */
static enum rx_status grid_points(struct rx_ctx *ctx, const struct rx_image *mask, int thr,
                                  size_t n, double (**out)[2], size_t *m)
{
	size_t area = 0, cap;
	double h;

	*out = NULL;
	*m = 0;
	for (int y = 0; y < mask->height; y++)
		for (int x = 0; x < mask->width; x++)
			area += *rx_image_u8(mask, x, y) >= thr;
	if (area < 64)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "synth: photo: the garment mask is empty");
	h = sqrt((double)area / (double)n);
	cap = (size_t)((mask->width / h + 2) * (mask->height / h + 2));
	if (!(*out = rx_alloc_array(cap, sizeof(**out))))
		return rx_error(ctx, RX_ERR_NOMEM, "synth: out of memory");
	for (double y = h / 2; y < mask->height; y += h)
		for (double x = h / 2; x < mask->width; x += h)
			if (*m < cap && *rx_image_u8(mask, (int)x, (int)y) >= thr) {
				(*out)[*m][0] = x;
				(*out)[*m][1] = y;
				(*m)++;
			}
	return RX_OK;
}

enum rx_status sx_photo_map(struct rx_ctx *ctx, const struct rx_image *coverage,
                            const struct rx_image *photo_mask, struct sx_photo *out)
{
	double(*x)[2] = NULL, (*t)[2] = NULL;
	size_t n;
	struct rx_cpd_opts o;
	enum rx_status st;
	double lo[2][2] = {{1e30, 1e30}, {1e30, 1e30}}, hi[2][2] = {{-1e30, -1e30}, {-1e30, -1e30}};

	memset(out, 0, sizeof(*out));
	if ((st = grid_points(ctx, coverage, 128, PHOTO_POINTS, &out->y, &out->m)) != RX_OK ||
	    (st = grid_points(ctx, photo_mask, 1, PHOTO_POINTS, &x, &n)) != RX_OK)
		goto fail;
	if (!(t = rx_alloc_array(out->m, sizeof(*t)))) {
		st = rx_error(ctx, RX_ERR_NOMEM, "synth: out of memory");
		goto fail;
	}
	rx_cpd_defaults(&o);
	if ((st = rx_cpd_run(ctx, (const double(*)[2])x, n, (const double(*)[2])out->y, out->m, &o,
	                     t, NULL)) != RX_OK)
		goto fail;
	for (size_t j = 0; j < out->m; j++)
		for (int c = 0; c < 2; c++) {
			lo[0][c] = fmin(lo[0][c], out->y[j][c]);
			hi[0][c] = fmax(hi[0][c], out->y[j][c]);
			lo[1][c] = fmin(lo[1][c], t[j][c]);
			hi[1][c] = fmax(hi[1][c], t[j][c]);
			t[j][c] -= out->y[j][c]; /* t becomes the displacement */
		}
	out->d = t;
	out->scale = sqrt((hi[1][0] - lo[1][0]) * (hi[1][1] - lo[1][1]) /
	                  ((hi[0][0] - lo[0][0]) * (hi[0][1] - lo[0][1])));
	free(x);
	return RX_OK;
fail:
	free(x);
	free(t);
	sx_photo_free(out);
	return st;
}

void sx_photo_apply(const struct sx_photo *pm, double px, double py, double *qx, double *qy)
{
	double best[PHOTO_NEAR], sw = 0, dx = 0, dy = 0;
	size_t idx[PHOTO_NEAR], k = 0;

	for (size_t j = 0; j < pm->m; j++) {
		double d = (pm->y[j][0] - px) * (pm->y[j][0] - px) +
		           (pm->y[j][1] - py) * (pm->y[j][1] - py);
		size_t i;
		if (k == PHOTO_NEAR && d >= best[PHOTO_NEAR - 1])
			continue;
		i = k < PHOTO_NEAR ? k++ : PHOTO_NEAR - 1;
		for (; i > 0 && best[i - 1] > d; i--) {
			best[i] = best[i - 1];
			idx[i] = idx[i - 1];
		}
		best[i] = d;
		idx[i] = j;
	}
	/* Smooth between points: weights fall over the grid's own spacing. */
	for (size_t i = 0; i < k; i++) {
		double w = 1 / (best[i] + best[k - 1] + 1);
		dx += w * pm->d[idx[i]][0];
		dy += w * pm->d[idx[i]][1];
		sw += w;
	}
	*qx = px + (sw > 0 ? dx / sw : 0);
	*qy = py + (sw > 0 ? dy / sw : 0);
}

void sx_photo_free(struct sx_photo *pm)
{
	free(pm->y);
	free(pm->d);
	memset(pm, 0, sizeof(*pm));
}

static enum rx_status copy_image(struct rx_ctx *ctx, const struct rx_image *src,
                                 struct rx_image *dst)
{
	struct rx_image t = {0};
	enum rx_status st =
	        rx_image_alloc(ctx, &t, src->width, src->height, src->channels, src->type);

	if (st != RX_OK)
		return st;
	memcpy(t.data, src->data, rx_image_bytes(src));
	rx_image_free(dst);
	*dst = t;
	return RX_OK;
}

enum rx_status sx_photo_garment(struct rx_ctx *ctx, const struct rx_garment *photo,
                                struct rx_image *coverage, struct sx_photo *pm,
                                struct rx_garment *g)
{
	const struct rx_image *im = &photo->image, *mk = &photo->mask;
	enum rx_status st;

	if (!im->data || im->type != RX_PIX_U8 || im->channels != 3 || !mk->data ||
	    mk->type != RX_PIX_U8 || mk->channels != 1 || mk->width != im->width ||
	    mk->height != im->height)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "synth: photo: needs an RGB image and a mask of its size");
	if ((st = sx_photo_map(ctx, coverage, mk, pm)) != RX_OK ||
	    (st = copy_image(ctx, im, &g->image)) != RX_OK ||
	    (st = copy_image(ctx, mk, &g->mask)) != RX_OK)
		return st;
	for (size_t i = 0; i < (size_t)mk->width * (size_t)mk->height; i++)
		((uint8_t *)g->mask.data)[i] = ((uint8_t *)g->mask.data)[i] ? 255 : 0;
	/* The alpha test is the photo's mask now. */
	return copy_image(ctx, &g->mask, coverage);
}
