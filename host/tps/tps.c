/* The TPS interface (argument checks, choice of implementation), the CPU
 * reference evaluation (the Euclidean distance tables: tps_dist.c). */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/par.h"
#include "core/registry.h"
#include "tps/tps_impl.h"

/* ln g for a float g > 0, to double accuracy (a few ulp of the result:
 * ≤ 1e-15 absolute for g in [1e-3, 1], ≤ 3e-14 at the ends of the float
 * range), about twice as fast as libm's log: the evaluation makes 1.8 M
 * of them for a t-shirt and they are most of its time. g = 2^e · m with m in
 * [1, 2) read from the bits; m = c_k (1 + r) with c_k from the top mantissa
 * bits, so 0 ≤ r < 2^-12 and five terms of ln(1 + r) leave an error below
 * r⁶/6 ≈ 10⁻²². m − c_k is exact (both have ≤ 24 significant bits). */
static inline double ln_float(const double *tab, float g)
{
	uint32_t b, mb;
	float mf;
	double r;
	int e;
	size_t k;

	memcpy(&b, &g, sizeof(b));
	e = (int)(b >> 23) - 127;
	if (e == -127) /* subnormal: not a distance anyone measures */
		return log((double)g);
	k = (b >> (23 - RX_TPS_LN_BITS)) & (RX_TPS_LN_TAB - 1);
	mb = (b & 0x7fffffu) | 0x3f800000u;
	memcpy(&mf, &mb, sizeof(mf));
	r = ((double)mf - (1.0 + (double)k / RX_TPS_LN_TAB)) * tab[2 * k + 1];
	return e * 0.69314718055994530942 + tab[2 * k] +
	       r * (1.0 - r * (0.5 - r * (1.0 / 3 - r * (0.25 - r * 0.2))));
}

void rx_tps_eval_ref(const struct rx_tps_model *m, const struct rx_tps_job *job)
{
	const size_t n = (size_t)m->n;
	const double ln_inv_l = log(m->inv_l);

	for (size_t i = 0; i < job->n_x; i++) {
		const double *x = job->x + 3 * i;
		const float *g = job->gamma + i * n;
		double a[2], u, v;

		rx_tps_affine(m, x, a);
		u = a[0];
		v = a[1];
		for (size_t j = 0; j < n; j++) {
			/* κ(g/L) = (g/L)² (ln g − ln L); κ(0) = 0; NaN for a
			 * negative or NaN g, which rx_tps_eval then reports. */
			double s = (double)g[j] * m->inv_l;
			double k = g[j] > 0.0f    ? s * s * (ln_float(m->ln_tab, g[j]) + ln_inv_l)
			           : g[j] == 0.0f ? 0.0
			                          : (double)NAN;
			u += k * m->w[2 * j];
			v += k * m->w[2 * j + 1];
		}
		job->out[2 * i] = u;
		job->out[2 * i + 1] = v;
	}
}

static enum rx_status cpu_init(struct rx_tps *t)
{
	(void)t;
	return RX_OK;
}

static enum rx_status cpu_load(struct rx_tps *t)
{
	(void)t;
	return RX_OK;
}

/* Rows per thread below which a thread costs more than it saves (a
 * thread's start is ~50 µs, a row of 120 centres ~0.6 µs). */
#define CPU_MIN_ROWS 2048

struct cpu_slice {
	const struct rx_tps_model *m;
	struct rx_tps_job job;
	rx_tps_rows_fn rows; /* NULL: the reference */
	const double *wu, *wv;
};

static void cpu_slice_run(void *arg)
{
	struct cpu_slice *s = arg;

	if (s->rows)
		s->rows(s->m, &s->job, s->wu, s->wv);
	else
		rx_tps_eval_ref(s->m, &s->job);
}

/* Rows are independent: contiguous ranges on the CPUs, each row computed
 * by the same code whatever the split, so the result has the same bits. */
static enum rx_status cpu_eval(struct rx_tps *t, const struct rx_tps_job *job)
{
	struct cpu_slice sl[RX_PAR_MAX_THREADS];
	const size_t nt = rx_par_threads(t->ctx, job->n_x / CPU_MIN_ROWS), n = (size_t)t->m.n;
	/* The vector rows want ω's columns apart; without them (the context's
	 * level is scalar, out of memory) the reference runs. */
	rx_tps_rows_fn rows = rx_tps_rows(rx_ctx_simd(t->ctx));
	const size_t n8 = (n + 7) / 8 * 8; /* zero-padded to whole blocks of 8 */
	double *wuv = rows ? rx_alloc_array(2 * n8, sizeof(double)) : NULL;

	for (size_t j = 0; wuv && j < n; j++) {
		wuv[j] = t->m.w[2 * j];
		wuv[n8 + j] = t->m.w[2 * j + 1];
	}
	for (size_t k = 0; k < nt; k++) {
		size_t lo = job->n_x * k / nt, hi = job->n_x * (k + 1) / nt;
		sl[k] = (struct cpu_slice){
		        &t->m,
		        {hi - lo, job->x + 3 * lo, job->gamma + n * lo, job->out + 2 * lo},
		        wuv ? rows : NULL,
		        wuv,
		        wuv ? wuv + n8 : NULL};
	}
	rx_par_run(nt, cpu_slice_run, sl, sizeof(sl[0]));
	free(wuv);
	return RX_OK;
}

static void cpu_fini(struct rx_tps *t)
{
	(void)t;
}

static const struct rx_tps_ops cpu_ops = {"cpu", cpu_init, cpu_load, cpu_eval, cpu_fini};

static const struct rx_impl_entry impls[] = {
        {"cpu", RX_IMPL_CPU, NULL, &cpu_ops},
        {"opencl", RX_IMPL_OPENCL, rx_registry_opencl, &rx_tps_cl_ops},
};
const struct rx_registry rx_tps_registry = {"tps", impls, sizeof(impls) / sizeof(impls[0])};

enum rx_status rx_tps_create(struct rx_ctx *ctx, enum rx_impl impl, struct rx_tps **out)
{
	const struct rx_impl_entry *e;
	struct rx_tps *t;
	enum rx_status st;

	if (!ctx || !out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_tps_create: NULL argument");
	*out = NULL;
	if ((st = rx_registry_find_impl(ctx, &rx_tps_registry, impl, &e)) != RX_OK)
		return st;
	t = rx_alloc_array(1, sizeof(*t));
	if (!t)
		return rx_error(ctx, RX_ERR_NOMEM, "tps: out of memory");
	t->ctx = ctx;
	t->m.ln_tab = rx_alloc_array(2 * RX_TPS_LN_TAB, sizeof(double));
	if (!t->m.ln_tab) {
		free(t);
		return rx_error(ctx, RX_ERR_NOMEM, "tps: out of memory");
	}
	for (int k = 0; k < RX_TPS_LN_TAB; k++) {
		double c = 1.0 + (double)k / RX_TPS_LN_TAB;
		t->m.ln_tab[2 * k] = log(c);
		t->m.ln_tab[2 * k + 1] = 1.0 / c;
	}
	t->ops = e->ops;
	if ((st = t->ops->init(t)) != RX_OK) {
		rx_tps_destroy(t);
		return st;
	}
	*out = t;
	return RX_OK;
}

enum rx_status rx_tps_solve_system(struct rx_tps *t, const struct rx_tps_system *s,
                                   const double *c_f, struct rx_tps_info *info)
{
	enum rx_status st;

	if (!t)
		return RX_ERR_INVALID_ARG;
	t->m.n = 0;
	if (!s || !c_f)
		return rx_error(t->ctx, RX_ERR_INVALID_ARG, "tps solve: NULL argument");
	if ((st = rx_tps_solve_model(t, s, c_f, info)) != RX_OK)
		return st;
	if ((st = t->ops->load(t)) != RX_OK)
		t->m.n = 0;
	return st;
}

enum rx_status rx_tps_solve(struct rx_tps *t, int n, const double *c_r, const double *c_f,
                            const float *gamma_nn, double lambda_rel, struct rx_tps_info *info)
{
	struct rx_tps_system *s = NULL;
	double t0 = rx_now_ms();
	enum rx_status st;

	if (!t)
		return RX_ERR_INVALID_ARG;
	t->m.n = 0;
	if (!c_r || !c_f || !gamma_nn)
		return rx_error(t->ctx, RX_ERR_INVALID_ARG, "tps solve: NULL argument");
	if ((st = rx_tps_system_create(t->ctx, n, c_r, gamma_nn, lambda_rel, &s)) == RX_OK &&
	    (st = rx_tps_solve_system(t, s, c_f, info)) == RX_OK && info)
		info->solve_ms = rx_now_ms() - t0; /* both halves */
	rx_tps_system_destroy(s);
	return st;
}

/* The index of the first distance that is NaN, infinite or < 0; n if none.
 * Only run once an evaluation came out non-finite, to say why. */
static size_t first_bad_distance(const float *g, size_t n)
{
	for (size_t i = 0; i < n; i++)
		if (!(g[i] >= 0.0f && g[i] <= FLT_MAX))
			return i;
	return n;
}

enum rx_status rx_tps_eval(struct rx_tps *t, size_t n_x, const double *x, const float *gamma,
                           double *out_uv)
{
	struct rx_tps_job job = {n_x, x, gamma, out_uv};
	enum rx_status st;
	size_t cells;

	if (!t)
		return RX_ERR_INVALID_ARG;
	if (t->m.n == 0)
		return rx_error(t->ctx, RX_ERR_INVALID_ARG,
		                "tps eval: the spline is not solved (no successful rx_tps_solve)");
	if (n_x == 0)
		return RX_OK;
	if (!x || !gamma || !out_uv)
		return rx_error(t->ctx, RX_ERR_INVALID_ARG, "tps eval: NULL argument");
	if (rx_mul_size(n_x, (size_t)t->m.n, &cells) || cells > ((size_t)1 << 31))
		return rx_error(t->ctx, RX_ERR_LIMIT, "tps eval: %zu × %d table: too large", n_x,
		                t->m.n);
	for (size_t i = 0; i < 3 * n_x; i++)
		if (!isfinite(x[i]))
			return rx_error(t->ctx, RX_ERR_INVALID_ARG,
			                "tps eval: vertex %zu: position is not finite", i / 3);
	if ((st = t->ops->eval(t, &job)) != RX_OK)
		return st;
	/* A NaN, infinite or negative Γ makes its vertex's W non-finite in
	 * every implementation (κ of a negative distance is NaN there), so the
	 * 2·n_x outputs are checked instead of the n_x·n table: a separate pass
	 * over the table cost a fifth of the CPU evaluation. */
	for (size_t i = 0; i < 2 * n_x; i++)
		if (!isfinite(out_uv[i])) {
			size_t b = first_bad_distance(gamma, cells);
			if (b < cells)
				return rx_error(
				        t->ctx, RX_ERR_INVALID_ARG,
				        "tps eval: Γ(%zu, %zu) = %g: must be finite and >= 0",
				        b / (size_t)t->m.n, b % (size_t)t->m.n, (double)gamma[b]);
			return rx_error(t->ctx, RX_ERR_LIMIT,
			                "tps eval: vertex %zu: the mapping overflows (%g, %g)",
			                i / 2, out_uv[i & ~(size_t)1], out_uv[i | 1]);
		}
	return RX_OK;
}

const char *rx_tps_name(const struct rx_tps *t)
{
	return t ? t->ops->name : "none";
}

void rx_tps_destroy(struct rx_tps *t)
{
	if (!t)
		return;
	t->ops->fini(t);
	free(t->m.w);
	free(t->m.ln_tab);
	free(t);
}
