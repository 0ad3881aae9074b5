/* Non-rigid CPD: a t-shirt-shaped point set (outline and inside) and its
 * image under a known smooth warp (0.5 px noise, shuffled). With the same
 * points (one in ten dropped) CPD must move every point to within 1 px (mean)
 * and 3 px (worst) of its warped position;
 * with the warped shape sampled afresh within 8 px (mean) and 20 px (worst),
 * on a shape of about 360 px whose points start 29 px (mean) away; every
 * SIMD level within 0.01 px of the scalar reference's points. Bad input:
 * too few points, NaN, no extent, options out of range. */
#include <string.h>

#include "baseline_fixtures.h"
#include "core/simd.h"
#include "register/cpd.h"
#include "segment/contour.h"
#include "rxtest.h"

#define CAP 2000

static double urand(unsigned *s)
{
	*s = *s * 1103515245u + 12345u;
	return ((*s >> 8) & 0xffff) / 65536.0;
}

/* About one outline point every 6 px (arc length) and a 12 px grid inside
 * poly, offset by off px. */
static size_t shape(struct rx_ctx *ctx, const double (*poly)[2], size_t np, double off,
                    double (*p)[2])
{
	double len = 0;
	size_t n;

	for (size_t i = 0; i < np; i++)
		len += hypot(poly[(i + 1) % np][0] - poly[i][0],
		             poly[(i + 1) % np][1] - poly[i][1]);
	n = (size_t)(len / 6);
	if (rx_segment_resample_points(ctx, poly, np, n, p) != RX_OK)
		return 0;
	for (double y = off; y < 420; y += 12)
		for (double x = off; x < 460; x += 12)
			if (n < CAP && fx_inside(poly, np, x, y)) {
				p[n][0] = x;
				p[n][1] = y;
				n++;
			}
	return n;
}

/* fresh = 0: the fixed set is the moving one warped, one point in ten
 * dropped; fresh = 1: the warped shape sampled afresh (its outline, another
 * grid), so no fixed point is the image of a moving one. Both with 0.5 px
 * noise and shuffled (CPD knows no order). */
static size_t recover(struct rx_ctx *ctx, int fresh, int rank, double tol_mean, double tol_worst,
                      double (*out)[2])
{
	static double y[CAP][2], x[CAP][2], t[CAP][2], line[CAP][2], warped[CAP][2];
	struct rx_cpd_opts o;
	struct rx_cpd_stats s;
	size_t m = shape(ctx, fx_tshirt, FX_TSHIRT_N, 6, y), k, n = 0;
	double start = 0, mean = 0, worst = 0;
	unsigned seed = 7;

	if (fresh) {
		k = fx_outline(fx_tshirt, FX_TSHIRT_N, 1, line, CAP);
		for (size_t i = 0; i < k; i++)
			fx_warp(line[i], warped[i]);
		n = shape(ctx, (const double(*)[2])warped, k, 11, x);
	} else {
		for (size_t j = 0; j < m; j++)
			if (j % 10 != 3)
				fx_warp(y[j], x[n++]);
	}
	for (size_t i = 0; i < n; i++) {
		x[i][0] += urand(&seed) - 0.5;
		x[i][1] += urand(&seed) - 0.5;
	}
	for (size_t i = n - 1; i > 0; i--) {
		size_t j = (size_t)(urand(&seed) * (double)(i + 1)) % (i + 1);
		double tmp[2] = {x[i][0], x[i][1]};
		memcpy(x[i], x[j], sizeof(x[i]));
		memcpy(x[j], tmp, sizeof(tmp));
	}
	rx_cpd_defaults(&o);
	o.rank = rank;
	RXT_OK(ctx, rx_cpd_run(ctx, (const double(*)[2])x, n, (const double(*)[2])y, m, &o, t, &s));
	for (size_t j = 0; j < m; j++) {
		double w[2], e;
		fx_warp(y[j], w);
		start += hypot(y[j][0] - w[0], y[j][1] - w[1]) / (double)m;
		e = hypot(t[j][0] - w[0], t[j][1] - w[1]);
		mean += e / (double)m;
		worst = e > worst ? e : worst;
	}
	fprintf(stderr,
	        "cpd, %s, rank %d (used %d): %zu moving, %zu fixed, %d iterations%s, sigma2 %.3g, "
	        "%.0f ms: error mean %.2f px, worst %.2f px (start %.1f px)\n",
	        fresh ? "fresh sampling" : "same points", rank, s.rank, m, n, s.iterations,
	        s.converged ? " (converged)" : " (cap)", s.sigma2, s.ms, mean, worst, start);
	RXT_CHECK(start > 20, "the warp moves points by %.1f px on average", start);
	RXT_CHECK(mean < tol_mean && worst < tol_worst, "error mean %.2f px, worst %.2f px", mean,
	          worst);
	RXT_CHECK(s.iterations >= 1 && isfinite(s.sigma2) && s.sigma2 > 0, "stats");
	if (out)
		memcpy(out, t, m * sizeof(t[0]));
	return m;
}

/* Every SIMD level's E-step (the registration's vector kernel: table exp,
 * lanes summed apart, far blocks skipped) against the scalar reference's
 * loops: the same accuracy, and moved points within 0.01 px of the
 * reference's after the whole EM (rounding only). A level this machine
 * lacks is a printed skip. */
static void levels(struct rx_ctx *ctx)
{
	static double ref[CAP][2], got[CAP][2];
	const enum rx_simd saved = rx_ctx_simd(ctx);

	for (int fresh = 0; fresh < 2; fresh++) {
		size_t m;
		RXT_OK(ctx, rx_ctx_set_simd(ctx, RX_SIMD_SCALAR));
		m = recover(ctx, fresh, 60, fresh ? 8 : 1, fresh ? 20 : 3, ref);
		for (int l = 1; l < RX_SIMD_COUNT; l++) {
			double worst = 0;
			if (!rx_simd_supported((enum rx_simd)l)) {
				fprintf(stderr, "cpd %s: skipped (not on this machine)\n",
				        rx_simd_name((enum rx_simd)l));
				continue;
			}
			RXT_OK(ctx, rx_ctx_set_simd(ctx, (enum rx_simd)l));
			RXT_CHECK(recover(ctx, fresh, 60, fresh ? 8 : 1, fresh ? 20 : 3, got) == m,
			          "point count");
			for (size_t j = 0; j < m; j++)
				worst = fmax(worst,
				             hypot(got[j][0] - ref[j][0], got[j][1] - ref[j][1]));
			fprintf(stderr, "cpd %s against scalar, %s: worst %.3g px\n",
			        rx_simd_name((enum rx_simd)l), fresh ? "fresh" : "same", worst);
			RXT_CHECK(worst < 0.01, "cpd %s: %.3g px from the reference",
			          rx_simd_name((enum rx_simd)l), worst);
		}
	}
	rx_ctx_set_simd(ctx, saved);
}

static void bad(struct rx_ctx *ctx)
{
	static double y[64][2], t[64][2];
	struct rx_cpd_opts o;
	enum rx_status st;

	rx_cpd_defaults(&o);
	for (int i = 0; i < 64; i++) {
		y[i][0] = 10 * cos(i * 0.1) + i;
		y[i][1] = 10 * sin(i * 0.3);
	}
	st = rx_cpd_run(ctx, (const double(*)[2])y, 5, (const double(*)[2])y, 64, &o, t, NULL);
	RXT_CHECK(st == RX_ERR_INVALID_ARG && strstr(rx_ctx_errmsg(ctx), "points"), "5 points: %s",
	          rx_ctx_errmsg(ctx));
	y[17][1] = NAN;
	st = rx_cpd_run(ctx, (const double(*)[2])y, 64, (const double(*)[2])y, 64, &o, t, NULL);
	RXT_CHECK(st == RX_ERR_INVALID_ARG && strstr(rx_ctx_errmsg(ctx), "non-finite"), "NaN: %s",
	          rx_ctx_errmsg(ctx));
	for (int i = 0; i < 64; i++)
		y[i][0] = y[i][1] = 3; /* one point 64 times */
	st = rx_cpd_run(ctx, (const double(*)[2])y, 64, (const double(*)[2])y, 64, &o, t, NULL);
	RXT_CHECK(st == RX_ERR_INVALID_ARG && strstr(rx_ctx_errmsg(ctx), "extent"), "no extent: %s",
	          rx_ctx_errmsg(ctx));
	for (int i = 0; i < 64; i++)
		y[i][0] = i, y[i][1] = i % 7;
	o.w = 1;
	st = rx_cpd_run(ctx, (const double(*)[2])y, 64, (const double(*)[2])y, 64, &o, t, NULL);
	RXT_CHECK(st == RX_ERR_INVALID_ARG && strstr(rx_ctx_errmsg(ctx), "options"), "w = 1: %s",
	          rx_ctx_errmsg(ctx));
}

int main(void)
{
	struct rx_ctx *ctx = NULL;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	recover(ctx, 0, 60, 1, 3, NULL);
	/* A density fit cannot tell where inside a uniformly sampled region a
	 * point belongs, and beta = 2 leaves only a smooth field: the bends of
	 * the warp stay (about 6 px mean, measured). */
	recover(ctx, 1, 60, 8, 20, NULL);
	levels(ctx);
	bad(ctx);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
