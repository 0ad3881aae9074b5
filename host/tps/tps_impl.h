/* What an implementation of rx_tps provides (host/tps only). */
#ifndef RX_TPS_TPS_IMPL_H
#define RX_TPS_TPS_IMPL_H

#include <math.h>

#include "core/simd.h"
#include "tps/tps.h"

/* The solved spline in the form every implementation evaluates:
 *	W(x) = a0 + A·(x − centre) + Σ_j κ(Γ(x, C_R_j) · inv_l) · w_j
 * The affine part is folded back from the whitened basis of the solve into
 * the caller's coordinates, centred so that float devices lose little. */
struct rx_tps_model {
	int n;        /* control points; 0 = not solved */
	double inv_l; /* 1 / L */
	double centre[3];
	double a0[2];
	double a[2][3]; /* row d: ∂W_d/∂x */
	double *w;      /* n×2 kernel weights, owned by the rx_tps */
	/* RX_TPS_LN_TAB pairs (ln c_k, 1/c_k), c_k = 1 + k/RX_TPS_LN_TAB, for the
	 * reference's logarithm; owned by the rx_tps, filled by rx_tps_create. */
	double *ln_tab;
};

#define RX_TPS_LN_BITS 12
#define RX_TPS_LN_TAB  (1 << RX_TPS_LN_BITS)

/* One checked evaluation; pointers borrowed for the call. */
struct rx_tps_job {
	size_t n_x;
	const double *x;    /* n_x×3 */
	const float *gamma; /* n_x×n, row i = vertex i */
	double *out;        /* n_x×2 */
};

struct rx_tps_ops {
	const char *name;
	enum rx_status (*init)(struct rx_tps *t);
	/* After a successful solve: take the new model (e.g. upload ω). */
	enum rx_status (*load)(struct rx_tps *t);
	enum rx_status (*eval)(struct rx_tps *t, const struct rx_tps_job *job);
	void (*fini)(struct rx_tps *t); /* also after a failed init */
};

struct rx_tps {
	struct rx_ctx *ctx; /* borrowed */
	const struct rx_tps_ops *ops;
	struct rx_tps_model m;
	void *priv; /* the implementation's state, owned by it */
};

extern const struct rx_tps_ops rx_tps_cl_ops;

/* κ(d) = d² log d with κ(0) = 0 (the limit); d ≥ 0. */
static inline double rx_tps_kappa(double d)
{
	return d > 0.0 ? d * d * log(d) : 0.0;
}

/* The garment's half of a solve (tps_solve.c): fills t->m from s and c_f. */
enum rx_status rx_tps_solve_model(struct rx_tps *t, const struct rx_tps_system *s,
                                  const double *c_f, struct rx_tps_info *info);

/* The reference evaluation, also used for the fit residual. */
void rx_tps_eval_ref(const struct rx_tps_model *m, const struct rx_tps_job *job);

/* The affine part of W at x (3 values): uv[0], uv[1]; every CPU path
 * starts a vertex from it. */
static inline void rx_tps_affine(const struct rx_tps_model *m, const double *x, double uv[2])
{
	double d[3];

	for (int c = 0; c < 3; c++)
		d[c] = x[c] - m->centre[c];
	for (int k = 0; k < 2; k++)
		uv[k] = m->a0[k] + m->a[k][0] * d[0] + m->a[k][1] * d[1] + m->a[k][2] * d[2];
}
/* tps_simd.c: the rows at a SIMD level (core/simd.h; NULL for scalar or a
 * level this build lacks), which evaluate as the reference does with wu, wv
 * the u and v columns of m->w (n each, zero from n to the next multiple of
 * 8), to rounding (lanes summed apart). */
typedef void (*rx_tps_rows_fn)(const struct rx_tps_model *m, const struct rx_tps_job *job,
                               const double *wu, const double *wv);
rx_tps_rows_fn rx_tps_rows(enum rx_simd s);

#endif
