/* Correspondences after registration (register.h): the closest point of the
 * target polyline to each warped contour point, then an order-preserving
 * (cyclic monotone) fit of their arc-length positions so partners never
 * cross. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "register/register_impl.h"

/* q's closest point on the segment from a along (ex, ey), e2 its squared
 * length: the point into p, its parameter into *u; returns the squared
 * distance. The one body of both searches below, so they agree to the bit. */
static double segment_point(const double a[2], double ex, double ey, double e2, const double q[2],
                            double *u, double p[2])
{
	double t = e2 > 0 ? ((q[0] - a[0]) * ex + (q[1] - a[1]) * ey) / e2 : 0;

	*u = t = fmin(fmax(t, 0.0), 1.0);
	p[0] = a[0] + t * ex;
	p[1] = a[1] + t * ey;
	return (q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1]);
}

double rx_register_closest_on_polyline(const double (*poly)[2], size_t n, const double q[2],
                                       double out[2])
{
	double best = INFINITY, best_s = 0, s = 0;

	out[0] = poly[0][0];
	out[1] = poly[0][1];
	for (size_t i = 0; i < n; i++) {
		const double *a = poly[i], *b = poly[(i + 1) % n];
		double ex = b[0] - a[0], ey = b[1] - a[1], e2 = ex * ex + ey * ey, u, p[2];
		double d2 = segment_point(a, ex, ey, e2, q, &u, p);
		if (d2 < best) {
			best = d2;
			best_s = s + u * sqrt(e2);
			out[0] = p[0];
			out[1] = p[1];
		}
		s += sqrt(e2);
	}
	return best_s;
}

/* Segments a block: a query tests the block's box before its segments. */
#define RX_POLY_BLOCK 16

struct rx_register_polyline {
	const double (*p)[2];
	size_t n, nb;
	double *seg; /* n × 5: ex, ey, e2, its root, the arc position of the start */
	double *box; /* nb × 4: x min, x max, y min, y max of the block's ends */
};

enum rx_status rx_register_polyline_create(struct rx_ctx *ctx, const double (*poly)[2], size_t n,
                                           struct rx_register_polyline **out)
{
	struct rx_register_polyline *pl = rx_alloc_array(1, sizeof(*pl));
	double s = 0;

	*out = NULL;
	if (!pl)
		return rx_error(ctx, RX_ERR_NOMEM, "register: out of memory");
	pl->p = poly;
	pl->n = n;
	pl->nb = (n + RX_POLY_BLOCK - 1) / RX_POLY_BLOCK;
	pl->seg = rx_alloc_array(5 * n + 1, sizeof(double));
	pl->box = rx_alloc_array(4 * pl->nb + 1, sizeof(double));
	if (!pl->seg || !pl->box) {
		rx_register_polyline_destroy(pl);
		return rx_error(ctx, RX_ERR_NOMEM, "register: out of memory");
	}
	/* The one-query loop's values, in its order (the arc sums too). */
	for (size_t i = 0; i < n; i++) {
		const double *a = poly[i], *b = poly[(i + 1) % n];
		double *g = pl->seg + 5 * i, *bx = pl->box + 4 * (i / RX_POLY_BLOCK);
		g[0] = b[0] - a[0];
		g[1] = b[1] - a[1];
		g[2] = g[0] * g[0] + g[1] * g[1];
		g[3] = sqrt(g[2]);
		g[4] = s;
		s += sqrt(g[2]);
		if (i % RX_POLY_BLOCK == 0) {
			bx[0] = bx[1] = a[0];
			bx[2] = bx[3] = a[1];
		}
		for (int e = 0; e < 2; e++) {
			const double *v = e ? b : a;
			bx[0] = fmin(bx[0], v[0]);
			bx[1] = fmax(bx[1], v[0]);
			bx[2] = fmin(bx[2], v[1]);
			bx[3] = fmax(bx[3], v[1]);
		}
	}
	*out = pl;
	return RX_OK;
}

void rx_register_polyline_destroy(struct rx_register_polyline *pl)
{
	if (!pl)
		return;
	free(pl->seg);
	free(pl->box);
	free(pl);
}

double rx_register_polyline_closest(const struct rx_register_polyline *pl, const double q[2],
                                    double out[2])
{
	double best = INFINITY, best_s = 0;

	out[0] = pl->p[0][0];
	out[1] = pl->p[0][1];
	for (size_t k = 0; k < pl->nb; k++) {
		const double *bx = pl->box + 4 * k;
		const double dx = fmax(fmax(bx[0] - q[0], q[0] - bx[1]), 0.0),
		             dy = fmax(fmax(bx[2] - q[1], q[1] - bx[3]), 0.0);
		/* Every point of the block is at least this far: skipped only
		 * where, with a margin well beyond the rounding of either side,
		 * no segment could be the strictly nearer one the loop takes. */
		if (dx * dx + dy * dy > best * (1 + 1e-9) + 1e-12)
			continue;
		for (size_t i = k * RX_POLY_BLOCK; i < pl->n && i < (k + 1) * RX_POLY_BLOCK; i++) {
			const double *g = pl->seg + 5 * i;
			double u, p[2], d2 = segment_point(pl->p[i], g[0], g[1], g[2], q, &u, p);
			if (d2 < best) {
				best = d2;
				best_s = g[4] + u * g[3];
				out[0] = p[0];
				out[1] = p[1];
			}
		}
	}
	return best_s;
}

/* Least-squares non-decreasing fit of v (n values) in place: pool adjacent
 * violators. blk_v / blk_w / blk_n are n-sized scratch. */
static void isotonic(double *v, size_t n, double *blk_v, double *blk_w, size_t *blk_n)
{
	size_t nb = 0, k = 0;

	for (size_t i = 0; i < n; i++) {
		blk_v[nb] = v[i];
		blk_w[nb] = 1;
		blk_n[nb] = 1;
		nb++;
		while (nb > 1 && blk_v[nb - 2] > blk_v[nb - 1]) {
			double w = blk_w[nb - 2] + blk_w[nb - 1];
			blk_v[nb - 2] =
			        (blk_v[nb - 2] * blk_w[nb - 2] + blk_v[nb - 1] * blk_w[nb - 1]) / w;
			blk_w[nb - 2] = w;
			blk_n[nb - 2] += blk_n[nb - 1];
			nb--;
		}
	}
	for (size_t b = 0; b < nb; b++)
		for (size_t j = 0; j < blk_n[b]; j++)
			v[k++] = blk_v[b];
}

/* d wrapped into (−len/2, len/2]. */
static double wrap(double d, double len)
{
	d = fmod(d, len);
	if (d > 0.5 * len)
		d -= len;
	else if (d <= -0.5 * len)
		d += len;
	return d;
}

int rx_register_monotone(double *pos, size_t k, double len)
{
	double *v, *data, *best, *bv, *bw, best_res = INFINITY, dir;
	size_t *bn;
	long fwd = 0;
	int rc = -1;

	if (k < 2 || !(len > 0))
		return 0;
	v = rx_alloc_array(k, sizeof(*v));
	data = rx_alloc_array(k, sizeof(*data));
	best = rx_alloc_array(k, sizeof(*best));
	bv = rx_alloc_array(k, sizeof(*bv));
	bw = rx_alloc_array(k, sizeof(*bw));
	bn = rx_alloc_array(k, sizeof(*bn));
	if (!v || !data || !best || !bv || !bw || !bn)
		goto done; /* no memory: positions stay as found */
	for (size_t j = 0; j < k; j++) {
		double d = wrap(pos[(j + 1) % k] - pos[j], len);
		fwd += d > 0 ? 1 : d < 0 ? -1 : 0;
	}
	dir = fwd >= 0 ? 1.0 : -1.0;
	/* Where the unrolled sequence starts matters (an outlier there would
	 * drag everything after it): try every start, keep the smallest squared
	 * change. k is ~120, so k² steps are nothing next to the registration. */
	for (size_t j0 = 0; j0 < k; j0++) {
		double res = 0;
		data[0] = dir * pos[j0];
		for (size_t i = 1; i < k; i++)
			data[i] = data[i - 1] +
			          dir * wrap(pos[(j0 + i) % k] - pos[(j0 + i - 1) % k], len);
		memcpy(v, data, k * sizeof(*v));
		isotonic(v, k, bv, bw, bn);
		for (size_t i = 0; i < k; i++) {
			/* One lap at most: the last partner may not pass the first. */
			if (v[i] > v[0] + len)
				v[i] = v[0] + len;
			res += (v[i] - data[i]) * (v[i] - data[i]);
		}
		if (res < best_res) {
			best_res = res;
			for (size_t i = 0; i < k; i++)
				best[(j0 + i) % k] = v[i];
		}
	}
	for (size_t j = 0; j < k; j++) {
		double s = fmod(dir * best[j], len);
		pos[j] = s < 0 ? s + len : s;
	}
	rc = 0;
done:
	free(v);
	free(data);
	free(best);
	free(bv);
	free(bw);
	free(bn);
	return rc;
}

/* The point at arc length s of the closed polyline (cum: n + 1 partial
 * lengths, cum[0] = 0). */
static void point_at(const double (*poly)[2], size_t n, const double *cum, double s, double out[2])
{
	size_t lo = 0, hi = n; /* cum[lo] <= s < cum[hi] */

	while (hi - lo > 1) {
		size_t mid = (lo + hi) / 2;
		if (cum[mid] <= s)
			lo = mid;
		else
			hi = mid;
	}
	{
		const double *a = poly[lo], *b = poly[(lo + 1) % n];
		double e = cum[lo + 1] - cum[lo], u = e > 0 ? (s - cum[lo]) / e : 0;
		u = fmin(fmax(u, 0.0), 1.0);
		out[0] = a[0] + u * (b[0] - a[0]);
		out[1] = a[1] + u * (b[1] - a[1]);
	}
}

enum rx_status rx_register_correspond(struct rx_register *r, const double (*pts)[2], size_t k,
                                      const double (*target)[2], size_t n_target,
                                      double (*partners)[2], double *pos)
{
	double(*moved)[2] = NULL, *s = NULL, *cum = NULL;
	struct rx_register_polyline *pl = NULL;
	enum rx_status st = RX_OK;

	if (!r)
		return RX_ERR_INVALID_ARG;
	if (!pts || !target || !partners || k < 2 || n_target < 2) {
		return rx_error(r->ctx, RX_ERR_INVALID_ARG,
		                "register correspond: need >= 2 points and >= 2 target vertices");
	}
	for (size_t i = 0; i < n_target; i++)
		if (!isfinite(target[i][0]) || !isfinite(target[i][1]))
			return rx_error(r->ctx, RX_ERR_INVALID_ARG,
			                "register correspond: target vertex %zu is not finite", i);
	moved = rx_alloc_array(k, sizeof(*moved));
	s = rx_alloc_array(k, sizeof(*s));
	cum = rx_alloc_array(n_target + 1, sizeof(*cum));
	if (!moved || !s || !cum) {
		st = rx_error(r->ctx, RX_ERR_NOMEM, "register correspond: out of memory");
		goto done;
	}
	for (size_t i = 0; i < n_target; i++) {
		const double *a = target[i], *b = target[(i + 1) % n_target];
		cum[i + 1] = cum[i] + hypot(b[0] - a[0], b[1] - a[1]);
	}
	if (!(cum[n_target] > 0)) {
		st = rx_error(r->ctx, RX_ERR_INVALID_ARG,
		              "register correspond: target has length 0");
		goto done;
	}
	if ((st = rx_register_warp(r, pts, k, moved)) != RX_OK ||
	    (st = rx_register_polyline_create(r->ctx, target, n_target, &pl)) != RX_OK)
		goto done;
	for (size_t j = 0; j < k; j++)
		s[j] = rx_register_polyline_closest(pl, moved[j], partners[j]);
	if (rx_register_monotone(s, k, cum[n_target]) != 0) {
		st = rx_error(r->ctx, RX_ERR_NOMEM, "register correspond: out of memory");
		goto done;
	}
	for (size_t j = 0; j < k; j++) {
		point_at(target, n_target, cum, s[j], partners[j]);
		if (pos)
			pos[j] = s[j];
	}
done:
	rx_register_polyline_destroy(pl);
	free(moved);
	free(s);
	free(cum);
	return st;
}
