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

#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
/* K v four columns of K at a time (AVX2 + FMA): the two products were a
 * quarter of an evaluation once the Gaussian sums were vectorised. Lanes hold
 * partial sums over k ≡ lane (mod 4), added in a fixed order: the result
 * depends on the data only. */
__attribute__((target("avx2,fma"))) static void kmul_avx2(const double *kmat, size_t m, size_t lo,
                                                          size_t hi, const double *vx,
                                                          const double *vy, double *ox, double *oy)
{
	for (size_t i = lo; i < hi; i++) {
		const double *row = kmat + i * m;
		__m256d ax = _mm256_setzero_pd(), ay = ax;
		double lx[4], ly[4], x, y;
		size_t k = 0;
		for (; k + 4 <= m; k += 4) {
			__m256d kr = _mm256_loadu_pd(row + k);
			ax = _mm256_fmadd_pd(kr, _mm256_loadu_pd(vx + k), ax);
			ay = _mm256_fmadd_pd(kr, _mm256_loadu_pd(vy + k), ay);
		}
		_mm256_storeu_pd(lx, ax);
		_mm256_storeu_pd(ly, ay);
		x = (lx[0] + lx[1]) + (lx[2] + lx[3]);
		y = (ly[0] + ly[1]) + (ly[2] + ly[3]);
		for (; k < m; k++) {
			x += row[k] * vx[k];
			y += row[k] * vy[k];
		}
		ox[i] = x;
		oy[i] = y;
	}
}
/* The same eight columns at a time (AVX-512F), four rows per pass: each
 * chunk of v is loaded once for four rows, and eight independent
 * accumulators hide the FMA latency (one row alone was latency-bound).
 * Every row still sums over k ≡ lane (mod 8) in order, then the lanes in a
 * fixed order: the same bits as one row at a time. */
__attribute__((target("avx512f"))) static double hsum8(__m512d v)
{
	double l[8];

	_mm512_storeu_pd(l, v);
	return ((l[0] + l[1]) + (l[2] + l[3])) + ((l[4] + l[5]) + (l[6] + l[7]));
}

__attribute__((target("avx512f"))) static void kmul_avx512(const double *kmat, size_t m, size_t lo,
                                                           size_t hi, const double *vx,
                                                           const double *vy, double *ox, double *oy)
{
	const size_t m8 = m / 8 * 8;
	size_t i = lo;

	for (; i + 4 <= hi; i += 4) {
		const double *r0 = kmat + i * m, *r1 = r0 + m, *r2 = r1 + m, *r3 = r2 + m;
		__m512d x0 = _mm512_setzero_pd(), x1 = x0, x2 = x0, x3 = x0;
		__m512d y0 = x0, y1 = x0, y2 = x0, y3 = x0;
		for (size_t k = 0; k < m8; k += 8) {
			__m512d a = _mm512_loadu_pd(vx + k), b = _mm512_loadu_pd(vy + k), kr;
			kr = _mm512_loadu_pd(r0 + k);
			x0 = _mm512_fmadd_pd(kr, a, x0);
			y0 = _mm512_fmadd_pd(kr, b, y0);
			kr = _mm512_loadu_pd(r1 + k);
			x1 = _mm512_fmadd_pd(kr, a, x1);
			y1 = _mm512_fmadd_pd(kr, b, y1);
			kr = _mm512_loadu_pd(r2 + k);
			x2 = _mm512_fmadd_pd(kr, a, x2);
			y2 = _mm512_fmadd_pd(kr, b, y2);
			kr = _mm512_loadu_pd(r3 + k);
			x3 = _mm512_fmadd_pd(kr, a, x3);
			y3 = _mm512_fmadd_pd(kr, b, y3);
		}
		ox[i] = hsum8(x0), ox[i + 1] = hsum8(x1), ox[i + 2] = hsum8(x2),
		ox[i + 3] = hsum8(x3);
		oy[i] = hsum8(y0), oy[i + 1] = hsum8(y1), oy[i + 2] = hsum8(y2),
		oy[i + 3] = hsum8(y3);
		for (size_t k = m8; k < m; k++)
			for (int q = 0; q < 4; q++) {
				ox[i + (size_t)q] += r0[(size_t)q * m + k] * vx[k];
				oy[i + (size_t)q] += r0[(size_t)q * m + k] * vy[k];
			}
	}
	for (; i < hi; i++) {
		const double *row = kmat + i * m;
		__m512d ax = _mm512_setzero_pd(), ay = ax;
		double x, y;
		for (size_t k = 0; k < m8; k += 8) {
			__m512d kr = _mm512_loadu_pd(row + k);
			ax = _mm512_fmadd_pd(kr, _mm512_loadu_pd(vx + k), ax);
			ay = _mm512_fmadd_pd(kr, _mm512_loadu_pd(vy + k), ay);
		}
		x = hsum8(ax);
		y = hsum8(ay);
		for (size_t k = m8; k < m; k++) {
			x += row[k] * vx[k];
			y += row[k] * vy[k];
		}
		ox[i] = x;
		oy[i] = y;
	}
}
#define RX_KMUL_X86 1
#else
#define RX_KMUL_X86 0
#endif

void rx_register_kmul_rows(const struct rx_register *r, size_t lo, size_t hi, const double *vx,
                           const double *vy, double *ox, double *oy)
{
	const size_t m = r->m;

#if RX_KMUL_X86
	/* The CPU's answer never changes; a race between threads on the first
	 * call writes the same value. */
	static _Atomic int have = -1;
	if (have < 0)
		have = !__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma") ? 0
		       : __builtin_cpu_supports("avx512f")                               ? 2
		                                                                         : 1;
	if (have == 2) {
		kmul_avx512(r->kmat, m, lo, hi, vx, vy, ox, oy);
		return;
	}
	if (have == 1) {
		kmul_avx2(r->kmat, m, lo, hi, vx, vy, ox, oy);
		return;
	}
#endif
	for (size_t i = lo; i < hi; i++) {
		const double *row = r->kmat + i * m;
		double x = 0, y = 0;
		for (size_t k = 0; k < m; k++) {
			x += row[k] * vx[k];
			y += row[k] * vy[k];
		}
		ox[i] = x;
		oy[i] = y;
	}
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
