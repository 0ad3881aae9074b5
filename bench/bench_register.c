/* retex bench register: the whole default registration schedule on
 * 400-point contours (case warp400: the T-shirt outline of the tests and its
 * image under a known smooth warp, sampled differently), per implementation,
 * with the accuracy against the known warp in [0,1] units, and cpu_ms: the
 * median process CPU time of one run (all threads; on a shared machine it
 * says more about the work than the wall time does): the runner's
 * cpu_median_ms, under the name this bench's figures were given with. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "bench/bench.h"
#include "register/register.h"
#include "bench/reg_shapes.h" /* the same contours as tests/200_register.c */

#define NM 400
#define NT 397

struct reg_case {
	struct rx_register *r;
	const double (*model)[2], (*target)[2];
	struct rx_register_stats stats;
};

static enum rx_status run_reg(void *arg)
{
	struct reg_case *c = arg;

	return rx_register_run(c->r, c->model, NM, c->target, NT, NULL, &c->stats);
}

enum rx_status rx_bench_register(struct rx_bench *b)
{
	static const enum rx_impl impls[] = {RX_IMPL_CPU, RX_IMPL_OPENCL};
	static double model[NM][2], target[NT][2], got[NM][2];
	struct rx_ctx *ctx = rx_bench_ctx(b);
	enum rx_status st = RX_OK;

	shirt_sample(NM, 0.0, model);
	shirt_sample(NT, 0.37, target);
	for (size_t j = 0; j < NT; j++)
		known_warp(target[j], target[j]);
	for (size_t i = 0; i < sizeof(impls) / sizeof(impls[0]) && st == RX_OK; i++) {
		static struct reg_case c;
		struct rx_bench_result res;
		double mean = 0, worst = 0;
		int evals = 0;

		memset(&res, 0, sizeof(res));
		memset(&c, 0, sizeof(c));
		c.model = (const double(*)[2])model;
		c.target = (const double(*)[2])target;
		st = rx_register_create(ctx, impls[i], &c.r);
		if (st == RX_ERR_NO_DEVICE || st == RX_ERR_UNSUPPORTED) {
			fprintf(stderr, "SKIP %s: %s\n", rx_impl_name(impls[i]),
			        rx_ctx_errmsg(ctx));
			st = RX_OK;
			continue;
		}
		if (st != RX_OK)
			break;
		snprintf(res.case_name, sizeof(res.case_name), "warp400");
		snprintf(res.impl, sizeof(res.impl), "%s", rx_register_name(c.r));
		st = rx_bench_time(b, run_reg, &c, &res);
		if (st == RX_OK && !res.runs) { /* not asked for (--impl) */
			rx_register_destroy(c.r);
			continue;
		}
		if (st == RX_OK)
			st = rx_register_warp(c.r, (const double(*)[2])model, NM, got);
		if (st == RX_OK) {
			for (size_t k = 0; k < NM; k++) {
				double want[2];
				known_warp(model[k], want);
				double e = hypot(got[k][0] - want[0], got[k][1] - want[1]);
				mean += e / NM;
				worst = fmax(worst, e);
			}
			for (int l = 0; l < c.stats.n_levels; l++)
				evals += c.stats.evals[l];
			rx_bench_metric(&res, "final_cost", c.stats.final_cost);
			rx_bench_metric(&res, "mean_err", mean);
			rx_bench_metric(&res, "max_err", worst);
			rx_bench_metric(&res, "evals", evals);
			rx_bench_metric(&res, "cpu_ms", res.cpu_median_ms);
			rx_bench_metric(&res, "points", NM);
			st = rx_bench_add(b, &res);
		}
		rx_register_destroy(c.r);
	}
	return st;
}
