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

static enum rx_status check_points(struct rx_ctx *ctx, int n, const double *c_r, double lambda_rel)
{
	for (int i = 0; i < n; i++)
		if (!isfinite(c_r[3 * i]) || !isfinite(c_r[3 * i + 1]) || !isfinite(c_r[3 * i + 2]))
			return rx_error(ctx, RX_ERR_INVALID_ARG,
			                "tps: control point %d: position is not finite", i);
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

/* The scene's half of a solve (tps.h): the symmetric system factorised,
 * with what the garment's half and the report need. */
struct rx_tps_system {
	int n, rank, m;
	double *c_r; /* n×3 */
	float *gf;   /* n×n: the symmetrised table as float (the fit residual's) */
	double *a;   /* m×m, dsytrf's factors */
	lapack_int *ipiv;
	double len, kmean, lambda_abs, eig_min, rcond, ms;
	double centre[3], basis[3][3];
};

/* The (m × m) symmetric system a factorised in place and checked. */
static enum rx_status factor_sym(struct rx_ctx *ctx, int m, double *a, lapack_int *ipiv,
                                 double *rcond)
{
	double anorm;
	lapack_int info;

	*rcond = 0.0;
	anorm = LAPACKE_dlansy(LAPACK_ROW_MAJOR, '1', 'U', m, a, m);
	info = LAPACKE_dsytrf(LAPACK_ROW_MAJOR, 'U', m, a, m, ipiv);
	if (info > 0)
		return rx_error(ctx, RX_ERR_SINGULAR,
		                "tps: the system is exactly singular (dsytrf: D(%d,%d) = 0)",
		                (int)info, (int)info);
	if (info < 0 || LAPACKE_dsycon(LAPACK_ROW_MAJOR, 'U', m, a, m, ipiv, anorm, rcond) != 0)
		return rx_error(ctx, RX_ERR_INTERNAL, "tps: dsytrf/dsycon: bad argument (%d)",
		                (int)info);
	if (!(*rcond * RX_TPS_COND_MAX >= 1.0))
		return rx_error(ctx, RX_ERR_SINGULAR,
		                "tps: the system is ill-conditioned (condition estimate %.3g > "
		                "%.3g)",
		                1.0 / *rcond, RX_TPS_COND_MAX);
	return RX_OK;
}

/* The largest distance between W(C_R_i) and C_F_i. */
static double fit_residual(const struct rx_tps_model *mo, const struct rx_tps_system *s,
                           const double *c_f, double *out)
{
	struct rx_tps_job job = {(size_t)s->n, s->c_r, s->gf, out};
	double worst = 0.0;

	rx_tps_eval_ref(mo, &job);
	for (int i = 0; i < s->n; i++)
		worst = fmax(worst,
		             hypot(out[2 * i] - c_f[2 * i], out[2 * i + 1] - c_f[2 * i + 1]));
	return worst;
}

void rx_tps_system_destroy(struct rx_tps_system *s)
{
	if (!s)
		return;
	free(s->c_r);
	free(s->gf);
	free(s->a);
	free(s->ipiv);
	free(s);
}

int rx_tps_system_points(const struct rx_tps_system *s)
{
	return s ? s->n : 0;
}

enum rx_status rx_tps_system_create(struct rx_ctx *ctx, int n, const double *c_r,
                                    const float *gamma_nn, double lambda_rel,
                                    struct rx_tps_system **out)
{
	struct rx_tps_system *s = NULL;
	double *sym = NULL, *pm = NULL, *ev = NULL;
	double t0 = rx_now_ms();
	enum rx_status st;
	int m;

	if (!out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "tps system: NULL argument");
	*out = NULL;
	if (!c_r || !gamma_nn)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "tps solve: NULL argument");
	if (n < RX_TPS_MIN_POINTS)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "tps solve: %d control points: at least %d are needed", n,
		                RX_TPS_MIN_POINTS);
	if (n > RX_TPS_MAX_POINTS)
		return rx_error(ctx, RX_ERR_LIMIT, "tps solve: %d control points: at most %d", n,
		                RX_TPS_MAX_POINTS);
	if ((st = check_points(ctx, n, c_r, lambda_rel)) != RX_OK)
		return st;
	s = rx_alloc_array(1, sizeof(*s));
	sym = rx_alloc_array((size_t)n * n, sizeof(*sym));
	if (!s || !sym) {
		st = rx_error(ctx, RX_ERR_NOMEM, "tps: out of memory");
		goto done;
	}
	s->n = n;
	if ((st = check_gamma(ctx, n, gamma_nn, sym, &s->len)) != RX_OK)
		goto done;
	if (!(s->len > 0.0)) {
		st = rx_error(ctx, RX_ERR_SINGULAR, "tps: all %d control points coincide", n);
		goto done;
	}
	for (int i = 0; i < n; i++)
		for (int j = i + 1; j < n; j++)
			if (sym[(size_t)i * n + j] <= 1e-9 * s->len) {
				st = rx_error(ctx, RX_ERR_SINGULAR,
				              "tps: control points %d and %d are at distance 0", i,
				              j);
				goto done;
			}
	s->rank = affine_basis(n, c_r, s->centre, s->basis);
	if (s->rank < 2) {
		st = rx_error(ctx, RX_ERR_SINGULAR,
		              "tps: the %d control points are collinear (affine rank %d): the "
		              "mapping is undetermined",
		              n, s->rank);
		goto done;
	}
	m = s->m = n + 1 + s->rank;
	s->a = rx_alloc_array((size_t)m * m, sizeof(*s->a));
	s->ipiv = rx_alloc_array((size_t)m, sizeof(*s->ipiv));
	s->c_r = rx_alloc_array((size_t)n * 3, sizeof(*s->c_r));
	s->gf = rx_alloc_array((size_t)n * n, sizeof(*s->gf));
	pm = rx_alloc_array((size_t)n * (1 + s->rank), sizeof(*pm));
	ev = rx_alloc_array((size_t)n, sizeof(*ev));
	if (!s->a || !s->ipiv || !s->c_r || !s->gf || !pm || !ev) {
		st = rx_error(ctx, RX_ERR_NOMEM, "tps: out of memory");
		goto done;
	}
	memcpy(s->c_r, c_r, (size_t)n * 3 * sizeof(*c_r));
	for (size_t i = 0; i < (size_t)n * n; i++)
		s->gf[i] = (float)sym[i];
	for (int i = 0; i < n; i++)
		for (int j = 0; j < n; j++) {
			double k = rx_tps_kappa(sym[(size_t)i * n + j] / s->len);
			s->a[(size_t)i * m + j] = k;
			if (i != j)
				s->kmean += fabs(k);
		}
	s->kmean /= (double)n * (n - 1);
	for (int i = 0; i < n; i++) {
		pm[(size_t)i * (1 + s->rank)] = 1.0;
		for (int k = 0; k < s->rank; k++) {
			double q = 0.0;
			for (int c = 0; c < 3; c++)
				q += s->basis[k][c] * (c_r[3 * i + c] - s->centre[c]);
			pm[(size_t)i * (1 + s->rank) + 1 + k] = q;
		}
	}
	/* Smoothing on an indefinite kernel: K + λI is singular where λ meets
	 * minus a negative eigenvalue, so λ is moved (within a factor 2) off
	 * those crossings; docs/tps.md, "Indefinite kernels". */
	s->lambda_abs = lambda_rel * s->kmean;
	s->eig_min = NAN;
	if (lambda_rel > 0) {
		if ((st = null_space_eigs(ctx, n, 1 + s->rank, s->a, m, pm, ev)) != RX_OK)
			goto done;
		s->eig_min = ev[0];
		s->lambda_abs = safe_lambda(ev, n - 1 - s->rank, s->lambda_abs);
	}
	for (int i = 0; i < n; i++) {
		s->a[(size_t)i * m + i] += s->lambda_abs;
		s->a[(size_t)i * m + n] = s->a[(size_t)n * m + i] = 1.0;
		for (int k = 0; k < s->rank; k++)
			s->a[(size_t)i * m + n + 1 + k] = s->a[(size_t)(n + 1 + k) * m + i] =
			        pm[(size_t)i * (1 + s->rank) + 1 + k];
	}
	if ((st = factor_sym(ctx, m, s->a, s->ipiv, &s->rcond)) != RX_OK)
		goto done;
	s->ms = rx_now_ms() - t0;
	*out = s;
	s = NULL;
done:
	rx_tps_system_destroy(s);
	free(sym);
	free(pm);
	free(ev);
	return st;
}

enum rx_status rx_tps_solve_model(struct rx_tps *t, const struct rx_tps_system *s,
                                  const double *c_f, struct rx_tps_info *info)
{
	struct rx_ctx *ctx = t->ctx;
	struct rx_tps_model *mo = &t->m;
	const int n = s->n, m = s->m;
	double *rhs = NULL, *w = NULL, *tmp = NULL, t0 = rx_now_ms();
	enum rx_status st = RX_OK;

	mo->n = 0;
	for (int i = 0; i < n; i++)
		if (!isfinite(c_f[2 * i]) || !isfinite(c_f[2 * i + 1]))
			return rx_error(ctx, RX_ERR_INVALID_ARG,
			                "tps: control point %d: garment pixel is not finite", i);
	rhs = rx_alloc_array((size_t)m * 2, sizeof(*rhs));
	w = rx_alloc_array((size_t)n * 2, sizeof(*w));
	tmp = rx_alloc_array((size_t)n * 2, sizeof(*tmp));
	if (!rhs || !w || !tmp) {
		st = rx_error(ctx, RX_ERR_NOMEM, "tps: out of memory");
		goto done;
	}
	memcpy(rhs, c_f, (size_t)n * 2 * sizeof(*rhs));
	/* The factors are only read: solves on several threads share them. */
	if (LAPACKE_dsytrs(LAPACK_ROW_MAJOR, 'U', m, 2, s->a, m, s->ipiv, rhs, 2) != 0) {
		st = rx_error(ctx, RX_ERR_INTERNAL, "tps: dsytrs failed");
		goto done;
	}
	for (int i = 0; i < 2 * m; i++)
		if (!isfinite(rhs[i])) {
			st = rx_error(ctx, RX_ERR_SINGULAR,
			              "tps: the solution is not finite (condition estimate %.3g)",
			              1.0 / s->rcond);
			goto done;
		}
	memcpy(w, rhs, (size_t)n * 2 * sizeof(*w));
	free(mo->w);
	mo->w = w;
	w = NULL;
	mo->inv_l = 1.0 / s->len;
	memcpy(mo->centre, s->centre, sizeof(mo->centre));
	for (int d = 0; d < 2; d++) {
		mo->a0[d] = rhs[2 * n + d];
		for (int c = 0; c < 3; c++) {
			mo->a[d][c] = 0.0;
			for (int k = 0; k < s->rank; k++)
				mo->a[d][c] += rhs[2 * (n + 1 + k) + d] * s->basis[k][c];
		}
	}
	mo->n = n;
	if (info) {
		memset(info, 0, sizeof(*info));
		info->n = n;
		info->affine_rank = s->rank;
		info->length_unit = s->len;
		info->kernel_mean = s->kmean;
		info->lambda_abs = s->lambda_abs;
		info->eig_min = s->eig_min;
		info->rcond = s->rcond;
		info->cond = 1.0 / s->rcond;
		info->fit_max_px = fit_residual(mo, s, c_f, tmp);
		info->solve_ms = rx_now_ms() - t0;
	}
done:
	free(rhs);
	free(w);
	free(tmp);
	return st;
}
