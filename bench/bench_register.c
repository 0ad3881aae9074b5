/* retex bench register: the whole default registration schedule on
 * 400-point contours (case warp400: the T-shirt outline of the tests and its
 * image under a known smooth warp, sampled differently), per implementation,
 * with the accuracy against the known warp in [0,1] units, and cpu_ms: the
 * median process CPU time of one run (all threads; on a shared machine it
 * says more about the work than the wall time does). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench/bench.h"
#include "register/register.h"
#include "bench/reg_shapes.h" /* the same contours as tests/200_register.c */

#define NM       400
#define NT       397
#define MAX_RUNS 1024 /* CPU times kept for the median; later runs not counted */

struct reg_case {
	struct rx_register *r;
	const double (*model)[2], (*target)[2];
	struct rx_register_stats stats;
	double cpu_ms[MAX_RUNS];
	int n_cpu;
};

static double cpu_now_ms(void)
{
	struct timespec t;

	if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t))
		return 0;
	return (double)t.tv_sec * 1e3 + (double)t.tv_nsec * 1e-6;
}

static enum rx_status run_reg(void *arg)
{
	struct reg_case *c = arg;
	double t0 = cpu_now_ms();
	enum rx_status st = rx_register_run(c->r, c->model, NM, c->target, NT, NULL, &c->stats);

	if (c->n_cpu < MAX_RUNS)
		c->cpu_ms[c->n_cpu++] = cpu_now_ms() - t0;
	return st;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return (x > y) - (x < y);
}

/* The median of the timed runs' CPU times (the first `warmup` are not). */
static double median_cpu(struct reg_case *c, int warmup)
{
	int n = c->n_cpu - warmup;
	double *v = c->cpu_ms + warmup;

	if (n <= 0)
		return 0;
	qsort(v, (size_t)n, sizeof(*v), cmp_double);
	return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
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
			rx_bench_metric(&res, "cpu_ms",
			                median_cpu(&c, rx_bench_options(b)->warmup));
			rx_bench_metric(&res, "points", NM);
			st = rx_bench_add(b, &res);
		}
		rx_register_destroy(c.r);
	}
	return st;
}
