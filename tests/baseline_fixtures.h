/* A t-shirt-shaped polygon, a smooth non-affine deformation of the plane and
 * helpers to sample or rasterise them: the known deformation the baseline
 * tests (206 CPD, 207 NRICP) must recover. */
#ifndef RX_TESTS_BASELINE_FIXTURES_H
#define RX_TESTS_BASELINE_FIXTURES_H

#include <math.h>
#include <stdlib.h>

#include "core/image.h"

/* Neck, right shoulder, right sleeve, body, left sleeve, left shoulder
 * (pixels, about 360 × 280). */
static const double fx_tshirt[][2] = {
        {160, 20},  {240, 20},  {300, 40},  {380, 100}, {345, 150}, {290, 115},
        {290, 300}, {110, 300}, {110, 115}, {55, 150},  {20, 100},  {100, 40},
};
#define FX_TSHIRT_N (sizeof(fx_tshirt) / sizeof(fx_tshirt[0]))

/* A smooth warp: an affine part (scale, shear, shift) and a bend of up to
 * about 10 px, the kind of change between a flat and a worn garment. */
static inline void fx_warp(const double p[2], double out[2])
{
	double x = p[0], y = p[1];
	out[0] = 0.9 * x + 0.08 * y + 30 + 9 * sin(y / 70.0);
	out[1] = -0.05 * x + 1.05 * y + 10 + 7 * sin(x / 90.0);
}

static inline int fx_inside(const double (*poly)[2], size_t n, double x, double y)
{
	int in = 0;
	for (size_t i = 0, j = n - 1; i < n; j = i++)
		if ((poly[i][1] > y) != (poly[j][1] > y) &&
		    x < (poly[j][0] - poly[i][0]) * (y - poly[i][1]) / (poly[j][1] - poly[i][1]) +
		                    poly[i][0])
			in = !in;
	return in;
}

/* The polygon's edges sampled every step px (at most cap points). */
static inline size_t fx_outline(const double (*poly)[2], size_t n, double step, double (*out)[2],
                                size_t cap)
{
	size_t k = 0;
	for (size_t i = 0; i < n; i++) {
		const double *a = poly[i], *b = poly[(i + 1) % n];
		double len = hypot(b[0] - a[0], b[1] - a[1]);
		int s = (int)ceil(len / step);
		for (int j = 0; j < s && k < cap; j++, k++) {
			out[k][0] = a[0] + (b[0] - a[0]) * j / s;
			out[k][1] = a[1] + (b[1] - a[1]) * j / s;
		}
	}
	return k;
}

/* The polygon's inside as a U8 mask of w × h (255 inside). */
static inline int fx_mask(const double (*poly)[2], size_t n, int w, int h, struct rx_image *m)
{
	m->width = w;
	m->height = h;
	m->channels = 1;
	m->type = RX_PIX_U8;
	m->data = calloc((size_t)w * (size_t)h, 1);
	if (!m->data)
		return -1;
	for (int y = 0; y < h; y++)
		for (int x = 0; x < w; x++)
			((unsigned char *)m->data)[(size_t)y * (size_t)w + (size_t)x] =
			        fx_inside(poly, n, x, y) ? 255 : 0;
	return 0;
}

#endif
