/* Checks shared by the segmentation tests: the contour conventions of
 * segment/contour.h, verified independently of how contour.c gets there. */
#ifndef RX_TESTS_SEGCHECK_H
#define RX_TESTS_SEGCHECK_H

#include <math.h>
#include <string.h>

#include "rxtest.h"
#include "segment/contour.h"

static double segchk_shoelace(const struct rx_segment_contour *c)
{
	double a = 0;
	for (size_t i = 0; i < c->n; i++) {
		const double *p = c->pts[i], *q = c->pts[(i + 1) % c->n];
		a += p[0] * q[1] - q[0] * p[1];
	}
	return a;
}

static double segchk_cross(const double *o, const double *a, const double *b)
{
	return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

/* Proper or touching intersection of segments ab and cd. */
static int segchk_intersect(const double *a, const double *b, const double *c, const double *d)
{
	double d1 = segchk_cross(c, d, a), d2 = segchk_cross(c, d, b);
	double d3 = segchk_cross(a, b, c), d4 = segchk_cross(a, b, d);
	if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) &&
	    ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
		return 1;
	return 0;
}

/* Number of pairs of non-adjacent edges that cross. */
static size_t segchk_crossings(const struct rx_segment_contour *c)
{
	size_t n = c->n, bad = 0;
	for (size_t i = 0; i < n; i++)
		for (size_t j = i + 2; j < n; j++) {
			if (i == 0 && j == n - 1)
				continue;
			bad += segchk_intersect(c->pts[i], c->pts[(i + 1) % n], c->pts[j],
			                        c->pts[(j + 1) % n]);
		}
	return bad;
}

/* Walks the full contour and finds where each resampled point lies on it
 * (arc length from the start); checks that each lies on it and that the
 * spacing is uniform within tol (relative) all round, wrap included.
 * A pixel outline can run out along a one-pixel spike and back over the
 * same pixels (a frayed edge, a thread), so a point can lie on several
 * segments at once: of the positions at or after the previous point's, the
 * one nearest a uniform step on is taken. A non-uniform resampling still
 * fails: no position of such a point is a uniform step on. */
static void segchk_spacing(const struct rx_segment_contour *full,
                           const struct rx_segment_contour *r, double tol, const char *what)
{
	double total = 0, prev = 0, worst = 0, step;
	size_t seg = 0, off = 0;

	for (size_t i = 0; i < full->n; i++) {
		const double *p = full->pts[i], *q = full->pts[(i + 1) % full->n];
		total += hypot(q[0] - p[0], q[1] - p[1]);
	}
	step = total / (double)r->n;
	for (size_t j = 0; j < r->n; j++) {
		const double *x = r->pts[j];
		double s = -1, cum = 0, want = j ? prev + step : 0;
		size_t best = seg;

		for (size_t i = 0; i < full->n; i++) {
			const double *p = full->pts[i], *q = full->pts[(i + 1) % full->n];
			double len = hypot(q[0] - p[0], q[1] - p[1]);
			double t = len > 0 ? ((x[0] - p[0]) * (q[0] - p[0]) +
			                      (x[1] - p[1]) * (q[1] - p[1])) /
			                             (len * len)
			                   : 0;
			double e[2] = {p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])};
			double at = cum + t * len;

			cum += len;
			if (i < seg || !(t >= -1e-9 && t <= 1 + 1e-9) ||
			    !(hypot(e[0] - x[0], e[1] - x[1]) < 1e-6) || at < prev - 1e-9)
				continue;
			if (s < 0 || fabs(at - want) < fabs(s - want)) {
				s = at;
				best = i;
			}
		}
		if (s < 0) {
			off++;
			break;
		}
		if (j > 0)
			worst = fmax(worst, fabs((s - prev) / step - 1));
		prev = s;
		seg = best;
	}
	if (!off)
		worst = fmax(worst, fabs((total - prev) / step - 1));
	RXT_CHECK(off == 0, "%s: resampled points lie on the contour, in order", what);
	RXT_CHECK(worst <= tol, "%s: arc-length spacing within %.0f%% of uniform (worst %.3f%%)",
	          what, tol * 100, worst * 100);
}

/* Every convention of contour.h on the mask's contour resampled to k. */
static void segchk_contour(struct rx_ctx *ctx, const struct rx_image *mask, size_t k,
                           const char *what)
{
	struct rx_segment_contour full = {0}, r = {0}, r2 = {0}, nrm = {0};
	struct rx_segment_norm t;
	double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300}, back[2], err = 0;

	RXT_OK(ctx, rx_segment_contour(ctx, mask, &full));
	RXT_OK(ctx, rx_segment_resample(ctx, &full, k, &r));
	if (r.n != k) {
		RXT_CHECK(0, "%s: %zu points, want %zu", what, r.n, k);
		goto out;
	}
	RXT_CHECK(segchk_shoelace(&full) < 0 && segchk_shoelace(&r) < 0,
	          "%s: counter-clockwise as displayed", what);
	RXT_CHECK(segchk_crossings(&r) == 0, "%s: no self-intersection (%zu crossings)", what,
	          segchk_crossings(&r));
	segchk_spacing(&full, &r, 0.01, what);
	RXT_CHECK(memcmp(r.pts[0], full.pts[0], sizeof(r.pts[0])) == 0, "%s: starts at the start",
	          what);
	/* Points are on the boundary: the pixel under each one is on, or one
	 * of the 2 x 2 round it is (a point between two boundary pixels). */
	for (size_t i = 0; i < r.n; i++) {
		int x0 = (int)floor(r.pts[i][0]), y0 = (int)floor(r.pts[i][1]), on = 0;
		for (int dy = 0; dy < 2; dy++)
			for (int dx = 0; dx < 2; dx++) {
				int x = x0 + dx, y = y0 + dy;
				on |= x >= 0 && y >= 0 && x < mask->width && y < mask->height &&
				      *rx_image_u8(mask, x, y) != 0;
			}
		if (!on) {
			RXT_CHECK(on, "%s: point %zu (%.2f, %.2f) on the mask", what, i,
			          r.pts[i][0], r.pts[i][1]);
			break;
		}
	}
	/* Same mask, same contour. */
	RXT_OK(ctx, rx_segment_resample(ctx, &full, k, &r2));
	RXT_CHECK(r2.n == r.n && memcmp(r2.pts, r.pts, r.n * sizeof(*r.pts)) == 0,
	          "%s: deterministic", what);
	/* Normalised into [0, 1] with the longer side spanning it, and back. */
	RXT_OK(ctx, rx_segment_normalize(ctx, &r, &nrm, &t));
	for (size_t i = 0; i < nrm.n; i++)
		for (int d = 0; d < 2; d++) {
			lo[d] = fmin(lo[d], nrm.pts[i][d]);
			hi[d] = fmax(hi[d], nrm.pts[i][d]);
		}
	RXT_CHECK(lo[0] == 0 && lo[1] == 0 && fmax(hi[0], hi[1]) == 1 && fmin(hi[0], hi[1]) <= 1,
	          "%s: normalised to [0,1]: %g..%g, %g..%g", what, lo[0], hi[0], lo[1], hi[1]);
	for (size_t i = 0; i < nrm.n; i++) {
		rx_segment_denormalize(&t, nrm.pts[i], back);
		err = fmax(err, hypot(back[0] - r.pts[i][0], back[1] - r.pts[i][1]));
	}
	RXT_CHECK(err < 1e-9, "%s: normalisation maps back (%.3g px)", what, err);
out:
	rx_segment_contour_free(&full);
	rx_segment_contour_free(&r);
	rx_segment_contour_free(&r2);
	rx_segment_contour_free(&nrm);
}

#endif
