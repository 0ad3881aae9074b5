/* Outer contours: extraction, orientation, canonical start, resampling,
 * normalisation (contour.h states the conventions). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/cvwrap.h"
#include "segment/contour.h"

void rx_segment_contour_free(struct rx_segment_contour *c)
{
	if (!c)
		return;
	free(c->pts);
	memset(c, 0, sizeof(*c));
}

/* Shoelace sum: negative for counter-clockwise as displayed (y down). */
static double shoelace(const double (*p)[2], size_t n)
{
	double a = 0;
	for (size_t i = 0; i < n; i++) {
		const double *q = p[i], *r = p[(i + 1) % n];
		a += q[0] * r[1] - r[0] * q[1];
	}
	return a;
}

/* The polygon's area centroid x (the mean of the points if it has no area). */
static double centroid_x(const double (*p)[2], size_t n)
{
	double a = 0, cx = 0, mean = 0;
	for (size_t i = 0; i < n; i++) {
		const double *q = p[i], *r = p[(i + 1) % n];
		double c = q[0] * r[1] - r[0] * q[1];
		a += c;
		cx += (q[0] + r[0]) * c;
		mean += q[0] / (double)n;
	}
	return fabs(a) > 1e-9 ? cx / (3 * a) : mean;
}

/* The canonical start: the top-most point where x = cx meets the polygon.
 * Returns the index of the edge (i, i+1) it lies on and the point. */
static size_t canonical_start(const double (*p)[2], size_t n, double cx, double s[2])
{
	size_t best = 0;
	double best_y = INFINITY;

	for (size_t i = 0; i < n; i++) {
		const double *q = p[i], *r = p[(i + 1) % n];
		double lo = fmin(q[0], r[0]), hi = fmax(q[0], r[0]), y;
		if (cx < lo || cx > hi)
			continue;
		if (hi - lo < 1e-12)
			y = fmin(q[1], r[1]);
		else
			y = q[1] + (cx - q[0]) / (r[0] - q[0]) * (r[1] - q[1]);
		if (y < best_y) {
			best_y = y;
			best = i;
		}
	}
	/* The centroid of a polygon is within its x range, so some edge meets
	 * the line; should rounding say otherwise, the first vertex is the start. */
	if (!isfinite(best_y)) {
		s[0] = p[0][0];
		s[1] = p[0][1];
		return n - 1;
	}
	s[0] = cx;
	s[1] = best_y;
	return best;
}

enum rx_status rx_segment_contour(struct rx_ctx *ctx, const struct rx_image *mask,
                                  struct rx_segment_contour *out)
{
	double(*raw)[2] = NULL, (*pts)[2] = NULL, s[2];
	size_t n = 0, m = 0, e;
	enum rx_status st;

	memset(out, 0, sizeof(*out));
	st = rx_cv_outer_contour(ctx, mask, &raw, &n);
	if (st != RX_OK)
		return st;
	if (n == 0) {
		st = rx_error(ctx, RX_ERR_FORMAT, "contour: mask is empty");
		goto out;
	}
	if (n < 3) {
		st = rx_error(ctx, RX_ERR_FORMAT,
		              "contour: mask too small for a contour (%zu boundary pixels)", n);
		goto out;
	}
	if (shoelace((const double(*)[2])raw, n) > 0) {
		for (size_t i = 0; i < n / 2; i++) {
			double t[2] = {raw[i][0], raw[i][1]};
			memcpy(raw[i], raw[n - 1 - i], sizeof(t));
			memcpy(raw[n - 1 - i], t, sizeof(t));
		}
	}
	e = canonical_start((const double(*)[2])raw, n, centroid_x((const double(*)[2])raw, n), s);
	/* The start point, then the vertices after it round to the one before
	 * it (dropping a vertex the start coincides with). */
	pts = rx_alloc_array(n + 1, sizeof(*pts));
	if (!pts) {
		st = rx_error(ctx, RX_ERR_NOMEM, "contour: out of memory");
		goto out;
	}
	pts[m][0] = s[0];
	pts[m++][1] = s[1];
	for (size_t i = 1; i <= n; i++) {
		const double *q = raw[(e + i) % n];
		if (hypot(q[0] - s[0], q[1] - s[1]) > 1e-9) {
			pts[m][0] = q[0];
			pts[m++][1] = q[1];
		}
	}
	out->pts = pts;
	out->n = m;
	pts = NULL;
out:
	free(raw);
	free(pts);
	return st;
}

enum rx_status rx_segment_resample_points(struct rx_ctx *ctx, const double (*pts)[2], size_t n,
                                          size_t k, double (*out)[2])
{
	double *cum = NULL, total, step;
	size_t seg = 0;
	enum rx_status st = RX_OK;

	if (k < 3 || k > RX_SEGMENT_POINTS_MAX)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "resample: %zu points: must be 3..%d", k,
		                RX_SEGMENT_POINTS_MAX);
	if (!pts || !out || n < 3)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "resample: need a polygon of 3 points or more");
	cum = rx_alloc_array(n + 1, sizeof(*cum));
	if (!cum)
		return rx_error(ctx, RX_ERR_NOMEM, "resample: out of memory");
	/* cum[i]: arc length from point 0 to point i; cum[n] closes the loop. */
	cum[0] = 0;
	for (size_t i = 0; i < n; i++) {
		const double *q = pts[i], *r = pts[(i + 1) % n];
		cum[i + 1] = cum[i] + hypot(r[0] - q[0], r[1] - q[1]);
	}
	total = cum[n];
	if (!(total > 0) || !isfinite(total)) {
		st = rx_error(ctx, RX_ERR_INVALID_ARG,
		              "resample: polygon has no length (length 0, or not finite)");
		goto out;
	}
	step = total / (double)k;
	for (size_t j = 0; j < k; j++) {
		double s = step * (double)j, t;
		const double *q, *r;
		while (seg + 1 < n && cum[seg + 1] <= s)
			seg++;
		q = pts[seg];
		r = pts[(seg + 1) % n];
		t = cum[seg + 1] > cum[seg] ? (s - cum[seg]) / (cum[seg + 1] - cum[seg]) : 0;
		out[j][0] = q[0] + t * (r[0] - q[0]);
		out[j][1] = q[1] + t * (r[1] - q[1]);
	}
out:
	free(cum);
	return st;
}

enum rx_status rx_segment_resample(struct rx_ctx *ctx, const struct rx_segment_contour *in,
                                   size_t k, struct rx_segment_contour *out)
{
	enum rx_status st;

	memset(out, 0, sizeof(*out));
	if (k < 3 || k > RX_SEGMENT_POINTS_MAX)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "resample: %zu points: must be 3..%d", k,
		                RX_SEGMENT_POINTS_MAX);
	out->pts = rx_alloc_array(k, sizeof(*out->pts));
	if (!out->pts)
		return rx_error(ctx, RX_ERR_NOMEM, "resample: out of memory");
	st = rx_segment_resample_points(ctx, (const double(*)[2])in->pts, in->n, k, out->pts);
	if (st != RX_OK)
		rx_segment_contour_free(out);
	else
		out->n = k;
	return st;
}

enum rx_status rx_segment_normalize(struct rx_ctx *ctx, const struct rx_segment_contour *c,
                                    struct rx_segment_contour *out, struct rx_segment_norm *t)
{
	double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY}, side;

	memset(out, 0, sizeof(*out));
	for (size_t i = 0; i < c->n; i++)
		for (int d = 0; d < 2; d++) {
			lo[d] = fmin(lo[d], c->pts[i][d]);
			hi[d] = fmax(hi[d], c->pts[i][d]);
		}
	side = fmax(hi[0] - lo[0], hi[1] - lo[1]);
	if (!c->pts || !(side > 0) || !isfinite(side))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "normalise: contour has no extent");
	out->pts = rx_alloc_array(c->n, sizeof(*out->pts));
	if (!out->pts)
		return rx_error(ctx, RX_ERR_NOMEM, "normalise: out of memory");
	t->offset[0] = lo[0];
	t->offset[1] = lo[1];
	t->scale = 1.0 / side;
	for (size_t i = 0; i < c->n; i++)
		for (int d = 0; d < 2; d++)
			out->pts[i][d] = (c->pts[i][d] - lo[d]) / side;
	out->n = c->n;
	return RX_OK;
}

void rx_segment_denormalize(const struct rx_segment_norm *t, const double in[2], double out[2])
{
	out[0] = in[0] / t->scale + t->offset[0];
	out[1] = in[1] / t->scale + t->offset[1];
}
