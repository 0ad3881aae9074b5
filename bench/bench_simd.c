/* retex bench simd: each vector kernel at every SIMD level this machine has
 * (core/simd.h), beside its scalar reference, in one run and on one thread
 * (the kernel, not the thread pool): the registration's Gaussian sums and K
 * products (400 points, the warp400 size), a CPD run (400 × 400, the
 * default method's size: its E-step is the vector kernel), the spline rows (n 120, N 15000)
 * and the geodesic sweep (one chunk of 16 sources on a 15000-vertex torus).
 * Per result: cpu_ms, the least process CPU time of a call (on a shared
 * machine wall time mostly measures the other jobs), and x_scalar, the
 * scalar level's cpu_ms over this one's. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench/bench.h"
#include "bench/reg_shapes.h"
#include "core/simd.h"
#include "geodesic/geodesic.h"
#include "register/cpd.h"
#include "register/register_impl.h"
#include "tests/tps_fixtures.h"
#include "tps/tps.h"

#define NP 400

struct simd_case {
	enum rx_simd lv;
	const double *model, *target, *kmat, *v;
	double sigma, *out;
	struct rx_tps *tps;
	const struct cyl *c;
	struct rx_geodesic *geo;
	const struct rx_mesh *mesh;
	const uint32_t *src;
	float *dist;
	struct rx_ctx *ctx;
	double cpu_ms;
};

static double cpu_now_ms(void)
{
	struct timespec t;

	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
	return 1e3 * (double)t.tv_sec + 1e-6 * (double)t.tv_nsec;
}

static void least(struct simd_case *k, double t0)
{
	double t = cpu_now_ms() - t0;

	if (!(k->cpu_ms <= t))
		k->cpu_ms = t;
}

static enum rx_status run_sums(void *arg)
{
	struct simd_case *k = arg;
	double t0 = cpu_now_ms();

	rx_register_cpu_sums(k->lv, NULL, k->model, NP, k->target, NP, k->sigma, k->out);
	least(k, t0);
	return RX_OK;
}

static enum rx_status run_kmul(void *arg)
{
	struct simd_case *k = arg;
	const struct rx_gmm_kernels *g = rx_gmm_kernels(k->lv);
	double t0 = cpu_now_ms();

	/* Two products an evaluation, as the registration makes them. */
	for (int rep = 0; rep < 2; rep++) {
		if (g)
			g->kmul(k->kmat, NP, 0, NP, k->v, k->v + NP, k->out, k->out + NP);
		else
			rx_register_kmul_plain(k->kmat, NP, 0, NP, k->v, k->v + NP, k->out,
			                       k->out + NP);
	}
	least(k, t0);
	return RX_OK;
}

/* A whole CPD run of 100 EM iterations (tol 0; the default method's runs
 * take 120-150): its E-step is the vector part, the eigen-decomposition of
 * G (~14 ms) the same at every level. */
static enum rx_status run_cpd(void *arg)
{
	struct simd_case *k = arg;
	struct rx_cpd_opts o;
	double t0 = cpu_now_ms();
	enum rx_status st;

	rx_cpd_defaults(&o);
	o.tol = 0;
	o.max_iter = 100;
	st = rx_cpd_run(k->ctx, (const double(*)[2])k->target, NP, (const double(*)[2])k->model, NP,
	                &o, (double(*)[2])k->out, NULL);
	least(k, t0);
	return st;
}

static enum rx_status run_tps(void *arg)
{
	struct simd_case *k = arg;
	double t0 = cpu_now_ms();
	enum rx_status st = rx_tps_eval(k->tps, (size_t)k->c->n_x, k->c->x, k->c->geo_xn, k->out);

	least(k, t0);
	return st;
}

static enum rx_status run_sweep(void *arg)
{
	struct simd_case *k = arg;
	double t0 = cpu_now_ms();
	enum rx_status st = rx_geodesic_fields(k->geo, k->mesh, k->src, 16, k->dist);

	least(k, t0);
	return st;
}

/* Times fn at every level; base: the scalar level's cpu_ms, for x_scalar. */
static enum rx_status levels(struct rx_bench *b, const char *name, enum rx_status (*fn)(void *),
                             struct simd_case *k)
{
	struct rx_ctx *ctx = rx_bench_ctx(b);
	double base = 0;
	enum rx_status st = RX_OK;

	for (int l = 0; l < RX_SIMD_COUNT && st == RX_OK; l++) {
		struct rx_bench_result r;
		if (!rx_simd_supported((enum rx_simd)l))
			continue;
		memset(&r, 0, sizeof(r));
		snprintf(r.case_name, sizeof(r.case_name), "%s", name);
		snprintf(r.impl, sizeof(r.impl), "%s", rx_simd_name((enum rx_simd)l));
		k->lv = (enum rx_simd)l;
		k->cpu_ms = INFINITY;
		if ((st = rx_ctx_set_simd(ctx, k->lv)) != RX_OK ||
		    (st = rx_bench_time(b, fn, k, &r)) != RX_OK || !r.runs)
			continue;
		if (l == RX_SIMD_SCALAR)
			base = k->cpu_ms;
		rx_bench_metric(&r, "cpu_ms", k->cpu_ms);
		if (base > 0)
			rx_bench_metric(&r, "x_scalar", base / k->cpu_ms);
		st = rx_bench_add(b, &r);
	}
	return st;
}

enum rx_status rx_bench_simd(struct rx_bench *b)
{
	struct rx_ctx *ctx = rx_bench_ctx(b);
	const enum rx_simd saved = rx_ctx_simd(ctx);
	const int threads = rx_ctx_set_threads(ctx, 1);
	static double model[NP][2], target[NP][2];
	struct cyl c = {
	        .r = 0.15, .theta_max = 1.4, .height = 0.6, .px_per_m = 800, .u0 = 60, .v0 = 40};
	struct rx_mesh mesh = {0};
	uint32_t src[16];
	struct simd_case k;
	double *kmat = rx_malloc_array(NP * NP + 4 * NP, sizeof(double));
	double *out = NULL;
	enum rx_status st = RX_OK;

	memset(&k, 0, sizeof(k));
	if (!kmat || cyl_make(&c, 120, 125, 120) != 0 ||
	    !(out = rx_malloc_array((size_t)c.n_x * 2 + NP * RX_GSUM_N, sizeof(double)))) {
		st = rx_error(ctx, RX_ERR_NOMEM, "bench simd: out of memory");
		goto done;
	}
	shirt_sample(NP, 0.0, model);
	shirt_sample(NP, 0.37, target);
	for (size_t i = 0; i < NP; i++) {
		known_warp(target[i], target[i]);
		kmat[NP * NP + i] = sin(0.3 * (double)i);
		kmat[NP * NP + NP + i] = cos(0.7 * (double)i);
		for (size_t j = 0; j < NP; j++) {
			double dx = model[i][0] - model[j][0], dy = model[i][1] - model[j][1];
			kmat[i * NP + j] = rx_register_tps_u(dx * dx + dy * dy);
		}
	}
	k = (struct simd_case){.model = &model[0][0],
	                       .target = &target[0][0],
	                       .kmat = kmat,
	                       .v = kmat + NP * NP,
	                       .out = out,
	                       .c = &c,
	                       .mesh = &mesh,
	                       .src = src,
	                       .ctx = ctx};
	/* The default schedule's sigmas (docs/register.md): 0.2, then 0.1. */
	k.sigma = 0.2;
	if ((st = levels(b, "gmm-sums-400-s0.2", run_sums, &k)) != RX_OK)
		goto done;
	k.sigma = 0.1;
	if ((st = levels(b, "gmm-sums-400-s0.1", run_sums, &k)) != RX_OK ||
	    (st = levels(b, "kmul-400", run_kmul, &k)) != RX_OK ||
	    (st = levels(b, "cpd-400x400-it100", run_cpd, &k)) != RX_OK)
		goto done;
	if ((st = rx_tps_create(ctx, RX_IMPL_CPU, &k.tps)) != RX_OK ||
	    (st = rx_tps_solve(k.tps, c.n, c.c_r, c.c_f, c.geo_nn, 0.0, NULL)) != RX_OK ||
	    (st = levels(b, "tps-rows-120x15000", run_tps, &k)) != RX_OK)
		goto done;
	if ((st = rx_bench_torus(ctx, 125, 120, &mesh)) != RX_OK ||
	    !(k.dist = rx_malloc_array((size_t)mesh.n_vertices * 16, sizeof(float)))) {
		st = st != RX_OK ? st : rx_error(ctx, RX_ERR_NOMEM, "bench simd: out of memory");
		goto done;
	}
	for (uint32_t j = 0; j < 16; j++)
		src[j] = (uint32_t)((uint64_t)mesh.n_vertices * (2 * j + 1) / 32);
	if ((st = rx_geodesic_create_named(ctx, "cpu-sweep", &k.geo)) != RX_OK)
		goto done;
	st = levels(b, "sweep-16x15000", run_sweep, &k);
done:
	rx_geodesic_destroy(k.geo);
	rx_tps_destroy(k.tps);
	free(k.dist);
	rx_mesh_free(&mesh);
	cyl_free(&c);
	free(out);
	free(kmat);
	rx_ctx_set_simd(ctx, saved);
	rx_ctx_set_threads(ctx, threads);
	return st;
}
