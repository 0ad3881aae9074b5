/* Synthetic contours for the registration tests and benchmark: a T-shirt-shaped closed
 * polygon in [0,1]², sampled by arc length, and a known smooth TPS warp. */
#ifndef RX_BENCH_REG_SHAPES_H
#define RX_BENCH_REG_SHAPES_H

#include <math.h>
#include <stddef.h>

/* Counter-clockwise outline: neck, shoulder, sleeve, body, hem. */
static const double shirt_poly[][2] = {
        {0.38, 0.02}, {0.50, 0.10}, {0.62, 0.02}, {0.80, 0.08}, {1.00, 0.30},
        {0.88, 0.42}, {0.76, 0.32}, {0.76, 1.00}, {0.24, 1.00}, {0.24, 0.32},
        {0.12, 0.42}, {0.00, 0.30}, {0.20, 0.08},
};
#define SHIRT_NV (sizeof(shirt_poly) / sizeof(shirt_poly[0]))

static inline double shirt_length(void)
{
	double len = 0;

	for (size_t i = 0; i < SHIRT_NV; i++) {
		const double *a = shirt_poly[i], *b = shirt_poly[(i + 1) % SHIRT_NV];
		len += hypot(b[0] - a[0], b[1] - a[1]);
	}
	return len;
}

/* The outline's point at arc length s (taken modulo the length). */
static inline void shirt_at(double s, double out[2])
{
	double len = shirt_length();

	s = fmod(s, len);
	if (s < 0)
		s += len;
	for (size_t i = 0; i < SHIRT_NV; i++) {
		const double *a = shirt_poly[i], *b = shirt_poly[(i + 1) % SHIRT_NV];
		double e = hypot(b[0] - a[0], b[1] - a[1]);
		if (s <= e || i == SHIRT_NV - 1) {
			double u = e > 0 ? fmin(s / e, 1.0) : 0;
			out[0] = a[0] + u * (b[0] - a[0]);
			out[1] = a[1] + u * (b[1] - a[1]);
			return;
		}
		s -= e;
	}
}

/* n points, uniform in arc length, starting at fraction phase of a step. */
static inline void shirt_sample(size_t n, double phase, double (*out)[2])
{
	double len = shirt_length();

	for (size_t i = 0; i < n; i++)
		shirt_at((i + phase) * len / n, out[i]);
}

/* The known warp: an affine part (rotation, anisotropic scale, shear) plus a
 * thin-plate spline on five centres; displacements up to ~0.1. Inline so
 * that a user of only some of these draws no unused-function warning. */
static inline void known_warp(const double p[2], double out[2])
{
	static const double c[5][2] = {{0.3, 0.3}, {0.7, 0.3}, {0.5, 0.8}, {0.2, 0.9}, {0.8, 0.9}};
	static const double v[5][2] = {
	        {0.10, -0.06}, {-0.08, 0.05}, {0.06, 0.08}, {-0.05, -0.07}, {-0.03, 0.00}};
	double x = 0.05 + 0.95 * p[0] + 0.06 * p[1], y = 0.02 - 0.04 * p[0] + 1.03 * p[1];

	for (int k = 0; k < 5; k++) {
		double r2 =
		        (p[0] - c[k][0]) * (p[0] - c[k][0]) + (p[1] - c[k][1]) * (p[1] - c[k][1]);
		double u = r2 > 0 ? 0.5 * r2 * log(r2) : 0;
		x += u * v[k][0];
		y += u * v[k][1];
	}
	out[0] = x;
	out[1] = y;
}

#endif
