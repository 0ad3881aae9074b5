/* The TPS parametrisation: the null-space basis of the side conditions by QR
 * (LAPACKE), the bending kernel, and the basis that maps parameters to the
 * warped control points. Built once per prepare: it depends only on the
 * model, not on sigma or lambda. */
#include <float.h>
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
	double *kq = NULL; /* m × m column-major: K, then K Q, then Qᵀ K Q */
	enum rx_status st = RX_OK;
	lapack_int info;
	double rmax = 0;

	kq = rx_alloc_array(m * m, sizeof(*kq));
	if (!kq) {
		st = rx_error(r->ctx, RX_ERR_NOMEM, "register: %zu points: out of memory", m);
		goto done;
	}
	for (size_t i = 0; i < m; i++) {
		r->qr[i] = 1.0;
		r->qr[m + i] = r->ctrl[2 * i];
		r->qr[2 * m + i] = r->ctrl[2 * i + 1];
	}
	info = LAPACKE_dgeqrf(LAPACK_COL_MAJOR, lm, 3, r->qr, lm, r->tau);
	if (info != 0) {
		st = rx_error(r->ctx, RX_ERR_INTERNAL, "register: dgeqrf: info %d", (int)info);
		goto done;
	}
	/* [1 c] must have rank 3, or the affine part is not determined: points on
	 * one line. R's diagonal says so; compare with its largest entry. */
	for (int k = 0; k < 3; k++)
		rmax = fmax(rmax, fabs(r->qr[(size_t)k * m + (size_t)k]));
	for (int k = 0; k < 3; k++)
		if (!(fabs(r->qr[(size_t)k * m + (size_t)k]) > 1e-9 * rmax)) {
			st = rx_error(r->ctx, RX_ERR_SINGULAR,
			              "register: the model points lie on one line");
			goto done;
		}
	for (size_t j = 0; j < m; j++)
		for (size_t i = 0; i < m; i++) {
			double dx = r->ctrl[2 * i] - r->ctrl[2 * j];
			double dy = r->ctrl[2 * i + 1] - r->ctrl[2 * j + 1];
			kq[j * m + i] = rx_register_tps_u(dx * dx + dy * dy);
		}
	/* K Q: columns 3.. are K Q2, the non-affine part of the basis. */
	info = LAPACKE_dormqr(LAPACK_COL_MAJOR, 'R', 'N', lm, lm, 3, r->qr, lm, r->tau, kq, lm);
	if (info != 0) {
		st = rx_error(r->ctx, RX_ERR_INTERNAL, "register: dormqr: info %d", (int)info);
		goto done;
	}
	for (size_t i = 0; i < m; i++) {
		double *row = r->basis + i * m;
		row[0] = 1.0;
		row[1] = r->ctrl[2 * i];
		row[2] = r->ctrl[2 * i + 1];
		for (size_t c = 3; c < m; c++)
			row[c] = kq[c * m + i];
	}
	/* Qᵀ (K Q): its trailing block is Q2ᵀ K Q2, the bending energy's matrix. */
	info = LAPACKE_dormqr(LAPACK_COL_MAJOR, 'L', 'T', lm, lm, 3, r->qr, lm, r->tau, kq, lm);
	if (info != 0) {
		st = rx_error(r->ctx, RX_ERR_INTERNAL, "register: dormqr: info %d", (int)info);
		goto done;
	}
	for (size_t i = 3; i < m; i++)
		for (size_t c = 3; c < m; c++) {
			/* Symmetrise: the two products round differently. */
			double a = kq[c * m + i], b = kq[i * m + c];
			r->kernel[(i - 3) * (m - 3) + (c - 3)] = 0.5 * (a + b);
		}
done:
	free(kq);
	return st;
}

enum rx_status rx_register_make_w(struct rx_register *r, const double *param)
{
	const size_t m = r->m;
	const lapack_int lm = (lapack_int)m;
	lapack_int info;
	double *cm = NULL; /* m × 2 column-major: [0; t], then Q [0; t] = Q2 t */
	enum rx_status st = RX_OK;

	cm = rx_alloc_array(2 * m, sizeof(*cm));
	if (!cm) {
		st = rx_error(r->ctx, RX_ERR_NOMEM, "register: out of memory");
		goto done;
	}
	for (size_t i = 3; i < m; i++) {
		cm[i] = param[2 * i];
		cm[m + i] = param[2 * i + 1];
	}
	info = LAPACKE_dormqr(LAPACK_COL_MAJOR, 'L', 'N', lm, 2, 3, r->qr, lm, r->tau, cm, lm);
	if (info != 0) {
		st = rx_error(r->ctx, RX_ERR_INTERNAL, "register: dormqr: info %d", (int)info);
		goto done;
	}
	for (size_t i = 0; i < m; i++) {
		r->w[2 * i] = cm[i];
		r->w[2 * i + 1] = cm[m + i];
	}
done:
	free(cm);
	return st;
}
