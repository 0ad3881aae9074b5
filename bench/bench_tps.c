/* retex bench tps: solve + evaluate one spline at t-shirt size (n = 120
 * contour points, N = 15000 vertices), each implementation side by side.
 * The tables are synthetic (a torso-like cylinder patch with closed-form
 * geodesics, the test fixture's) and built once, outside the timing: the
 * geodesic stage makes them in the pipeline. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench/bench.h"
#include "tests/tps_fixtures.h"
#include "tps/tps.h"

struct tps_case {
	struct rx_tps *t;
	const struct cyl *c;
	double *uv;
	struct rx_tps_info info;
};

static enum rx_status run_tps(void *arg)
{
	struct tps_case *k = arg;
	enum rx_status st;

	st = rx_tps_solve(k->t, k->c->n, k->c->c_r, k->c->c_f, k->c->geo_nn, 0.0, &k->info);
	if (st == RX_OK)
		st = rx_tps_eval(k->t, (size_t)k->c->n_x, k->c->x, k->c->geo_xn, k->uv);
	return st;
}

enum rx_status rx_bench_tps(struct rx_bench *b)
{
	static const enum rx_impl impls[] = {RX_IMPL_CPU, RX_IMPL_OPENCL};
	struct rx_ctx *ctx = rx_bench_ctx(b);
	struct cyl c = {
	        .r = 0.15, .theta_max = 1.4, .height = 0.6, .px_per_m = 800, .u0 = 60, .v0 = 40};
	struct tps_case k;
	enum rx_status st = RX_OK;

	memset(&k, 0, sizeof(k));
	k.c = &c;
	if (cyl_make(&c, 120, 125, 120) != 0 ||
	    !(k.uv = rx_alloc_array((size_t)c.n_x * 2, sizeof(double)))) {
		st = rx_error(ctx, RX_ERR_NOMEM, "bench tps: out of memory");
		goto done;
	}
	for (size_t i = 0; i < sizeof(impls) / sizeof(impls[0]) && st == RX_OK; i++) {
		struct rx_bench_result r;
		memset(&r, 0, sizeof(r));
		st = rx_tps_create(ctx, impls[i], &k.t);
		if (st == RX_ERR_NO_DEVICE) {
			fprintf(stderr, "bench tps: %s skipped: %s\n", rx_impl_name(impls[i]),
			        rx_ctx_errmsg(ctx));
			rx_ctx_clear_error(ctx);
			st = RX_OK;
			continue;
		}
		if (st != RX_OK)
			break;
		snprintf(r.case_name, sizeof(r.case_name), "tshirt-120");
		snprintf(r.impl, sizeof(r.impl), "%s", rx_tps_name(k.t));
		st = rx_bench_time(b, run_tps, &k, &r);
		if (st == RX_OK && r.runs) {
			rx_bench_metric(&r, "n", c.n);
			rx_bench_metric(&r, "N", c.n_x);
			rx_bench_metric(&r, "cond", k.info.cond);
			rx_bench_metric(&r, "solve_ms", k.info.solve_ms);
			st = rx_bench_add(b, &r);
		}
		rx_tps_destroy(k.t);
		k.t = NULL;
	}
done:
	free(k.uv);
	cyl_free(&c);
	return st;
}
