/* Correspondences after registration (register.h): the closest point of the
 * target polyline to each warped contour point, then an order-preserving
 * (cyclic monotone) fit of their arc-length positions so partners never
 * cross. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "register/register_impl.h"

double rx_register_closest_on_polyline(const double (*poly)[2], size_t n, const double q[2],
                                       double out[2])
{
	double best = INFINITY, best_s = 0, s = 0;

	out[0] = poly[0][0];
	out[1] = poly[0][1];
	for (size_t i = 0; i < n; i++) {
		const double *a = poly[i], *b = poly[(i + 1) % n];
		double ex = b[0] - a[0], ey = b[1] - a[1], e2 = ex * ex + ey * ey;
		double u = e2 > 0 ? ((q[0] - a[0]) * ex + (q[1] - a[1]) * ey) / e2 : 0;
		double px, py, d2;
		u = fmin(fmax(u, 0.0), 1.0);
		px = a[0] + u * ex;
		py = a[1] + u * ey;
		d2 = (q[0] - px) * (q[0] - px) + (q[1] - py) * (q[1] - py);
		if (d2 < best) {
			best = d2;
			best_s = s + u * sqrt(e2);
			out[0] = px;
			out[1] = py;
		}
		s += sqrt(e2);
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
	if ((st = rx_register_warp(r, pts, k, moved)) != RX_OK)
		goto done;
	for (size_t j = 0; j < k; j++)
		s[j] = rx_register_closest_on_polyline(target, n_target, moved[j], partners[j]);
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
	free(moved);
	free(s);
	free(cum);
	return st;
}
