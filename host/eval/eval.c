#include <math.h>
#include <string.h>

#include "eval/eval.h"

static enum rx_status check(struct rx_ctx *ctx, const struct rx_image *m, const struct rx_truth *t)
{
	if (m->channels != 3 || m->type != RX_PIX_F32 || m->width != t->uv.width ||
	    m->height != t->uv.height)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "eval: mapping %dx%d does not match truth %dx%d", m->width,
		                m->height, t->uv.width, t->uv.height);
	return RX_OK;
}

enum rx_status rx_eval_landmarks(struct rx_ctx *ctx, const struct rx_image *mapping,
                                 const struct rx_garment *g, const struct rx_truth *t,
                                 double max_miss, struct rx_eval_landmarks *out)
{
	enum rx_status st;
	size_t n = g->n_landmarks < t->n_landmarks ? g->n_landmarks : t->n_landmarks;

	memset(out, 0, sizeof(*out));
	if ((st = check(ctx, mapping, t)) != RX_OK)
		return st;
	for (size_t i = 0; i < RX_LANDMARKS_MAX; i++)
		out->err[i] = NAN;
	for (size_t i = 0; i < n; i++) {
		double best = INFINITY, bx = 0, by = 0, e;
		if (!t->landmarks[i][2])
			continue;
		for (int y = 0; y < mapping->height; y++)
			for (int x = 0; x < mapping->width; x++) {
				const float *p = rx_image_f32(mapping, x, y);
				double d;
				if (p[2] != 1.0f)
					continue;
				d = hypot(p[0] - g->landmarks[i][0], p[1] - g->landmarks[i][1]);
				if (d < best) {
					best = d;
					bx = x;
					by = y;
				}
			}
		if (!(best <= max_miss))
			continue;
		e = hypot(bx - t->landmarks[i][0], by - t->landmarks[i][1]);
		out->err[i] = e;
		out->mean_px += e;
		out->mse_px2 += e * e;
		out->n++;
	}
	if (out->n) {
		out->mean_px /= (double)out->n;
		out->mse_px2 /= (double)out->n;
	}
	return RX_OK;
}

enum rx_status rx_eval_dense(struct rx_ctx *ctx, const struct rx_image *mapping,
                             const struct rx_truth *t, double *mean_px, size_t *n)
{
	enum rx_status st;
	double sum = 0;
	size_t k = 0;

	*mean_px = 0;
	*n = 0;
	if ((st = check(ctx, mapping, t)) != RX_OK)
		return st;
	for (int y = 0; y < mapping->height; y++)
		for (int x = 0; x < mapping->width; x++) {
			const float *p = rx_image_f32(mapping, x, y),
			            *q = rx_image_f32(&t->uv, x, y);
			if (p[2] != 1.0f || q[2] != 1.0f)
				continue;
			sum += hypot(p[0] - q[0], p[1] - q[1]);
			k++;
		}
	*mean_px = k ? sum / (double)k : 0;
	*n = k;
	return RX_OK;
}

double rx_eval_inside(const struct rx_image *mapping, const struct rx_image *mask)
{
	size_t in = 0, all = 0;

	for (int y = 0; y < mapping->height; y++)
		for (int x = 0; x < mapping->width; x++) {
			const float *p = rx_image_f32(mapping, x, y);
			long u, v;
			if (p[2] != 1.0f)
				continue;
			all++;
			u = lround(p[0]);
			v = lround(p[1]);
			in += u >= 0 && v >= 0 && u < mask->width && v < mask->height &&
			      *rx_image_u8(mask, (int)u, (int)v);
		}
	return all ? (double)in / (double)all : 0;
}
