/* What an implementation of the registration's Gaussian sums provides, and
 * the state they share (host/register only). */
#ifndef RX_REGISTER_REGISTER_IMPL_H
#define RX_REGISTER_REGISTER_IMPL_H

#include "register/register.h"

/* Per moving point i, the sums an implementation writes (RX_GSUM_N doubles):
 *	self  = Σ_k G(t_i, t_k),  self_g  = Σ_k (t_i − t_k) G(t_i, t_k)
 *	cross = Σ_j G(t_i, y_j),  cross_g = Σ_j (t_i − y_j) G(t_i, y_j)
 * each summed in double, in an order fixed by the implementation (not by
 * the thread count), so that any two differ only by rounding (~1e-15). */
enum {
	RX_GSUM_SELF,
	RX_GSUM_SELF_X,
	RX_GSUM_SELF_Y,
	RX_GSUM_CROSS,
	RX_GSUM_CROSS_X,
	RX_GSUM_CROSS_Y,
	RX_GSUM_N
};

struct rx_register_ops {
	const char *name;
	enum rx_status (*init)(struct rx_register *r);
	/* The target set (n × 2, normalised) for the following sums; called once
	 * per prepare, so a device keeps it resident across levels. */
	enum rx_status (*set_target)(struct rx_register *r, const double *y, size_t n);
	/* The bending kernel K (m × m row-major, r->kmat) for the following
	 * products; called once per prepare, so a device keeps it resident. */
	enum rx_status (*set_kernel)(struct rx_register *r, const double *k, size_t m);
	/* (ox, oy) = K (vx, vy), m values each, summed over k in index order;
	 * two products per evaluation. */
	enum rx_status (*kmul)(struct rx_register *r, const double *vx, const double *vy,
	                       double *ox, double *oy);
	/* The sums for m moving points t (m × 2) at scale sigma into out
	 * (m × RX_GSUM_N). */
	enum rx_status (*sums)(struct rx_register *r, const double *t, size_t m, double sigma,
	                       double *out);
	void (*fini)(struct rx_register *r); /* also after a failed init */
};

struct rx_register {
	struct rx_ctx *ctx; /* borrowed */
	const struct rx_register_ops *ops;
	void *priv; /* the implementation's state, owned by it */

	size_t m, n;         /* model (= control) and target point counts; 0: none */
	double mo[2], ms[2]; /* model normalisation: x̂ = (x − mo) / ms */
	double to[2], ts[2]; /* target: x = x̂ · ts + to */
	double *ctrl;        /* m × 2 normalised model points (the control points) */
	double *target;      /* n × 2 normalised target points */
	double *kmat;        /* m × m row-major: K_ik = U(|c_i − c_k|) */
	double *qr;          /* m × 3 column-major: the Householder vectors of [1 c] */
	double tau[3];
	/* Scratch, per evaluation: tpts, gpts m × 2 interleaved (x, y);
	 * wq, kw, kv m × 2 as an x column then a y column; gsum m × RX_GSUM_N. */
	double *tpts, *gpts, *wq, *kw, *kv, *gsum;
	double self_sigma, self_target; /* the cached constant term for self_sigma */

	double *param; /* m × 2: the last run's parameters */
	double *w;     /* m × 2: Q2 t of the last run; NULL: no warp yet */
};

extern const struct rx_register_ops rx_register_cpu_ops;
extern const struct rx_register_ops rx_register_cl_ops;

#define RX_REGISTER_MAX_THREADS 16

/* The CPU reference sums, also used for the constant target term; on up to
 * RX_REGISTER_MAX_THREADS threads (the online CPUs). */
void rx_register_cpu_sums(const double *t, size_t m, const double *y, size_t n, double sigma,
                          double *out);

/* register_tps.c: builds K and the QR of [1 c] from r->ctrl (r->m points). */
enum rx_status rx_register_build_basis(struct rx_register *r);
/* x (m values) ← Q x, or Qᵀ x with transpose. */
void rx_register_apply_q(const struct rx_register *r, int transpose, double *x);
/* (ox, oy) = K (vx, vy), each m values. */
void rx_register_kmul(const struct rx_register *r, const double *vx, const double *vy, double *ox,
                      double *oy);
/* w = Q2 t for param (m × 2 interleaved) into r->w (uses r->wq). */
enum rx_status rx_register_make_w(struct rx_register *r, const double *param);
/* U(r) = r² log r from a squared distance, U(0) = 0. */
double rx_register_tps_u(double r2);

#endif
