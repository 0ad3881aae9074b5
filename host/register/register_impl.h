/* What an implementation of the registration's Gaussian sums provides, and
 * the state they share (host/register only). */
#ifndef RX_REGISTER_REGISTER_IMPL_H
#define RX_REGISTER_REGISTER_IMPL_H

#include "core/simd.h"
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

/* register_pool.c: persistent worker threads. rx_register_pool_create gives
 * nthreads − 1 workers (the caller is the other thread), or NULL when
 * nthreads < 2 or none can start; rx_register_pool_run calls fn(arg, task)
 * for task 0..ntasks−1 on the caller and the workers and returns when all
 * are done (p NULL: all on the caller, in order). fn must give the same
 * result whichever thread runs a task. One caller at a time. */
struct rx_register_pool;
struct rx_register_pool *rx_register_pool_create(size_t nthreads);
void rx_register_pool_run(struct rx_register_pool *p, void (*fn)(void *, size_t), void *arg,
                          size_t ntasks);
size_t rx_register_pool_threads(const struct rx_register_pool *p); /* 1 for NULL */
void rx_register_pool_destroy(struct rx_register_pool *p);         /* NULL is fine */

/* The CPU sums (register_cpu.c) at SIMD level simd (a supported one; the
 * reference at RX_SIMD_SCALAR), also used for the constant target term; on
 * pool's threads (NULL: the caller's only). The result does not depend on
 * the pool or its thread count, bit for bit. */
void rx_register_cpu_sums(enum rx_simd simd, struct rx_register_pool *pool, const double *t,
                          size_t m, const double *y, size_t n, double sigma, double *out);
/* The CPU implementation's pool (NULL for another implementation, or with
 * one thread): other CPU work of a registration can run on it too. */
struct rx_register_pool *rx_register_cpu_pool(const struct rx_register *r);

/* Pairs with |a − b|²/σ² beyond this contribute exp(−40) ≈ 4e-18 of a self
 * term (>= 1): skipped, by every implementation alike (kernels/gmm.cl too). */
#define RX_GMM_CUTOFF 40.0
/* CPD's E-step drops a centroid whose |x − t|²/(2σ²) is beyond this (its
 * weight below 1e-26; cpd.c's reference alike). */
#define RX_CPD_CUTOFF 60.0
/* Blocks of 8 centroids at most (cpd.h's RX_CPD_MAX_MOVING), in words of
 * 64 for the kernels' near-block bits. */
#define RX_CPD_MAX_BLOCKS ((5000 / 8 + 63) / 64 * 64)

/* One point's sums against n interleaved points b in index order with
 * libm's exp (register_cpu.c, the reference): out = Σ G, Σ (a − b) G. */
void rx_gmm_point_scalar(double ax, double ay, const double *b, size_t n, double inv_s2,
                         double out[3]);
/* A point set for the vector kernels: x and y apart, padded to nb blocks
 * of 8 (padding lanes masked by last, the valid lanes of the final block);
 * per block the box of its real points, x min, x max, y min, y max, each
 * array padded to a multiple of 8 blocks with empty boxes (+inf, −inf). */
struct rx_gmm_set {
	const double *x, *y, *bx0, *bx1, *by0, *by1;
	size_t nb;
	unsigned last;
};
/* n interleaved points into a set (x, y, block boxes) in buf, 24 nb + 32
 * doubles (nb = ⌈n / 8⌉; zeros beyond n); register_cpu.c. */
struct rx_gmm_set rx_gmm_split_set(const double *p, size_t n, double *buf);
/* The vector kernels of one SIMD level (register_simd.c, written once in
 * register_gmm_kern.h). tbl: rx_gmm_table's. cross: one point against
 * all of y; self: row point a of block bi against t's blocks bi.., adding
 * the pairs of blocks > bi to col (24 doubles a block). kmul: rows lo..hi−1
 * of K (m × m) times vx and vy. */
struct rx_gmm_kernels {
	void (*cross)(double ax, double ay, const struct rx_gmm_set *y, double inv_s2,
	              const double *tbl, double out[3]);
	void (*self)(double ax, double ay, const struct rx_gmm_set *t, size_t bi, double inv_s2,
	             const double *tbl, double *col, double row[3]);
	void (*kmul)(const double *kmat, size_t m, size_t lo, size_t hi, const double *vx,
	             const double *vy, double *ox, double *oy);
	/* CPD's E-step (cpd.c), one fixed point x against the centroids t:
	 * den = c + Σ_j G_j (table exp, 0 beyond RX_CPD_CUTOFF), then P1 +=
	 * G / den, PX += G / den · x; kb scratch; kb, p1, px0, px1 8 t->nb
	 * doubles. Returns den (at least DBL_MIN). */
	double (*cpd_point)(double x0, double x1, const struct rx_gmm_set *t, double inv2s,
	                    double c, const double *tbl, double *kb, double *p1, double *px0,
	                    double *px1);
	/* CPD's M-step matrix: ap (k × kp, zeroed) += Σ_j p1_j q_j q_jᵀ for
	 * columns c >= r (q m × kp, zero beyond k; kp a multiple of 8), the
	 * reference's bits. */
	void (*cpd_gram)(const double *q, const double *p1, size_t m, size_t k, size_t kp,
	                 double *ap);
	/* CPD's M-step products, the reference's bits: z0, z1 (kp each,
	 * zeroed) += Σ_j q_j b_j over the m rows of q (m × kp, zero beyond k);
	 * and u0_j, u1_j = Σ_r qt_rj z_r (qt k × mp, mp a multiple of 16, zero
	 * beyond m; z k interleaved pairs) for j < mp. */
	void (*cpd_qt)(const double *q, size_t m, size_t kp, const double (*b)[2], double *z0,
	               double *z1);
	void (*cpd_q)(const double *qt, size_t mp, size_t k, const double *z, double *u0,
	              double *u1);
};
/* The kernels' exp table: 2^(i/16) for i 0..15, then the same 16 entries
 * split into their low and high 32-bit halves (the AVX2 lookup's form). */
#define RX_GMM_TABLE 32
void rx_gmm_table(double tbl[RX_GMM_TABLE]);
/* The level's kernels; NULL for RX_SIMD_SCALAR (the plain loops) or a level
 * this build has none for. The caller checks rx_simd_supported. */
const struct rx_gmm_kernels *rx_gmm_kernels(enum rx_simd s);

/* register_tps.c: builds K and the QR of [1 c] from r->ctrl (r->m points). */
enum rx_status rx_register_build_basis(struct rx_register *r);
/* x (m values) ← Q x, or Qᵀ x with transpose. */
void rx_register_apply_q(const struct rx_register *r, int transpose, double *x);
/* (ox, oy) = K (vx, vy), each m values; _rows: only rows lo..hi−1 of the
 * result (each row summed the same way, so a split changes no bit). */
void rx_register_kmul(const struct rx_register *r, const double *vx, const double *vy, double *ox,
                      double *oy);
void rx_register_kmul_rows(const struct rx_register *r, size_t lo, size_t hi, const double *vx,
                           const double *vy, double *ox, double *oy);
/* The reference of the kernels' kmul: plain loops, k in order. */
void rx_register_kmul_plain(const double *kmat, size_t m, size_t lo, size_t hi, const double *vx,
                            const double *vy, double *ox, double *oy);
/* w = Q2 t for param (m × 2 interleaved) into r->w (uses r->wq). */
enum rx_status rx_register_make_w(struct rx_register *r, const double *param);
/* U(r) = r² log r from a squared distance, U(0) = 0. */
double rx_register_tps_u(double r2);

#endif
