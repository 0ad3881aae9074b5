/* Non-rigid CPD, low-rank M-step (see cpd.h; the update formulas are those of
 * Myronenko & Song 2010 for the Gaussian-RBF case and of the low-rank variant
 * of their code). */
#include <cblas.h>
#include <float.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "register/cpd.h"
#include "register/register_impl.h"

#define D 2 /* dimension */

_Static_assert(RX_CPD_MAX_MOVING <= 8 * RX_CPD_MAX_BLOCKS, "the kernels' near-block bits");

void rx_cpd_defaults(struct rx_cpd_opts *o)
{
	o->beta = 2;
	o->lambda = 3;
	o->w = 0.1;
	o->max_iter = 150;
	o->tol = 1e-5;
	o->rank = 60;
}

struct em {
	size_t n, m;
	int k;                   /* eigenpairs kept */
	double (*x)[2], (*y)[2]; /* normalised copies */
	double *q, *lam;         /* m × k eigenvectors (row-major), k eigenvalues */
	double (*t)[2], (*w)[2], (*px)[2], (*b)[2];
	double *p1, *kb; /* m each (kb: m8) */
	double *a, *z;   /* k × k, k × 2 */
	double sigma2, lambda, wout, l;
	/* The vector E-step (NULL: the reference loops): the level's kernels,
	 * the table of their exp, T as a block set, P1 and PX apart (m8 each). */
	const struct rx_gmm_kernels *gk;
	double tbl[RX_GMM_TABLE];
	double *tset, *vp1, *vpx0, *vpx1; /* tset: rx_gmm_split_set's buffer */
	/* The M-step's matrix by the kernel: Q with rows padded to kp (a
	 * multiple of 8) and the k × kp matrix it fills. */
	double *qp, *ap;
	size_t kp;
	/* The M-step's products by the kernels: Q transposed (k × mp, mp a
	 * multiple of 16, zero beyond m) and the padded z (2 kp). NULL: the
	 * reference loops. us: Q z (2 mp), on either path. */
	double *qt, *zs, *us;
	size_t mp;
};

/* (p - mean) / scale into out, scale the root-mean-square radius; -1 when a
 * coordinate is not finite or the set has no extent. */
static int normalise(const double (*p)[2], size_t n, double (*out)[2], double mean[2],
                     double *scale)
{
	double ss = 0;

	mean[0] = mean[1] = 0;
	for (size_t i = 0; i < n; i++) {
		if (!isfinite(p[i][0]) || !isfinite(p[i][1]))
			return -1;
		mean[0] += p[i][0];
		mean[1] += p[i][1];
	}
	mean[0] /= (double)n;
	mean[1] /= (double)n;
	for (size_t i = 0; i < n; i++) {
		out[i][0] = p[i][0] - mean[0];
		out[i][1] = p[i][1] - mean[1];
		ss += out[i][0] * out[i][0] + out[i][1] * out[i][1];
	}
	*scale = sqrt(ss / (double)n);
	if (!(*scale > 1e-9 * (1 + fabs(mean[0]) + fabs(mean[1]))))
		return -1;
	for (size_t i = 0; i < n; i++) {
		out[i][0] /= *scale;
		out[i][1] /= *scale;
	}
	return 0;
}

/* Q (m x p, row major) orthonormalised in place: its columns' span kept. */
static int orthonormalise(size_t m, size_t p, double *q, double *tau)
{
	return LAPACKE_dgeqrf(LAPACK_ROW_MAJOR, (lapack_int)m, (lapack_int)p, q, (lapack_int)p,
	                      tau) ||
	       LAPACKE_dorgqr(LAPACK_ROW_MAJOR, (lapack_int)m, (lapack_int)p, (lapack_int)p, q,
	                      (lapack_int)p, tau);
}

/* The k largest eigenpairs of G, those below 1e-8 of the largest dropped.
 * By subspace iteration (Halko, Martinsson & Tropp 2011, algorithm 4.4):
 * the span of G^3 W for a fixed W of k + 10 columns, then the eigenpairs
 * of G projected on it. A Gaussian kernel's spectrum falls off
 * geometrically, so the pairs kept come out as LAPACK's dsyevr on the
 * whole of G gives them to rounding (1e-15 of the largest, measured), at
 * a third of its time (dsyevr's reduction to tridiagonal form was 18 ms
 * of a 400-point CPD's 60). */
static enum rx_status eigen(struct rx_ctx *ctx, struct em *e, double beta, int rank)
{
	const size_t m = e->m;
	const int k = rank < (int)m ? rank : (int)m;
	const size_t p = (size_t)k + 10 < m ? (size_t)k + 10 : m;
	double *g = rx_alloc_array(m * m, sizeof(double));
	double *q = rx_alloc_array(m * p, sizeof(double)),
	       *w = rx_alloc_array(m * p, sizeof(double));
	double *b = rx_alloc_array(p * p, sizeof(double)),
	       *zb = rx_alloc_array(p * p, sizeof(double));
	double *ev = rx_alloc_array(p, sizeof(double)), *tau = rx_alloc_array(p, sizeof(double));
	lapack_int *sup = rx_alloc_array(2 * p, sizeof(lapack_int));
	unsigned long long seed = 0x9e3779b97f4a7c15ull;
	enum rx_status st = RX_OK;
	int found = 0, j0;
	lapack_int info;

	if (!g || !q || !w || !b || !zb || !ev || !tau || !sup) {
		st = rx_error(ctx, RX_ERR_NOMEM, "cpd: out of memory (%zu points)", m);
		goto out;
	}
	for (size_t i = 0; i < m; i++)
		for (size_t j = 0; j <= i; j++) {
			double dx = e->y[i][0] - e->y[j][0], dy = e->y[i][1] - e->y[j][1];
			g[j * m + i] = exp(-(dx * dx + dy * dy) / (2 * beta * beta));
		}
	/* a fixed start (a linear congruential sequence in [-1, 1)): the same
	 * result every run */
	for (size_t i = 0; i < m * p; i++) {
		seed = seed * 6364136223846793005ull + 1442695040888963407ull;
		w[i] = (double)(seed >> 11) * (2.0 / 9007199254740992.0) - 1;
	}
	for (int it = 0; it < 3; it++) {
		cblas_dsymm(CblasRowMajor, CblasLeft, CblasUpper, (int)m, (int)p, 1, g, (int)m,
		            it ? q : w, (int)p, 0, it ? w : q, (int)p);
		if (it)
			memcpy(q, w, m * p * sizeof(*q));
		if (orthonormalise(m, p, q, tau)) {
			st = rx_error(ctx, RX_ERR_SINGULAR, "cpd: the subspace of G is degenerate");
			goto out;
		}
	}
	/* B = Q^T G Q, its eigenpairs (ascending), G's as Q Z */
	cblas_dsymm(CblasRowMajor, CblasLeft, CblasUpper, (int)m, (int)p, 1, g, (int)m, q, (int)p,
	            0, w, (int)p);
	cblas_dgemm(CblasRowMajor, CblasTrans, CblasNoTrans, (int)p, (int)p, (int)m, 1, q, (int)p,
	            w, (int)p, 0, b, (int)p);
	info = LAPACKE_dsyevr(LAPACK_ROW_MAJOR, 'V', 'A', 'U', (lapack_int)p, b, (lapack_int)p, 0,
	                      0, 0, 0, 0, &found, ev, zb, (lapack_int)p, sup);
	if (info != 0 || found != (int)p || !(ev[p - 1] > 0)) {
		st = rx_error(ctx, RX_ERR_SINGULAR, "cpd: eigen-decomposition of G failed (%d)",
		              (int)info);
		goto out;
	}
	cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, (int)m, (int)p, (int)p, 1, q, (int)p,
	            zb, (int)p, 0, w, (int)p);
	j0 = (int)p - k;
	while (j0 < (int)p - 1 && !(ev[j0] > 1e-8 * ev[p - 1]))
		j0++;
	e->k = (int)p - j0;
	e->q = rx_alloc_array(m * (size_t)e->k, sizeof(double));
	e->lam = rx_alloc_array((size_t)e->k, sizeof(double));
	if (!e->q || !e->lam) {
		st = rx_error(ctx, RX_ERR_NOMEM, "cpd: out of memory");
		goto out;
	}
	for (int j = 0; j < e->k; j++)
		e->lam[j] = ev[j0 + j];
	for (size_t i = 0; i < m; i++)
		for (int j = 0; j < e->k; j++)
			e->q[i * (size_t)e->k + (size_t)j] = w[i * p + (size_t)(j0 + j)];
out:
	free(g);
	free(q);
	free(w);
	free(b);
	free(zb);
	free(ev);
	free(tau);
	free(sup);
	return st;
}

/* The E-step's sums with the level's kernels (table exp, lanes summed
 * apart, far blocks skipped: equal to the reference's to rounding); the
 * rest as estep. */
static void estep_vec(struct em *e, double c, double inv2s, double *sxx, double *np)
{
	const size_t m = e->m, m8 = (m + 7) / 8 * 8;
	const struct rx_gmm_set t = rx_gmm_split_set(&e->t[0][0], m, e->tset);
	double l = 0;

	memset(e->vp1, 0, m8 * sizeof(double));
	memset(e->vpx0, 0, m8 * sizeof(double));
	memset(e->vpx1, 0, m8 * sizeof(double));
	for (size_t i = 0; i < e->n; i++) {
		const double x0 = e->x[i][0], x1 = e->x[i][1];
		const double den = e->gk->cpd_point(x0, x1, &t, inv2s, c, e->tbl, e->kb, e->vp1,
		                                    e->vpx0, e->vpx1);
		*sxx += (den - c) * (1 / den) * (x0 * x0 + x1 * x1);
		l -= log(den);
	}
	*np = 0;
	for (size_t j = 0; j < m; j++) {
		e->p1[j] = e->vp1[j];
		e->px[j][0] = e->vpx0[j];
		e->px[j][1] = e->vpx1[j];
		*np += e->p1[j];
	}
	e->l = l + D * *np / 2 * log(e->sigma2);
}

/* E-step: P1, PX and the terms of sigma^2 and the likelihood; returns
 * sum_n Pt1_n |x_n|^2 in *sxx and sum P1 in *np. Each fixed point's column of
 * P is made and used at once, so nothing of size m × n is kept. */
static void estep(struct em *e, double *sxx, double *np)
{
	size_t m = e->m;
	double c = 2 * M_PI * e->sigma2 * e->wout / (1 - e->wout) * (double)m / (double)e->n;
	double inv2s = 1 / (2 * e->sigma2), l = 0;

	memset(e->p1, 0, m * sizeof(double));
	memset(e->px, 0, m * sizeof(*e->px));
	*sxx = 0;
	if (e->gk) {
		estep_vec(e, c, inv2s, sxx, np);
		return;
	}
	for (size_t i = 0; i < e->n; i++) {
		double den = c, inv, x0 = e->x[i][0], x1 = e->x[i][1];
		for (size_t j = 0; j < m; j++) {
			double dx = x0 - e->t[j][0], dy = x1 - e->t[j][1];
			double a = (dx * dx + dy * dy) * inv2s;
			e->kb[j] = a < RX_CPD_CUTOFF ? exp(-a) : 0; /* below 1e-26: no weight */
			den += e->kb[j];
		}
		if (den < DBL_MIN)
			den = DBL_MIN; /* w = 0 and no centroid near: the point is ignored */
		inv = 1 / den;
		for (size_t j = 0; j < m; j++) {
			double p = e->kb[j] * inv;
			e->p1[j] += p;
			e->px[j][0] += p * x0;
			e->px[j][1] += p * x1;
		}
		*sxx += (den - c) * inv * (x0 * x0 + x1 * x1);
		l -= log(den);
	}
	*np = 0;
	for (size_t j = 0; j < m; j++)
		*np += e->p1[j];
	e->l = l + D * *np / 2 * log(e->sigma2);
}

/* z = Q^T b (k interleaved pairs), each entry over j in order. */
static void qt_times(struct em *e, const double (*b)[2])
{
	const size_t m = e->m, k = (size_t)e->k;

	if (e->qt) {
		memset(e->zs, 0, 2 * e->kp * sizeof(double));
		e->gk->cpd_qt(e->qp, m, e->kp, b, e->zs, e->zs + e->kp);
		for (size_t r = 0; r < k; r++) {
			e->z[2 * r] = e->zs[r];
			e->z[2 * r + 1] = e->zs[e->kp + r];
		}
		return;
	}
	memset(e->z, 0, k * 2 * sizeof(double));
	for (size_t j = 0; j < m; j++)
		for (size_t r = 0; r < k; r++) {
			e->z[2 * r] += e->q[j * k + r] * b[j][0];
			e->z[2 * r + 1] += e->q[j * k + r] * b[j][1];
		}
}

/* Q z into u0, u1 (m each), each entry over r in order from 0. */
static void q_times(struct em *e, double *u0, double *u1)
{
	const size_t m = e->m, k = (size_t)e->k;

	if (e->qt) {
		e->gk->cpd_q(e->qt, e->mp, k, e->z, u0, u1);
		return;
	}
	for (size_t j = 0; j < m; j++) {
		const double *qj = e->q + j * k;
		double a = 0, c = 0;
		for (size_t r = 0; r < k; r++) {
			a += qj[r] * e->z[2 * r];
			c += qj[r] * e->z[2 * r + 1];
		}
		u0[j] = a;
		u1[j] = c;
	}
}

/* M-step: W from (d(P1) G + s I) W = PX - d(P1) Y with G = Q L Q^T through
 * Woodbury, W = (B - d(P1) Q (s L^-1 + Q^T d(P1) Q)^-1 Q^T B) / s; then
 * T = Y + G W and sigma^2. Returns the regulariser tr(W^T G W). */
static enum rx_status mstep(struct rx_ctx *ctx, struct em *e, double sxx, double np, double *reg)
{
	size_t m = e->m, k = (size_t)e->k;
	double s = e->lambda * e->sigma2, num = sxx, *u0 = e->us, *u1 = e->us + e->mp;
	lapack_int info;

	memset(e->a, 0, k * k * sizeof(double));
	for (size_t j = 0; j < m; j++) {
		e->b[j][0] = e->px[j][0] - e->p1[j] * e->y[j][0];
		e->b[j][1] = e->px[j][1] - e->p1[j] * e->y[j][1];
	}
	if (e->qp) {
		/* The kernel's entries are the loop's below, bit for bit. */
		memset(e->ap, 0, k * e->kp * sizeof(double));
		e->gk->cpd_gram(e->qp, e->p1, m, k, e->kp, e->ap);
		for (size_t r = 0; r < k; r++)
			memcpy(e->a + r * k + r, e->ap + r * e->kp + r, (k - r) * sizeof(double));
	}
	for (size_t j = 0; !e->qp && j < m; j++) {
		const double *qj = e->q + j * k;
		for (size_t r = 0; r < k; r++) {
			double pq = e->p1[j] * qj[r];
			for (size_t c = r; c < k; c++)
				e->a[r * k + c] += pq * qj[c];
		}
	}
	qt_times(e, (const double(*)[2])e->b);
	for (size_t r = 0; r < k; r++)
		e->a[r * k + r] += s / e->lam[r];
	info = LAPACKE_dposv(LAPACK_ROW_MAJOR, 'U', (lapack_int)k, 2, e->a, (lapack_int)k, e->z, 2);
	if (info != 0)
		return rx_error(ctx, RX_ERR_SINGULAR,
		                "cpd: M-step system not positive definite (%d)", (int)info);
	/* W, then Q^T W (reusing z) for T and the regulariser. */
	q_times(e, u0, u1);
	for (size_t j = 0; j < m; j++) {
		e->w[j][0] = (e->b[j][0] - e->p1[j] * u0[j]) / s;
		e->w[j][1] = (e->b[j][1] - e->p1[j] * u1[j]) / s;
	}
	qt_times(e, (const double(*)[2])e->w);
	*reg = 0;
	for (size_t r = 0; r < k; r++) {
		*reg += e->lam[r] * (e->z[2 * r] * e->z[2 * r] + e->z[2 * r + 1] * e->z[2 * r + 1]);
		e->z[2 * r] *= e->lam[r];
		e->z[2 * r + 1] *= e->lam[r];
	}
	q_times(e, u0, u1);
	for (size_t j = 0; j < m; j++) {
		e->t[j][0] = e->y[j][0] + u0[j];
		e->t[j][1] = e->y[j][1] + u1[j];
		num += e->p1[j] * (e->t[j][0] * e->t[j][0] + e->t[j][1] * e->t[j][1]) -
		       2 * (e->px[j][0] * e->t[j][0] + e->px[j][1] * e->t[j][1]);
	}
	e->sigma2 = fabs(num) / (np * D);
	if (!isfinite(e->sigma2) || !isfinite(*reg))
		return rx_error(ctx, RX_ERR_SINGULAR, "cpd: EM diverged (sigma^2 %g)", e->sigma2);
	if (e->sigma2 < 1e-10)
		e->sigma2 = 1e-10; /* every point on a centroid: done, keep the logs finite */
	return RX_OK;
}

static enum rx_status check(struct rx_ctx *ctx, size_t n, size_t m, const struct rx_cpd_opts *o)
{
	if (n < RX_CPD_MIN_POINTS || m < RX_CPD_MIN_POINTS || n > RX_CPD_MAX_FIXED ||
	    m > RX_CPD_MAX_MOVING)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "cpd: %zu fixed and %zu moving points (%d to %d and %d each)", n, m,
		                RX_CPD_MIN_POINTS, RX_CPD_MAX_FIXED, RX_CPD_MAX_MOVING);
	if (!(o->beta > 0) || !(o->lambda > 0) || !(o->w >= 0 && o->w < 1) || o->max_iter < 1 ||
	    !(o->tol >= 0) || o->rank < 1 || !isfinite(o->beta) || !isfinite(o->lambda))
		return rx_error(
		        ctx, RX_ERR_INVALID_ARG,
		        "cpd: options out of range (beta %g, lambda %g, w %g, %d iterations, "
		        "tol %g, rank %d)",
		        o->beta, o->lambda, o->w, o->max_iter, o->tol, o->rank);
	return RX_OK;
}

enum rx_status rx_cpd_run(struct rx_ctx *ctx, const double (*x)[2], size_t n, const double (*y)[2],
                          size_t m, const struct rx_cpd_opts *o, double (*t)[2],
                          struct rx_cpd_stats *stats)
{
	struct em e = {0};
	struct rx_cpd_stats sd = {0};
	double mx[2], sx, my[2], sy, l_old = 0, reg = 0, t0 = rx_now_ms();
	enum rx_status st;

	if (!stats)
		stats = &sd;
	memset(stats, 0, sizeof(*stats));
	if ((st = check(ctx, n, m, o)) != RX_OK)
		return st;
	e.n = n;
	e.m = m;
	e.x = rx_alloc_array(n, sizeof(*e.x));
	e.y = rx_alloc_array(m, sizeof(*e.y));
	e.t = rx_alloc_array(m, sizeof(*e.t));
	e.w = rx_alloc_array(m, sizeof(*e.w));
	e.px = rx_alloc_array(m, sizeof(*e.px));
	e.b = rx_alloc_array(m, sizeof(*e.b));
	e.p1 = rx_alloc_array(m, sizeof(double));
	e.kb = rx_alloc_array((m + 7) / 8 * 8, sizeof(double));
	if (!e.x || !e.y || !e.t || !e.w || !e.px || !e.b || !e.p1 || !e.kb) {
		st = rx_error(ctx, RX_ERR_NOMEM, "cpd: out of memory");
		goto out;
	}
	if (normalise(x, n, e.x, mx, &sx) || normalise(y, m, e.y, my, &sy)) {
		st = rx_error(ctx, RX_ERR_INVALID_ARG,
		              "cpd: a point set has non-finite coordinates or no extent");
		goto out;
	}
	if ((st = eigen(ctx, &e, o->beta, o->rank)) != RX_OK)
		goto out;
	e.a = rx_alloc_array((size_t)e.k * (size_t)e.k, sizeof(double));
	e.z = rx_alloc_array((size_t)e.k * 2, sizeof(double));
	e.mp = (m + 15) / 16 * 16;
	e.us = rx_alloc_array(2 * e.mp, sizeof(double));
	if (!e.a || !e.z || !e.us) {
		st = rx_error(ctx, RX_ERR_NOMEM, "cpd: out of memory");
		goto out;
	}
	/* The context's SIMD level: its kernels, or the reference loops at
	 * scalar (or when the buffers cannot be had). */
	if ((e.gk = rx_gmm_kernels(rx_ctx_simd(ctx))) != NULL) {
		const size_t m8 = (m + 7) / 8 * 8;
		e.tset = rx_alloc_array(3 * m8 + 32, sizeof(double));
		e.vp1 = rx_alloc_array(m8, sizeof(double));
		e.vpx0 = rx_alloc_array(m8, sizeof(double));
		e.vpx1 = rx_alloc_array(m8, sizeof(double));
		if (!e.tset || !e.vp1 || !e.vpx0 || !e.vpx1)
			e.gk = NULL;
		rx_gmm_table(e.tbl);
	}
	if (e.gk) {
		e.kp = ((size_t)e.k + 7) / 8 * 8;
		e.qp = rx_alloc_array(m * e.kp, sizeof(double));
		e.ap = rx_alloc_array((size_t)e.k * e.kp, sizeof(double));
		if (!e.qp || !e.ap) {
			free(e.qp);
			e.qp = NULL; /* the reference loop then */
		}
		for (size_t j = 0; e.qp && j < m; j++)
			memcpy(e.qp + j * e.kp, e.q + j * (size_t)e.k,
			       (size_t)e.k * sizeof(double));
		if (e.qp && (e.qt = rx_alloc_array((size_t)e.k * e.mp, sizeof(double))) != NULL &&
		    !(e.zs = rx_alloc_array(2 * e.kp, sizeof(double)))) {
			free(e.qt);
			e.qt = NULL; /* the reference loops then */
		}
		for (size_t r = 0; e.qt && r < (size_t)e.k; r++)
			for (size_t j = 0; j < m; j++)
				e.qt[r * e.mp + j] = e.q[j * (size_t)e.k + r];
	}
	memcpy(e.t, e.y, m * sizeof(*e.t));
	/* sigma^2 = sum |x_i - y_j|^2 / (D m n), from the moments of the sets. */
	{
		double sxx = 0, syy = 0, cx[2] = {0, 0}, cy[2] = {0, 0};
		for (size_t i = 0; i < n; i++) {
			sxx += e.x[i][0] * e.x[i][0] + e.x[i][1] * e.x[i][1];
			cx[0] += e.x[i][0];
			cx[1] += e.x[i][1];
		}
		for (size_t j = 0; j < m; j++) {
			syy += e.y[j][0] * e.y[j][0] + e.y[j][1] * e.y[j][1];
			cy[0] += e.y[j][0];
			cy[1] += e.y[j][1];
		}
		e.sigma2 =
		        ((double)m * sxx + (double)n * syy - 2 * (cx[0] * cy[0] + cx[1] * cy[1])) /
		        (D * (double)m * (double)n);
	}
	e.lambda = o->lambda;
	e.wout = o->w;
	for (int it = 0; it < o->max_iter; it++) {
		double sxx, np;
		estep(&e, &sxx, &np);
		if (!(np > 1e-9 * (double)m) || !isfinite(e.l)) {
			st = rx_error(ctx, RX_ERR_SINGULAR,
			              "cpd: no moving point near the fixed set (all outliers)");
			goto out;
		}
		e.l += o->lambda / 2 * reg;
		if (it > 0 && fabs(e.l - l_old) <= o->tol * fabs(e.l)) {
			stats->converged = 1;
			break;
		}
		l_old = e.l;
		if ((st = mstep(ctx, &e, sxx, np, &reg)) != RX_OK)
			goto out;
		stats->iterations = it + 1;
		if (e.sigma2 <= 1e-8) {
			stats->converged = 1;
			break;
		}
	}
	for (size_t j = 0; j < m; j++) {
		t[j][0] = e.t[j][0] * sx + mx[0];
		t[j][1] = e.t[j][1] * sx + mx[1];
		if (!isfinite(t[j][0]) || !isfinite(t[j][1])) {
			st = rx_error(ctx, RX_ERR_SINGULAR, "cpd: the result is not finite");
			goto out;
		}
	}
	stats->rank = e.k;
	stats->sigma2 = e.sigma2;
out:
	stats->ms = rx_now_ms() - t0;
	free(e.x);
	free(e.y);
	free(e.t);
	free(e.w);
	free(e.px);
	free(e.b);
	free(e.p1);
	free(e.kb);
	free(e.tset);
	free(e.vp1);
	free(e.vpx0);
	free(e.vpx1);
	free(e.q);
	free(e.qp);
	free(e.ap);
	free(e.lam);
	free(e.a);
	free(e.z);
	free(e.qt);
	free(e.zs);
	free(e.us);
	return st;
}
