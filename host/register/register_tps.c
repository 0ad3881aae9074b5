/* The TPS parametrisation: the side conditions' null space by QR of [1 c]
 * (LAPACKE), applied as its three Householder reflectors, and the bending
 * kernel K. Built once per prepare: it depends only on the model, not on
 * sigma or lambda.
 *
 * With w = Q2 t the warped control points are T = [1 c] A + K w, the
 * bending energy is tᵀ Q2ᵀ K Q2 t = wᵀ K w, and the gradient over t is
 * Q2ᵀ K (dT + 2λ w). So one evaluation needs two products with K and four
 * O(m) reflector passes; no m × m basis is formed. */
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "register/register_impl.h"

double rx_register_tps_u(double r2)
{
	/* r² log r = ½ r² log r²; the limit at 0 is 0. */
	return r2 > 0 ? 0.5 * r2 * log(r2) : 0.0;
}

enum rx_status rx_register_build_basis(struct rx_register *r)
{
	const size_t m = r->m;
	const lapack_int lm = (lapack_int)m;
	lapack_int info;
	double rmax = 0;

	for (size_t i = 0; i < m; i++) {
		r->qr[i] = 1.0;
		r->qr[m + i] = r->ctrl[2 * i];
		r->qr[2 * m + i] = r->ctrl[2 * i + 1];
	}
	info = LAPACKE_dgeqrf(LAPACK_COL_MAJOR, lm, 3, r->qr, lm, r->tau);
	if (info != 0)
		return rx_error(r->ctx, RX_ERR_INTERNAL, "register: dgeqrf: info %d", (int)info);
	/* [1 c] must have rank 3, or the affine part is not determined: points on
	 * one line. R's diagonal says so; compare with its largest entry. */
	for (int k = 0; k < 3; k++)
		rmax = fmax(rmax, fabs(r->qr[(size_t)k * m + (size_t)k]));
	for (int k = 0; k < 3; k++)
		if (!(fabs(r->qr[(size_t)k * m + (size_t)k]) > 1e-9 * rmax))
			return rx_error(r->ctx, RX_ERR_SINGULAR,
			                "register: the model points lie on one line");
	/* K is symmetric, and (a − b)² = (b − a)² exactly: half the logs. */
	for (size_t i = 0; i < m; i++) {
		r->kmat[i * m + i] = 0.0;
		for (size_t j = i + 1; j < m; j++) {
			double dx = r->ctrl[2 * i] - r->ctrl[2 * j];
			double dy = r->ctrl[2 * i + 1] - r->ctrl[2 * j + 1];
			r->kmat[i * m + j] = r->kmat[j * m + i] =
			        rx_register_tps_u(dx * dx + dy * dy);
		}
	}
	return RX_OK;
}

/* x (m values) ← H_k x for reflector k: H = I − τ v vᵀ, v = (0.., 1, qr below). */
static void reflect(const struct rx_register *r, int k, double *x)
{
	const size_t m = r->m, kk = (size_t)k;
	const double *v = r->qr + kk * m;
	double d = x[kk];

	for (size_t i = kk + 1; i < m; i++)
		d += v[i] * x[i];
	d *= r->tau[k];
	x[kk] -= d;
	for (size_t i = kk + 1; i < m; i++)
		x[i] -= d * v[i];
}

void rx_register_apply_q(const struct rx_register *r, int transpose, double *x)
{
	/* Q = H0 H1 H2, Qᵀ = H2 H1 H0 (each H is symmetric). */
	for (int s = 0; s < 3; s++)
		reflect(r, transpose ? s : 2 - s, x);
}

void rx_register_kmul_plain(const double *kmat, size_t m, size_t lo, size_t hi, const double *vx,
                            const double *vy, double *ox, double *oy)
{
	for (size_t i = lo; i < hi; i++) {
		const double *row = kmat + i * m;
		double x = 0, y = 0;
		for (size_t k = 0; k < m; k++) {
			x += row[k] * vx[k];
			y += row[k] * vy[k];
		}
		ox[i] = x;
		oy[i] = y;
	}
}

void rx_register_kmul_rows(const struct rx_register *r, size_t lo, size_t hi, const double *vx,
                           const double *vy, double *ox, double *oy)
{
	const size_t m = r->m;
	/* At a vector level the kernels of register_simd.c (the two products
	 * were a quarter of an evaluation once the sums were vectorised); the
	 * plain loop is their reference. */
	const struct rx_gmm_kernels *k = rx_gmm_kernels(rx_ctx_simd(r->ctx));

	if (k)
		k->kmul(r->kmat, m, lo, hi, vx, vy, ox, oy);
	else
		rx_register_kmul_plain(r->kmat, m, lo, hi, vx, vy, ox, oy);
}

void rx_register_kmul(const struct rx_register *r, const double *vx, const double *vy, double *ox,
                      double *oy)
{
	rx_register_kmul_rows(r, 0, r->m, vx, vy, ox, oy);
}

enum rx_status rx_register_make_w(struct rx_register *r, const double *param)
{
	const size_t m = r->m;

	/* w = Q [0; t], one coordinate column at a time. */
	for (int a = 0; a < 2; a++) {
		double *col = r->wq + (size_t)a * m;
		col[0] = col[1] = col[2] = 0;
		for (size_t i = 3; i < m; i++)
			col[i] = param[2 * i + (size_t)a];
		rx_register_apply_q(r, 0, col);
	}
	for (size_t i = 0; i < m; i++) {
		r->w[2 * i] = r->wq[i];
		r->w[2 * i + 1] = r->wq[m + i];
	}
	return RX_OK;
}
