/* Correspondences: closest points on a polyline, the cyclic monotone fit,
 * and partners after a registration against the known warp's truth. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "bench/reg_shapes.h"
#include "register/register.h"
#include "segment/contour.h"
#include "rxtest.h"

#define NM 400
#define NT 397
#define K  120

static const double square[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};

static void check_closest(void)
{
	const struct {
		double q[2], s, p[2];
	} c[] = {
	        {{0.5, -1.0}, 0.5, {0.5, 0.0}}, {{2.0, 0.5}, 1.5, {1.0, 0.5}},
	        {{0.3, 0.9}, 2.7, {0.3, 1.0}},  {{-0.5, 0.25}, 3.75, {0.0, 0.25}},
	        {{1.5, 1.5}, 2.0, {1.0, 1.0}},  {{0.1, 0.2}, 3.8, {0.0, 0.2}},
	};
	for (size_t i = 0; i < sizeof(c) / sizeof(c[0]); i++) {
		double p[2], s = rx_register_closest_on_polyline(square, 4, c[i].q, p);
		RXT_CHECK(fabs(s - c[i].s) < 1e-12 &&
		                  hypot(p[0] - c[i].p[0], p[1] - c[i].p[1]) < 1e-12,
		          "closest to (%g, %g): s %g at (%g, %g), want %g", c[i].q[0], c[i].q[1], s,
		          p[0], p[1], c[i].s);
	}
}

static uint64_t next(uint64_t *x) /* xorshift64 */
{
	*x ^= *x << 13;
	*x ^= *x >> 7;
	*x ^= *x << 17;
	return *x;
}

/* The blocked queries against the one-query loop, to the bit: a wavy
 * closed curve of 1000 vertices (one repeated: a zero-length segment),
 * queries near it, on it, at its vertices and far away. */
static void check_blocked(struct rx_ctx *ctx)
{
	enum { NV = 1000, NQ = 3000 };
	static double poly[NV][2];
	struct rx_register_polyline *pl = NULL;
	uint64_t seed = 12345;
	size_t differ = 0;

	for (int i = 0; i < NV; i++) {
		double a = 2 * M_PI * i / NV, r = 300 + 40 * sin(7 * a) + 15 * cos(23 * a);
		poly[i][0] = 400 + r * cos(a);
		poly[i][1] = 300 + r * sin(a);
	}
	poly[500][0] = poly[499][0];
	poly[500][1] = poly[499][1];
	RXT_OK(ctx, rx_register_polyline_create(ctx, (const double(*)[2])poly, NV, &pl));
	if (!pl)
		return;
	for (int k = 0; k < NQ; k++) {
		double q[2], p0[2], p1[2], s0, s1;
		if (k % 3 == 0) { /* a vertex, or a little off one */
			int v = (int)(next(&seed) % NV);
			q[0] = poly[v][0] + (k % 2 ? 1e-7 : 0);
			q[1] = poly[v][1];
		} else {
			double spread = k % 3 == 1 ? 20 : 2000;
			q[0] = 400 + spread * ((double)(next(&seed) % 2000001) / 1e6 - 1);
			q[1] = 300 + spread * ((double)(next(&seed) % 2000001) / 1e6 - 1);
			if (k % 3 == 1) { /* near the curve */
				int v = (int)(next(&seed) % NV);
				q[0] += poly[v][0] - 400;
				q[1] += poly[v][1] - 300;
			}
		}
		s0 = rx_register_closest_on_polyline((const double(*)[2])poly, NV, q, p0);
		s1 = rx_register_polyline_closest(pl, q, p1);
		differ += memcmp(&s0, &s1, sizeof(s0)) || memcmp(p0, p1, sizeof(p0));
	}
	RXT_CHECK(differ == 0, "blocked closest points: %zu of %d queries differ", differ, NQ);
	rx_register_polyline_destroy(pl);
}

/* Every cyclic step goes the same way and the steps add up to one lap. */
static int is_cyclic_monotone(const double *pos, size_t k, double len, int dir)
{
	double lap = 0;

	for (size_t j = 0; j < k; j++) {
		double d = dir * (pos[(j + 1) % k] - pos[j]);
		if (d < 0)
			d += len;
		if (d < 0 || d > len)
			return 0;
		lap += d;
	}
	return fabs(lap - len) < 1e-9 * len;
}

static void check_monotone(void)
{
	const double len = 10.0;
	double pos[40], keep[40];
	size_t changed = 0;

	/* Already in order, wrapping past 0: unchanged. */
	for (int j = 0; j < 40; j++)
		pos[j] = fmod(7.0 + 0.25 * j, len);
	memcpy(keep, pos, sizeof(pos));
	rx_register_monotone(pos, 40, len);
	for (int j = 0; j < 40; j++)
		RXT_CHECK(fabs(pos[j] - keep[j]) < 1e-12, "ordered input moved at %d: %g -> %g", j,
		          keep[j], pos[j]);
	/* Two crossings and an outlier: fixed with few points moved. */
	pos[5] = keep[7];
	pos[7] = keep[5];
	pos[20] = keep[20] + 0.6;
	pos[0] = keep[30]; /* far off, at the start of the array */
	rx_register_monotone(pos, 40, len);
	RXT_CHECK(is_cyclic_monotone(pos, 40, len, 1), "crossings removed");
	for (int j = 0; j < 40; j++)
		changed += fabs(pos[j] - keep[j]) > 1e-9;
	RXT_CHECK(changed <= 12, "%zu of 40 positions changed", changed);
	/* Running the other way round the curve stays that way. */
	for (int j = 0; j < 40; j++)
		pos[j] = fmod(len + 3.0 - 0.2 * j, len);
	pos[10] = pos[12];
	rx_register_monotone(pos, 40, len);
	RXT_CHECK(is_cyclic_monotone(pos, 40, len, -1), "reverse direction kept");
}

static void check_partners(struct rx_ctx *ctx)
{
	static double model[NM][2], target[NT][2], pts[K][2], partners[K][2], pos[K];
	struct rx_register *r = NULL;
	double mean = 0, worst = 0, len = 0;

	shirt_sample(NM, 0.0, model);
	shirt_sample(NT, 0.37, target);
	for (size_t j = 0; j < NT; j++)
		known_warp(target[j], target[j]);
	for (size_t j = 0; j < NT; j++)
		len += hypot(target[(j + 1) % NT][0] - target[j][0],
		             target[(j + 1) % NT][1] - target[j][1]);
	shirt_sample(K, 0.5, pts); /* the 120 points: not model points */
	RXT_OK(ctx, rx_register_create(ctx, RX_IMPL_CPU, &r));
	if (!r)
		return;
	RXT_CHECK(rx_register_correspond(r, (const double(*)[2])pts, K, (const double(*)[2])target,
	                                 NT, partners, pos) == RX_ERR_INVALID_ARG,
	          "correspond before a run: %s", rx_ctx_errmsg(ctx));
	RXT_OK(ctx, rx_register_run(r, (const double(*)[2])model, NM, (const double(*)[2])target,
	                            NT, NULL, NULL));
	RXT_OK(ctx, rx_register_correspond(r, (const double(*)[2])pts, K,
	                                   (const double(*)[2])target, NT, partners, pos));
	for (size_t j = 0; j < K; j++) {
		double want[2];
		known_warp(pts[j], want);
		double e = hypot(partners[j][0] - want[0], partners[j][1] - want[1]);
		mean += e / K;
		worst = fmax(worst, e);
	}
	fprintf(stderr, "partners: mean err %.5f, max %.5f (contour length %.3f)\n", mean, worst,
	        len);
	RXT_CHECK(mean <= 0.002 && worst <= 0.01, "partners vs truth: mean %g, max %g", mean,
	          worst);
	RXT_CHECK(is_cyclic_monotone(pos, K, len, 1), "partners in contour order");
	/* The target polyline given clockwise: the same partners, positions
	 * now running backwards (the warp is unchanged: a mixture has no order). */
	{
		static double rev[NT][2], back[K][2];
		double moved = 0;
		for (size_t j = 0; j < NT; j++)
			memcpy(rev[j], target[NT - 1 - j], sizeof(rev[j]));
		RXT_OK(ctx, rx_register_correspond(r, (const double(*)[2])pts, K,
		                                   (const double(*)[2])rev, NT, back, pos));
		for (size_t j = 0; j < K; j++)
			moved = fmax(moved, hypot(back[j][0] - partners[j][0],
			                          back[j][1] - partners[j][1]));
		RXT_CHECK(moved < 1e-9, "reversed target: partners moved by %g", moved);
		RXT_CHECK(is_cyclic_monotone(pos, K, len, -1),
		          "reversed target: positions run back");
	}
	rx_register_destroy(r);
}

static void check_resample(struct rx_ctx *ctx)
{
	static const double want[8][2] = {{0, 0}, {0.5, 0}, {1, 0}, {1, 0.5},
	                                  {1, 1}, {0.5, 1}, {0, 1}, {0, 0.5}};
	static const double dot[3][2] = {{2, 3}, {2, 3}, {2, 3}};
	double out[8][2], worst = 0;

	RXT_OK(ctx, rx_segment_resample_points(ctx, square, 4, 8, out));
	for (int j = 0; j < 8; j++)
		worst = fmax(worst, hypot(out[j][0] - want[j][0], out[j][1] - want[j][1]));
	RXT_CHECK(worst < 1e-12, "square resampled to 8: off by %g", worst);
	RXT_CHECK(rx_segment_resample_points(ctx, dot, 3, 8, out) == RX_ERR_INVALID_ARG &&
	                  strstr(rx_ctx_errmsg(ctx), "length 0"),
	          "zero length: %s", rx_ctx_errmsg(ctx));
}

int main(void)
{
	struct rx_ctx *ctx = NULL;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	check_closest();
	check_blocked(ctx);
	check_monotone();
	check_resample(ctx);
	check_partners(ctx);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
