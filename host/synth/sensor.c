/* The camera: colour integrates each pixel's samples (lit by a lamp near the
 * camera), depth and IR come from the pixel centre with the Kinect v2's
 * failure modes (noise growing with distance, no reading at grazing angles
 * and on mixed pixels at depth edges, a few holes), IR is active
 * illumination: albedo x cosine / distance^2. */
#include <stdlib.h>
#include <string.h>

#include "synth/synth_impl.h"

static void albedo(const struct sx_look *lk, int mat, const float *uv, double *rgb, double *ir)
{
	const struct sx_body *b = lk->b;

	switch (mat) {
	case SX_MAT_GARMENT: {
		const struct rx_image *im = lk->worn;
		double x = sx_clamp(uv[0], 0, im->width - 1.001);
		double y = sx_clamp(uv[1], 0, im->height - 1.001);
		int x0 = (int)x, y0 = (int)y;
		double fx = x - x0, fy = y - y0;
		for (int c = 0; c < 3; c++)
			rgb[c] = ((1 - fx) * (1 - fy) * rx_image_u8(im, x0, y0)[c] +
			          fx * (1 - fy) * rx_image_u8(im, x0 + 1, y0)[c] +
			          (1 - fx) * fy * rx_image_u8(im, x0, y0 + 1)[c] +
			          fx * fy * rx_image_u8(im, x0 + 1, y0 + 1)[c]) /
			         255.0;
		/* Fabric reflects near-IR fairly evenly whatever its dye. */
		*ir = 0.55 + 0.15 * (rgb[0] + rgb[1] + rgb[2]) / 3;
		return;
	}
	case SX_MAT_SKIN:
		memcpy(rgb, b->skin, 3 * sizeof(double));
		*ir = 0.50;
		return;
	case SX_MAT_HAIR:
		memcpy(rgb, b->hair, 3 * sizeof(double));
		*ir = 0.15;
		return;
	case SX_MAT_TROUSERS:
		memcpy(rgb, b->trousers, 3 * sizeof(double));
		*ir = 0.35;
		return;
	case SX_MAT_SHIRT:
		memcpy(rgb, b->shirt, 3 * sizeof(double));
		*ir = 0.60;
		return;
	case SX_MAT_FLOOR:
		rgb[0] = 0.45;
		rgb[1] = 0.40;
		rgb[2] = 0.34;
		*ir = 0.40;
		return;
	default:
		rgb[0] = 0.82;
		rgb[1] = 0.80;
		rgb[2] = 0.76;
		*ir = 0.70;
		return;
	}
}

/* Camera-space point of sample (i, j) at depth z. */
static sx_v3 sample_point(const struct sx_frame *fr, int i, int j, double z)
{
	return v3((sx_sample_x(fr, i) - fr->cx) / fr->fx * z,
	          (sx_sample_x(fr, j) - fr->cy) / fr->fy * z, z);
}

enum rx_status sx_sensor(struct rx_ctx *ctx, const struct sx_frame *fr, const struct sx_look *lk,
                         struct rx_scene *sc, struct rx_truth *tr)
{
	struct rx_rng rn = rx_rng_stream(lk->seed, 11);
	int W = fr->w / fr->ss, H = fr->h / fr->ss, ss = fr->ss;
	sx_v3 lamp = v3(0.25, -0.45, 0); /* above and beside the camera */
	double noise = lk->noise;
	enum rx_status st;

	st = rx_image_alloc(ctx, &sc->color, W, H, 3, RX_PIX_U8);
	if (st == RX_OK)
		st = rx_image_alloc(ctx, &sc->depth, W, H, 1, RX_PIX_U16);
	if (st == RX_OK)
		st = rx_image_alloc(ctx, &sc->ir, W, H, 1, RX_PIX_U16);
	if (st == RX_OK)
		st = rx_image_alloc(ctx, &sc->mask, W, H, 1, RX_PIX_U8);
	if (st == RX_OK)
		st = rx_image_alloc(ctx, &tr->uv, W, H, 3, RX_PIX_F32);
	if (st != RX_OK)
		return st;

	for (int j = 0; j < H; j++)
		for (int i = 0; i < W; i++) {
			double acc[3] = {0, 0, 0}, zmin = 1e9, zmax = 0, ir = 0;
			int ci = i * ss + ss / 2, cj = j * ss + ss / 2;
			size_t kc = (size_t)cj * fr->w + ci;
			for (int sj = 0; sj < ss; sj++)
				for (int si = 0; si < ss; si++) {
					int x = i * ss + si, y = j * ss + sj;
					size_t k = (size_t)y * fr->w + x;
					double rgb[3], air, z = fr->z[k];
					sx_v3 p = sample_point(fr, x, y, z);
					sx_v3 n = v3(fr->n[3 * k], fr->n[3 * k + 1],
					             fr->n[3 * k + 2]);
					sx_v3 l = v3_norm(v3_sub(lamp, p));
					double lit = fabs(v3_dot(v3_norm(n), l));
					albedo(lk, fr->mat[k], &fr->uv[2 * k], rgb, &air);
					for (int c = 0; c < 3; c++)
						acc[c] += rgb[c] * (0.30 + 0.70 * lit);
					zmin = fmin(zmin, z);
					zmax = fmax(zmax, z);
					if (k == kc) {
						double cosv = fabs(v3_dot(v3_norm(n), v3_norm(p)));
						ir = 9000.0 * air * cosv / (z * z);
					}
				}
			{
				uint8_t *o = rx_image_u8(&sc->color, i, j);
				for (int c = 0; c < 3; c++) {
					double v = 255 * acc[c] / (ss * ss) +
					           1.5 * noise * rx_rng_normal(&rn);
					o[c] = (uint8_t)sx_clamp(floor(v + 0.5), 0, 255);
				}
			}
			{
				double z = fr->z[kc], sigma = 0.0008 + 0.0006 * z * z, d;
				sx_v3 p = sample_point(fr, ci, cj, z);
				sx_v3 n = v3(fr->n[3 * kc], fr->n[3 * kc + 1], fr->n[3 * kc + 2]);
				double cosv = fabs(v3_dot(v3_norm(n), v3_norm(p)));
				int valid = cosv > 0.17 && z < 4.5;
				/* Mixed pixels at depth edges are mostly dropped by the sensor. */
				if (zmax - zmin > 0.03 && rx_rng_unit(&rn) < 0.7 * fmin(noise, 1))
					valid = 0;
				d = z + noise * sigma * rx_rng_normal(&rn);
				*rx_image_u16(&sc->depth, i, j) =
				        valid ? (uint16_t)sx_clamp(floor(d / 0.001 + 0.5), 1, 65535)
				              : 0;
				ir += noise * (15 + 0.02 * ir) * rx_rng_normal(&rn);
				*rx_image_u16(&sc->ir, i, j) =
				        (uint16_t)sx_clamp(floor(ir + 0.5), 0, 65535);
			}
			if (fr->mat[kc] == SX_MAT_GARMENT) {
				float *u = rx_image_f32(&tr->uv, i, j);
				*rx_image_u8(&sc->mask, i, j) = 255;
				u[0] = fr->uv[2 * kc];
				u[1] = fr->uv[2 * kc + 1];
				u[2] = 1;
			}
		}
	/* A few holes where the sensor saw nothing (dark or specular spots). */
	{
		int holes = (int)floor(noise * rx_rng_range(&rn, 4, 9));
		for (int h = 0; h < holes; h++) {
			double cx = rx_rng_range(&rn, 0.3, 0.7) * W,
			       cy = rx_rng_range(&rn, 0.2, 0.8) * H;
			double rx = rx_rng_range(&rn, 1.2, 4), ry = rx_rng_range(&rn, 1.2, 4);
			for (int j = (int)(cy - ry); j <= (int)(cy + ry) + 1; j++)
				for (int i = (int)(cx - rx); i <= (int)(cx + rx) + 1; i++) {
					double dx = (i - cx) / rx, dy = (j - cy) / ry;
					if (i >= 0 && j >= 0 && i < W && j < H &&
					    dx * dx + dy * dy <= 1)
						*rx_image_u16(&sc->depth, i, j) = 0;
				}
		}
	}
	return RX_OK;
}
