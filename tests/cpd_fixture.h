/* CPD's M-step kernels (cpd.c: the gram matrix, Q^T B and Q z) on a fixed
 * Q (m x k, padded to kp columns and, transposed, to mp rows), P1, B and
 * z; the reference is the loops of cpd.c's scalar path. For test 013's row
 * cpd-mstep and tests/arm's NEON run. */
#ifndef RX_TESTS_CPD_FIXTURE_H
#define RX_TESTS_CPD_FIXTURE_H

#include <math.h>
#include <string.h>

#include "register/register_impl.h"

#define BC_M  397 /* not a multiple of any vector width */
#define BC_K  60
#define BC_KP 64
#define BC_MP 400
#define BC_N  (BC_K * (BC_K + 1) / 2 + 2 * BC_K + 2 * BC_M) /* values out */

struct bc_state {
	double q[BC_M * BC_KP], qt[BC_K * BC_MP], p1[BC_M], b[BC_M][2], z[2 * BC_K];
};

static void bc_fill(struct bc_state *s)
{
	memset(s, 0, sizeof(*s));
	for (size_t j = 0; j < BC_M; j++) {
		for (size_t r = 0; r < BC_K; r++) {
			s->q[j * BC_KP + r] = sin(0.37 * (double)(j * BC_K + r)) / (1 + 0.01 * r);
			s->qt[r * BC_MP + j] = s->q[j * BC_KP + r];
		}
		s->p1[j] = 0.5 + 0.4 * cos(0.11 * (double)j);
		s->b[j][0] = sin(0.9 * (double)j) - 0.1;
		s->b[j][1] = cos(1.3 * (double)j) + 0.2;
	}
	for (size_t r = 0; r < 2 * BC_K; r++)
		s->z[r] = cos(0.7 * (double)r) * 3;
}

/* Into v (BC_N): the gram's upper triangle, Q^T B (2 k), Q z (2 m), by
 * k's kernels or (k NULL) the reference loops. */
static void bc_compute(const struct rx_gmm_kernels *k, const struct bc_state *s, double *v)
{
	static double ap[BC_K * BC_KP], z0[BC_KP], z1[BC_KP], u0[BC_MP], u1[BC_MP];

	memset(ap, 0, sizeof(ap));
	memset(z0, 0, sizeof(z0));
	memset(z1, 0, sizeof(z1));
	if (k) {
		k->cpd_gram(s->q, s->p1, BC_M, BC_K, BC_KP, ap);
		k->cpd_qt(s->q, BC_M, BC_KP, (const double(*)[2])s->b, z0, z1);
		k->cpd_q(s->qt, BC_MP, BC_K, s->z, u0, u1);
	} else {
		for (size_t j = 0; j < BC_M; j++) {
			const double *qj = s->q + j * BC_KP;
			for (size_t r = 0; r < BC_K; r++) {
				double pq = s->p1[j] * qj[r];
				for (size_t c = r; c < BC_K; c++)
					ap[r * BC_KP + c] += pq * qj[c];
				z0[r] += qj[r] * s->b[j][0];
				z1[r] += qj[r] * s->b[j][1];
			}
		}
		for (size_t j = 0; j < BC_M; j++) {
			double a = 0, c = 0;
			for (size_t r = 0; r < BC_K; r++) {
				a += s->q[j * BC_KP + r] * s->z[2 * r];
				c += s->q[j * BC_KP + r] * s->z[2 * r + 1];
			}
			u0[j] = a;
			u1[j] = c;
		}
	}
	for (size_t r = 0; r < BC_K; r++)
		for (size_t c = r; c < BC_K; c++)
			*v++ = ap[r * BC_KP + c];
	memcpy(v, z0, BC_K * sizeof(double));
	memcpy(v + BC_K, z1, BC_K * sizeof(double));
	memcpy(v + 2 * BC_K, u0, BC_M * sizeof(double));
	memcpy(v + 2 * BC_K + BC_M, u1, BC_M * sizeof(double));
}

/* The values of a and b whose bits differ (the kernels must give the
 * reference's: every product and sum in its order, none fused). */
static size_t bc_differ(const double *a, const double *b, size_t n)
{
	size_t d = 0;

	for (size_t i = 0; i < n; i++)
		d += memcmp(&a[i], &b[i], sizeof(double)) != 0;
	return d;
}

#endif
