/* The TPS solve: input checks, the scaled saddle-point system, LAPACK's
 * symmetric-indefinite factorisation and condition estimate, and the model
 * every implementation evaluates. */
#include <float.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "tps/tps_impl.h"

/* |Γ_ij − Γ_ji| ≤ SYM_REL × the larger + SYM_ABS × L. Fast marching is off by
 * a fraction of a mesh edge either way, which is a large relative error for
 * two close points; a wrongly indexed table is off by far more. */
#define SYM_REL 0.02
#define SYM_ABS 0.01

/* Γ: finite, ≥ 0, zero diagonal, symmetric within the tolerance above;
 * writes the symmetrised table (double) and its off-diagonal mean. */
static enum rx_status check_gamma(struct rx_ctx *ctx, int n, const float *g, double *sym,
                                  double *mean)
{
	double sum = 0.0;

	for (int i = 0; i < n; i++)
		for (int j = 0; j < n; j++) {
			double a = g[(size_t)i * n + j], b = g[(size_t)j * n + i];
			if (!isfinite(a) || a < 0.0)
				return rx_error(ctx, RX_ERR_INVALID_ARG,
				                "tps: Γ(%d, %d) = %g: must be finite and >= 0", i,
				                j, a);
			sym[(size_t)i * n + j] = i == j ? 0.0 : 0.5 * (a + b);
			if (i != j)
				sum += sym[(size_t)i * n + j];
		}
	*mean = sum / ((double)n * (n - 1));
	for (int i = 0; i < n; i++) {
		if (g[(size_t)i * n + i] > 1e-6 * *mean)
			return rx_error(ctx, RX_ERR_INVALID_ARG,
			                "tps: Γ(%d, %d) = %g: the diagonal must be 0", i, i,
			                (double)g[(size_t)i * n + i]);
		for (int j = i + 1; j < n; j++) {
			double a = g[(size_t)i * n + j], b = g[(size_t)j * n + i];
			if (fabs(a - b) > SYM_REL * fmax(a, b) + SYM_ABS * *mean)
				return rx_error(ctx, RX_ERR_INVALID_ARG,
				                "tps: Γ(%d, %d) = %g but Γ(%d, %d) = %g: the table "
				                "must be symmetric",
				                i, j, a, j, i, b);
		}
	}
	return RX_OK;
}

static enum rx_status check_points(struct rx_ctx *ctx, int n, const double *c_r, const double *c_f,
                                   double lambda_rel)
{
	for (int i = 0; i < n; i++) {
		if (!isfinite(c_r[3 * i]) || !isfinite(c_r[3 * i + 1]) || !isfinite(c_r[3 * i + 2]))
			return rx_error(ctx, RX_ERR_INVALID_ARG,
			                "tps: control point %d: position is not finite", i);
		if (!isfinite(c_f[2 * i]) || !isfinite(c_f[2 * i + 1]))
			return rx_error(ctx, RX_ERR_INVALID_ARG,
			                "tps: control point %d: garment pixel is not finite", i);
	}
	if (!isfinite(lambda_rel))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "tps: lambda %g: must be finite",
		                lambda_rel);
	return RX_OK;
}

/* The affine basis: centre, and the principal axes with enough spread, each
 * scaled to unit RMS (affine functions of x are the same space in any basis;
 * this one only makes P well conditioned). Returns the rank. */
static int affine_basis(int n, const double *c_r, double centre[3], double basis[3][3])
{
	double cov[9] = {0}, ev[3];
	int rank = 0;

	for (int k = 0; k < 3; k++) {
		centre[k] = 0.0;
		for (int i = 0; i < n; i++)
			centre[k] += c_r[3 * i + k] / n;
	}
	for (int i = 0; i < n; i++)
		for (int a = 0; a < 3; a++)
			for (int b = 0; b < 3; b++)
				cov[3 * a + b] += (c_r[3 * i + a] - centre[a]) *
				                  (c_r[3 * i + b] - centre[b]) / n;
	/* Eigenvalues ascending; vectors in the columns (row-major). */
	if (LAPACKE_dsyev(LAPACK_ROW_MAJOR, 'V', 'U', 3, cov, 3, ev) != 0)
		return 0;
	for (int k = 2; k >= 0; k--) {
		if (!(ev[k] > 0.0) || sqrt(ev[k]) <= RX_TPS_PLANE_TOL * sqrt(fmax(ev[2], 0.0)))
			break;
		for (int c = 0; c < 3; c++)
			basis[rank][c] = cov[3 * c + k] / sqrt(ev[k]);
		rank++;
	}
	return rank;
}

/* The eigenvalues (ascending, into ev, n − p of them) of the kernel on the
 * null space of Pᵀ, M = Q2ᵀ K Q2 (Q2 from the QR of P, n×p; k: n×n with row
 * stride ldk). A conditionally positive definite kernel (Euclidean κ) makes
 * M positive definite; a geodesic table need not (docs/tps.md). */
static enum rx_status null_space_eigs(struct rx_ctx *ctx, int n, int p, const double *k, int ldk,
                                      const double *pm, double *ev)
{
	const int q = n - p;
	double *qf = rx_alloc_array((size_t)n * n, sizeof(*qf));
	double *kq = rx_alloc_array((size_t)n * q, sizeof(*kq));
	double *mq = rx_alloc_array((size_t)q * q, sizeof(*mq));
	double tau[4];
	enum rx_status st = RX_OK;

	if (!qf || !kq || !mq) {
		st = rx_error(ctx, RX_ERR_NOMEM, "tps: out of memory");
		goto done;
	}
	memset(qf, 0, (size_t)n * n * sizeof(*qf));
	for (int i = 0; i < n; i++)
		memcpy(qf + (size_t)i * n, pm + (size_t)i * p, (size_t)p * sizeof(*qf));
	if (LAPACKE_dgeqrf(LAPACK_ROW_MAJOR, n, p, qf, n, tau) != 0 ||
	    LAPACKE_dorgqr(LAPACK_ROW_MAJOR, n, n, p, qf, n, tau) != 0) {
		st = rx_error(ctx, RX_ERR_INTERNAL, "tps: QR of the affine part failed");
		goto done;
	}
	/* Q2 transposed into kq's rows, then (K Q2)ᵀ into qf's: every
	 * dot product runs along contiguous rows. */
	for (int c = 0; c < q; c++)
		for (int j = 0; j < n; j++)
			kq[(size_t)c * n + j] = qf[(size_t)j * n + p + c];
	for (int i = 0; i < n; i++)
		for (int c = 0; c < q; c++) {
			double s = 0;
			for (int j = 0; j < n; j++)
				s += k[(size_t)i * ldk + j] * kq[(size_t)c * n + j];
			qf[(size_t)c * n + i] = s; /* Q is no longer needed: reuse as (K Q2)ᵀ */
		}
	for (int a = 0; a < q; a++)
		for (int b = a; b < q; b++) {
			double s = 0;
			for (int i = 0; i < n; i++)
				s += kq[(size_t)a * n + i] * qf[(size_t)b * n + i];
			mq[(size_t)a * q + b] = mq[(size_t)b * q + a] = s;
		}
	if (LAPACKE_dsyev(LAPACK_ROW_MAJOR, 'N', 'U', q, mq, q, ev) != 0)
		st = rx_error(ctx, RX_ERR_INTERNAL, "tps: eigenvalues of the kernel failed");
done:
	free(qf);
	free(kq);
	free(mq);
	return st;
}

/* min_i |ev_i + λ| / λ: how far K + λI stays from singular on the null
 * space, relative to the regulariser (≥ 1 for a positive definite M). */
static double margin(const double *ev, int q, double lambda)
{
	double m = INFINITY;

	for (int i = 0; i < q; i++)
		m = fmin(m, fabs(ev[i] + lambda));
	return m / lambda;
}

/* λ near lambda0 (within a factor RX_TPS_LAMBDA_SPAN either way, on a
 * log grid) whose margin is largest, lambda0 itself when its margin is
 * already ≥ RX_TPS_LAMBDA_MARGIN (always so for a positive definite M). */
static double safe_lambda(const double *ev, int q, double lambda0)
{
	double best = lambda0, best_m = margin(ev, q, lambda0);

	if (best_m >= RX_TPS_LAMBDA_MARGIN)
		return lambda0;
	for (int s = -32; s <= 32; s++) {
		double l = lambda0 * pow(RX_TPS_LAMBDA_SPAN, s / 32.0), m = margin(ev, q, l);
		if (m > best_m + 1e-12 || (fabs(m - best_m) <= 1e-12 &&
		                           fabs(log(l / lambda0)) < fabs(log(best / lambda0)))) {
			best = l;
			best_m = m;
		}
	}
	return best;
}

/* A factorised, checked solve of the (m × m) symmetric system in a, with
 * two right-hand sides in rhs (m×2, overwritten by the solution). */
static enum rx_status solve_sym(struct rx_ctx *ctx, int m, double *a, double *rhs, double *rcond)
{
	lapack_int *ipiv = rx_alloc_array((size_t)m, sizeof(*ipiv));
	enum rx_status st = RX_OK;
	double anorm;
	lapack_int info;

	*rcond = 0.0;
	if (!ipiv)
		return rx_error(ctx, RX_ERR_NOMEM, "tps: out of memory");
	anorm = LAPACKE_dlansy(LAPACK_ROW_MAJOR, '1', 'U', m, a, m);
	info = LAPACKE_dsytrf(LAPACK_ROW_MAJOR, 'U', m, a, m, ipiv);
	if (info > 0) {
		st = rx_error(ctx, RX_ERR_SINGULAR,
		              "tps: the system is exactly singular (dsytrf: D(%d,%d) = 0)",
		              (int)info, (int)info);
		goto done;
	}
	if (info < 0 || LAPACKE_dsycon(LAPACK_ROW_MAJOR, 'U', m, a, m, ipiv, anorm, rcond) != 0) {
		st = rx_error(ctx, RX_ERR_INTERNAL, "tps: dsytrf/dsycon: bad argument (%d)",
		              (int)info);
		goto done;
	}
	if (!(*rcond * RX_TPS_COND_MAX >= 1.0)) {
		st = rx_error(ctx, RX_ERR_SINGULAR,
		              "tps: the system is ill-conditioned (condition estimate %.3g > "
		              "%.3g)",
		              1.0 / *rcond, RX_TPS_COND_MAX);
		goto done;
	}
	if (LAPACKE_dsytrs(LAPACK_ROW_MAJOR, 'U', m, 2, a, m, ipiv, rhs, 2) != 0) {
		st = rx_error(ctx, RX_ERR_INTERNAL, "tps: dsytrs failed");
		goto done;
	}
	for (int i = 0; i < 2 * m; i++)
		if (!isfinite(rhs[i])) {
			st = rx_error(ctx, RX_ERR_SINGULAR,
			              "tps: the solution is not finite (condition estimate %.3g)",
			              1.0 / *rcond);
			goto done;
		}
done:
	free(ipiv);
	return st;
}

/* The largest distance between W(C_R_i) and C_F_i. */
static double fit_residual(const struct rx_tps_model *mo, int n, const double *c_r,
                           const double *c_f, const double *sym, float *gf, double *out)
{
	struct rx_tps_job job = {(size_t)n, c_r, gf, out};
	double worst = 0.0;

	for (size_t i = 0; i < (size_t)n * n; i++)
		gf[i] = (float)sym[i];
	rx_tps_eval_ref(mo, &job);
	for (int i = 0; i < n; i++)
		worst = fmax(worst,
		             hypot(out[2 * i] - c_f[2 * i], out[2 * i + 1] - c_f[2 * i + 1]));
	return worst;
}

enum rx_status rx_tps_solve_model(struct rx_tps *t, int n, const double *c_r, const double *c_f,
                                  const float *gamma_nn, double lambda_rel,
                                  struct rx_tps_info *info)
{
	struct rx_ctx *ctx = t->ctx;
	struct rx_tps_model *mo = &t->m;
	double *sym = NULL, *a = NULL, *rhs = NULL, *w = NULL, *tmp = NULL, *pm = NULL, *ev = NULL;
	double lambda_abs, eig_min = NAN;
	double basis[3][3], kmean = 0.0, len = 0.0, rcond = 0.0, t0 = rx_now_ms();
	float *gf = NULL;
	enum rx_status st;
	int rank, m;

	mo->n = 0;
	if ((st = check_points(ctx, n, c_r, c_f, lambda_rel)) != RX_OK)
		return st;
	sym = rx_alloc_array((size_t)n * n, sizeof(*sym));
	if (!sym)
		return rx_error(ctx, RX_ERR_NOMEM, "tps: out of memory");
	if ((st = check_gamma(ctx, n, gamma_nn, sym, &len)) != RX_OK)
		goto done;
	if (!(len > 0.0)) {
		st = rx_error(ctx, RX_ERR_SINGULAR, "tps: all %d control points coincide", n);
		goto done;
	}
	for (int i = 0; i < n; i++)
		for (int j = i + 1; j < n; j++)
			if (sym[(size_t)i * n + j] <= 1e-9 * len) {
				st = rx_error(ctx, RX_ERR_SINGULAR,
				              "tps: control points %d and %d are at distance 0", i,
				              j);
				goto done;
			}
	rank = affine_basis(n, c_r, mo->centre, basis);
	if (rank < 2) {
		st = rx_error(ctx, RX_ERR_SINGULAR,
		              "tps: the %d control points are collinear (affine rank %d): the "
		              "mapping is undetermined",
		              n, rank);
		goto done;
	}
	m = n + 1 + rank;
	a = rx_alloc_array((size_t)m * m, sizeof(*a));
	rhs = rx_alloc_array((size_t)m * 2, sizeof(*rhs));
	w = rx_alloc_array((size_t)n * 2, sizeof(*w));
	tmp = rx_alloc_array((size_t)n * 2, sizeof(*tmp));
	gf = rx_alloc_array((size_t)n * n, sizeof(*gf));
	pm = rx_alloc_array((size_t)n * (1 + rank), sizeof(*pm));
	ev = rx_alloc_array((size_t)n, sizeof(*ev));
	if (!a || !rhs || !w || !tmp || !gf || !pm || !ev) {
		st = rx_error(ctx, RX_ERR_NOMEM, "tps: out of memory");
		goto done;
	}
	for (int i = 0; i < n; i++)
		for (int j = 0; j < n; j++) {
			double k = rx_tps_kappa(sym[(size_t)i * n + j] / len);
			a[(size_t)i * m + j] = k;
			if (i != j)
				kmean += fabs(k);
		}
	kmean /= (double)n * (n - 1);
	for (int i = 0; i < n; i++) {
		pm[(size_t)i * (1 + rank)] = 1.0;
		for (int k = 0; k < rank; k++) {
			double q = 0.0;
			for (int c = 0; c < 3; c++)
				q += basis[k][c] * (c_r[3 * i + c] - mo->centre[c]);
			pm[(size_t)i * (1 + rank) + 1 + k] = q;
		}
	}
	/* Smoothing on an indefinite kernel: K + λI is singular where λ meets
	 * minus a negative eigenvalue, so λ is moved (within a factor 2) off
	 * those crossings; docs/tps.md, "Indefinite kernels". */
	lambda_abs = lambda_rel * kmean;
	if (lambda_rel > 0) {
		if ((st = null_space_eigs(ctx, n, 1 + rank, a, m, pm, ev)) != RX_OK)
			goto done;
		eig_min = ev[0];
		lambda_abs = safe_lambda(ev, n - 1 - rank, lambda_abs);
	}
	for (int i = 0; i < n; i++) {
		a[(size_t)i * m + i] += lambda_abs;
		a[(size_t)i * m + n] = a[(size_t)n * m + i] = 1.0;
		for (int k = 0; k < rank; k++)
			a[(size_t)i * m + n + 1 + k] = a[(size_t)(n + 1 + k) * m + i] =
			        pm[(size_t)i * (1 + rank) + 1 + k];
		rhs[2 * i] = c_f[2 * i];
		rhs[2 * i + 1] = c_f[2 * i + 1];
	}
	if ((st = solve_sym(ctx, m, a, rhs, &rcond)) != RX_OK)
		goto done;
	memcpy(w, rhs, (size_t)n * 2 * sizeof(*w));
	free(mo->w);
	mo->w = w;
	w = NULL;
	mo->inv_l = 1.0 / len;
	for (int d = 0; d < 2; d++) {
		mo->a0[d] = rhs[2 * n + d];
		for (int c = 0; c < 3; c++) {
			mo->a[d][c] = 0.0;
			for (int k = 0; k < rank; k++)
				mo->a[d][c] += rhs[2 * (n + 1 + k) + d] * basis[k][c];
		}
	}
	mo->n = n;
	if (info) {
		memset(info, 0, sizeof(*info));
		info->n = n;
		info->affine_rank = rank;
		info->length_unit = len;
		info->kernel_mean = kmean;
		info->lambda_abs = lambda_abs;
		info->eig_min = eig_min;
		info->rcond = rcond;
		info->cond = 1.0 / rcond;
		info->fit_max_px = fit_residual(mo, n, c_r, c_f, sym, gf, tmp);
		info->solve_ms = rx_now_ms() - t0;
	}
done:
	free(sym);
	free(a);
	free(rhs);
	free(w);
	free(tmp);
	free(gf);
	free(pm);
	free(ev);
	return st;
}
