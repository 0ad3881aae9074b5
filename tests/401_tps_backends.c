/* TPS evaluation on every implementation (each SIMD level of the CPU's
 * vector rows, OpenCL, its float path): bad distances refused or turned
 * into an error, never into a non-finite W, and timing. Each against the
 * CPU reference on the same solved splines, buffer reuse across sizes
 * included: test 013, ops "tps-eval" and "tps-eval-fp32". */
#include <stdlib.h>
#include <string.h>

#include "core/simd.h"
#include "rxtest.h"
#include "tps/tps.h"
#include "tps_fixtures.h"

struct scene {
	const char *label;
	int n;
	size_t n_x;
	const double *c_r, *c_f, *x;
	const float *g_nn, *g_xn;
	double lambda;
};

static int run_impl(struct rx_ctx *ctx, enum rx_impl impl, const char *label, struct scene *sc,
                    size_t n_sc)
{
	struct rx_tps *t = NULL;
	enum rx_status st = rx_tps_create(ctx, impl, &t);
	double *uv = NULL;
	size_t max_x = 0;

	if (st == RX_ERR_NO_DEVICE) {
		fprintf(stderr, "SKIP %s: %s\n", label, rx_ctx_errmsg(ctx));
		return 0;
	}
	RXT_CHECK(st == RX_OK, "%s: create: %s", label, rx_ctx_errmsg(ctx));
	if (st != RX_OK)
		return 1;
	RXT_CHECK(!strcmp(rx_tps_name(t), rx_impl_name(impl)), "name %s", rx_tps_name(t));
	for (size_t s = 0; s < n_sc; s++)
		max_x = sc[s].n_x > max_x ? sc[s].n_x : max_x;
	uv = calloc(max_x * 2, sizeof(double));
	RXT_CHECK(uv != NULL, "memory");
	/* Bad distances are caught from the output, so every implementation
	 * must turn them into non-finite W: NaN, −1 and inf refused, −0 fine. */
	if (uv) {
		const struct scene *p = &sc[n_sc - 1];
		const size_t cells = p->n_x * (size_t)p->n, at = cells / 2 + 3;
		const float bad[] = {NAN, -1.0f, INFINITY, -0.0f, 1e-40f /* subnormal */};
		float *g = malloc(cells * sizeof(float));
		RXT_CHECK(g != NULL, "memory");
		RXT_OK(ctx, rx_tps_solve(t, p->n, p->c_r, p->c_f, p->g_nn, p->lambda, NULL));
		for (int b = 0; g && b < 5; b++) {
			memcpy(g, p->g_xn, cells * sizeof(float));
			g[at] = bad[b];
			st = rx_tps_eval(t, p->n_x, p->x, g, uv);
			if (b < 3)
				RXT_CHECK(st == RX_ERR_INVALID_ARG &&
				                  strstr(rx_ctx_errmsg(ctx), "Γ("),
				          "%s: Γ = %g: %s (%s)", label, (double)bad[b],
				          rx_status_str(st), rx_ctx_errmsg(ctx));
			else
				RXT_CHECK(st == RX_OK, "%s: Γ = %g: %s", label, (double)bad[b],
				          rx_ctx_errmsg(ctx));
		}
		/* Finite but huge: double stays finite, float overflows; either
		 * way no non-finite W comes back as RX_OK. */
		if (g) {
			int finite = 1;
			memcpy(g, p->g_xn, cells * sizeof(float));
			g[at] = 1e30f;
			st = rx_tps_eval(t, p->n_x, p->x, g, uv);
			for (size_t i = 0; st == RX_OK && i < 2 * p->n_x; i++)
				finite &= isfinite(uv[i]) != 0;
			RXT_CHECK((st == RX_OK && finite) ||
			                  (st == RX_ERR_LIMIT &&
			                   strstr(rx_ctx_errmsg(ctx), "overflows")),
			          "%s: Γ = 1e30: %s (%s)", label, rx_status_str(st),
			          rx_ctx_errmsg(ctx));
			fprintf(stderr, "%s: Γ = 1e30: %s\n", label,
			        st == RX_OK ? "finite" : rx_ctx_errmsg(ctx));
		}
		free(g);
	}
	{
		double t0 = rx_now_ms(), best = 1e30;
		RXT_OK(ctx, rx_tps_solve(t, sc[0].n, sc[0].c_r, sc[0].c_f, sc[0].g_nn, sc[0].lambda,
		                         NULL));
		for (int rep = 0; rep < 3 && uv; rep++) {
			t0 = rx_now_ms();
			rx_tps_eval(t, sc[0].n_x, sc[0].x, sc[0].g_xn, uv);
			best = fmin(best, rx_now_ms() - t0);
		}
		fprintf(stderr, "time %s: eval of %s: best of 3 %.2f ms\n", label, sc[0].label,
		        best);
	}
	free(uv);
	rx_tps_destroy(t);
	return 1;
}

int main(void)
{
	struct rx_ctx *ctx = NULL;
	struct cyl wrap = {
	        .r = 0.11, .theta_max = 2.5, .height = 0.4, .px_per_m = 1000, .u0 = 40, .v0 = 30};
	/* A planar contour (affine rank 2) with a non-affine target. */
	enum { PN = 36, PX = 333 };
	double p_cr[PN * 3], p_cf[PN * 2], p_x[PX * 3];
	float p_nn[PN * PN], p_xn[PX * PN];
	struct scene sc[2];
	int devices = 0;

	memset(sc, 0, sizeof(sc));
	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	RXT_CHECK(cyl_make(&wrap, 120, 100, 100) == 0, "fixtures");
	if (!wrap.geo_xn)
		goto done;
	/* The timed one. */
	sc[0] = (struct scene){"wrapped geodesic", 120,         (size_t)wrap.n_x,
	                       wrap.c_r,           wrap.c_f,    wrap.x,
	                       wrap.geo_nn,        wrap.geo_xn, 0.0};
	for (int i = 0; i < PN; i++) {
		double a = 2 * M_PI * i / PN;
		p_cr[3 * i] = 0.3 + 0.2 * cos(a);
		p_cr[3 * i + 1] = 0.15 * sin(a);
		p_cr[3 * i + 2] = 0.9;
		p_cf[2 * i] = 300 + 900 * p_cr[3 * i] + 40 * sin(9 * p_cr[3 * i + 1]);
		p_cf[2 * i + 1] = 200 + 800 * p_cr[3 * i + 1] + 25 * cos(7 * p_cr[3 * i]);
	}
	for (int i = 0; i < PX; i++) {
		double a = 0.37 * i, rr = 0.95 * (i + 0.5) / PX;
		p_x[3 * i] = 0.3 + 0.2 * rr * cos(a);
		p_x[3 * i + 1] = 0.15 * rr * sin(a);
		p_x[3 * i + 2] = 0.9;
	}
	RXT_OK(ctx, rx_tps_dist_table(ctx, PN, p_cr, PN, p_cr, p_nn));
	RXT_OK(ctx, rx_tps_dist_table(ctx, PX, p_x, PN, p_cr, p_xn));
	/* The one spoiled with bad distances (the last). */
	sc[1] = (struct scene){"planar, n 36", PN, PX, p_cr, p_cf, p_x, p_nn, p_xn, 0.01};
	/* "cpu" at every SIMD level this machine has: the plain C rows at
	 * scalar, the vector rows (tps_simd.c) at the others. */
	for (int l = 0; l < RX_SIMD_COUNT; l++) {
		char label[32];
		snprintf(label, sizeof(label), "cpu %s", rx_simd_name((enum rx_simd)l));
		if (!rx_simd_supported((enum rx_simd)l)) {
			fprintf(stderr, "SKIP %s: not on this CPU or build\n", label);
			continue;
		}
		RXT_OK(ctx, rx_ctx_set_simd(ctx, (enum rx_simd)l));
		run_impl(ctx, RX_IMPL_CPU, label, sc, 2);
	}
	RXT_OK(ctx, rx_ctx_set_simd(ctx, rx_simd_best()));
	devices += run_impl(ctx, RX_IMPL_OPENCL, "opencl", sc, 2);
	/* The float path, which devices without fp64 take. */
	setenv("RETEX_TPS_FP32", "1", 1);
	devices += run_impl(ctx, RX_IMPL_OPENCL, "opencl fp32", sc, 2);
	unsetenv("RETEX_TPS_FP32");
done:
	cyl_free(&wrap);
	rx_ctx_destroy(ctx);
	if (!rxt_failures && devices == 0)
		RXT_SKIP("no device implementation ran (see SKIP lines above)");
	return rxt_done();
}
