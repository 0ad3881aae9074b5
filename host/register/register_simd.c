/* The vector kernels of the CPU Gaussian sums (register_cpu.c drives them):
 * AVX2 + FMA four pairs at a time on interleaved points, AVX-512F eight at a
 * time on split x and y arrays padded to whole blocks of 8. Both inline exp
 * for arguments in [−40, 0] (the cut-off): libm's scalar exp was ~2/3 of an
 * evaluation. Lanes keep partial sums over j ≡ lane (mod width), added in a
 * fixed order at the end: each result depends on the data only. */
#include <string.h>

#include "register/register_impl.h"

#if RX_GMM_X86
#include <immintrin.h>

/*
 * AVX2: n = round(x / ln 2), r = x − n ln 2 (ln 2 in two parts, so r is
 * exact to ~1e-19), |r| <= ln2 / 2; e^r by its Taylor series to r^13
 * (truncation below (ln2/2)^14 / 14! ≈ 4e-18 relative), times 2^n built in
 * the exponent bits (n >= −58: no subnormals). ≈ 2 ulp against the exact exp.
 */
__attribute__((target("avx2,fma"))) static inline __m256d exp_neg_avx2(__m256d x)
{
	const __m256d log2e = _mm256_set1_pd(1.4426950408889634);
	const __m256d ln2_hi = _mm256_set1_pd(6.93147180369123816490e-01);
	const __m256d ln2_lo = _mm256_set1_pd(1.90821492927058770002e-10);
	__m256d n = _mm256_round_pd(_mm256_mul_pd(x, log2e),
	                            _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
	__m256d r = _mm256_fnmadd_pd(n, ln2_hi, x);
	__m256d p;
	__m128i ni;
	__m256i bits;

	r = _mm256_fnmadd_pd(n, ln2_lo, r);
	/* Horner on 1/k! from k = 13 down. */
	p = _mm256_set1_pd(1.0 / 6227020800.0);
	p = _mm256_fmadd_pd(p, r, _mm256_set1_pd(1.0 / 479001600.0));
	p = _mm256_fmadd_pd(p, r, _mm256_set1_pd(1.0 / 39916800.0));
	p = _mm256_fmadd_pd(p, r, _mm256_set1_pd(1.0 / 3628800.0));
	p = _mm256_fmadd_pd(p, r, _mm256_set1_pd(1.0 / 362880.0));
	p = _mm256_fmadd_pd(p, r, _mm256_set1_pd(1.0 / 40320.0));
	p = _mm256_fmadd_pd(p, r, _mm256_set1_pd(1.0 / 5040.0));
	p = _mm256_fmadd_pd(p, r, _mm256_set1_pd(1.0 / 720.0));
	p = _mm256_fmadd_pd(p, r, _mm256_set1_pd(1.0 / 120.0));
	p = _mm256_fmadd_pd(p, r, _mm256_set1_pd(1.0 / 24.0));
	p = _mm256_fmadd_pd(p, r, _mm256_set1_pd(1.0 / 6.0));
	p = _mm256_fmadd_pd(p, r, _mm256_set1_pd(0.5));
	p = _mm256_fmadd_pd(p, r, _mm256_set1_pd(1.0));
	p = _mm256_fmadd_pd(p, r, _mm256_set1_pd(1.0));
	ni = _mm256_cvtpd_epi32(n);
	bits = _mm256_slli_epi64(
	        _mm256_add_epi64(_mm256_cvtepi32_epi64(ni), _mm256_set1_epi64x(1023)), 52);
	return _mm256_mul_pd(p, _mm256_castsi256_pd(bits));
}

__attribute__((target("avx2,fma"))) void rx_gmm_point_avx2(double ax, double ay, const double *b,
                                                           size_t n, double inv_s2, double out[3])
{
	const __m256d vax = _mm256_set1_pd(ax), vay = _mm256_set1_pd(ay);
	const __m256d vinv = _mm256_set1_pd(inv_s2), cut = _mm256_set1_pd(RX_GMM_CUTOFF);
	const __m256d mcut = _mm256_set1_pd(-RX_GMM_CUTOFF);
	__m256d vs = _mm256_setzero_pd(), vx = vs, vy = vs;
	double ls[4], lx[4], ly[4], tail[3];
	size_t j = 0;

	for (; j + 4 <= n; j += 4) {
		/* b is (x, y) interleaved: split four points into x and y vectors. */
		__m256d p0 = _mm256_loadu_pd(b + 2 * j), p1 = _mm256_loadu_pd(b + 2 * j + 4);
		__m256d bx = _mm256_permute4x64_pd(_mm256_unpacklo_pd(p0, p1), 0xd8);
		__m256d by = _mm256_permute4x64_pd(_mm256_unpackhi_pd(p0, p1), 0xd8);
		__m256d dx = _mm256_sub_pd(vax, bx), dy = _mm256_sub_pd(vay, by);
		__m256d e = _mm256_mul_pd(
		        _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), vinv);
		/* max(−40, −e) keeps a NaN (the second operand) so that a diverged
		 * point still poisons the cost, as exp(NaN) does in the scalar path;
		 * pairs beyond the cut-off are masked to 0 (NaN kept: "not >"). */
		__m256d g =
		        exp_neg_avx2(_mm256_max_pd(mcut, _mm256_sub_pd(_mm256_setzero_pd(), e)));
		g = _mm256_and_pd(g, _mm256_cmp_pd(e, cut, _CMP_NGT_UQ));
		vs = _mm256_add_pd(vs, g);
		vx = _mm256_fmadd_pd(dx, g, vx);
		vy = _mm256_fmadd_pd(dy, g, vy);
	}
	_mm256_storeu_pd(ls, vs);
	_mm256_storeu_pd(lx, vx);
	_mm256_storeu_pd(ly, vy);
	out[0] = (ls[0] + ls[1]) + (ls[2] + ls[3]);
	out[1] = (lx[0] + lx[1]) + (lx[2] + lx[3]);
	out[2] = (ly[0] + ly[1]) + (ly[2] + ly[3]);
	if (j < n) {
		rx_gmm_point_scalar(ax, ay, b + 2 * j, n - j, inv_s2, tail);
		out[0] += tail[0];
		out[1] += tail[1];
		out[2] += tail[2];
	}
}

/*
 * AVX-512: a table of 2^(i/16) takes the place of most of the polynomial.
 * k = round(16 x / ln 2), r = x − k ln2/16 (two parts, exact to ~1e-19),
 * |r| <= ln2/32; e^r by Taylor to r^7 (truncation (ln2/32)^8 / 8! ≈ 1.2e-18
 * relative); then times 2^((k mod 16)/16) from the table (permutex2var on
 * k's low bits) and 2^floor(k/16) by scalef. ≈ 2 ulp, as the AVX2 exp.
 * Lanes beyond the cut-off (x < −40, NaN kept) and padding lanes are masked
 * to 0 by the scalef; for x in range there is no overflow or subnormal.
 */
struct gauss512 {
	__m512d ninv, nt16, l16hi, l16lo, magic, cut, t0, t1;
};

__attribute__((target("avx512f"))) static inline struct gauss512 gauss_consts(double inv_s2,
                                                                              const double *tbl)
{
	struct gauss512 c;

	c.ninv = _mm512_set1_pd(-inv_s2);
	c.nt16 = _mm512_set1_pd(-inv_s2 * (16.0 * 1.4426950408889634));
	c.l16hi = _mm512_set1_pd(6.93147180369123816490e-01 / 16);
	c.l16lo = _mm512_set1_pd(1.90821492927058770002e-10 / 16);
	c.magic = _mm512_set1_pd(6755399441055744.0); /* 1.5 · 2^52 */
	c.cut = _mm512_set1_pd(-RX_GMM_CUTOFF);
	c.t0 = _mm512_loadu_pd(tbl);
	c.t1 = _mm512_loadu_pd(tbl + 8);
	return c;
}

/* G for one point against 8 lanes (bx, by), masked by valid. */
__attribute__((target("avx512f"))) static inline __m512d
gauss8(const struct gauss512 *c, __m512d dx, __m512d dy, __mmask8 valid)
{
	__m512d d2 = _mm512_fmadd_pd(dx, dx, _mm512_mul_pd(dy, dy));
	__m512d x = _mm512_mul_pd(d2, c->ninv);
	__m512d k = _mm512_roundscale_pd(_mm512_mul_pd(d2, c->nt16),
	                                 _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
	__m512d r = _mm512_fnmadd_pd(k, c->l16lo, _mm512_fnmadd_pd(k, c->l16hi, x));
	__m512d p = _mm512_set1_pd(1.0 / 5040.0);
	__m512i idx = _mm512_castpd_si512(_mm512_add_pd(k, c->magic));
	__mmask8 keep = _mm512_cmp_pd_mask(x, c->cut, _CMP_NLT_UQ) & valid;

	p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 720.0));
	p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 120.0));
	p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 24.0));
	p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 6.0));
	p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(0.5));
	p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0));
	p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0));
	p = _mm512_mul_pd(p, _mm512_permutex2var_pd(c->t0, idx, c->t1));
	return _mm512_maskz_scalef_pd(keep, p, _mm512_mul_pd(k, _mm512_set1_pd(1.0 / 16)));
}

/* The blocks of s from first on whose boxes are not wholly beyond the
 * cut-off of (ax, ay), as bits (block b: bit b % 64 of near[b / 64]), eight
 * boxes per step: a scalar test per block cost as much as the pairs. The
 * margin covers the box test's rounding against the lanes' (fma): a
 * skipped block's lanes would all have been masked. A NaN point is near
 * every block (ordered compare), so it still poisons its sums. */
__attribute__((target("avx512f"))) static void near_blocks(const struct rx_gmm_set *s, size_t first,
                                                           double ax, double ay, double inv_s2,
                                                           unsigned long long *near)
{
	const __m512d vax = _mm512_set1_pd(ax), vay = _mm512_set1_pd(ay),
	              zero = _mm512_setzero_pd();
	const __m512d vinv = _mm512_set1_pd(inv_s2);
	const __m512d cut = _mm512_set1_pd(RX_GMM_CUTOFF * (1 + 1e-9));

	memset(near, 0, (s->nb + 63) / 64 * sizeof(*near));
	for (size_t g = first / 8; 8 * g < s->nb; g++) {
		__m512d ex = _mm512_max_pd(
		        _mm512_max_pd(_mm512_sub_pd(_mm512_loadu_pd(s->bx0 + 8 * g), vax),
		                      _mm512_sub_pd(vax, _mm512_loadu_pd(s->bx1 + 8 * g))),
		        zero);
		__m512d ey = _mm512_max_pd(
		        _mm512_max_pd(_mm512_sub_pd(_mm512_loadu_pd(s->by0 + 8 * g), vay),
		                      _mm512_sub_pd(vay, _mm512_loadu_pd(s->by1 + 8 * g))),
		        zero);
		__m512d e = _mm512_mul_pd(
		        _mm512_add_pd(_mm512_mul_pd(ex, ex), _mm512_mul_pd(ey, ey)), vinv);
		unsigned bits = (unsigned)(__mmask8)~_mm512_cmp_pd_mask(e, cut, _CMP_GT_OQ);
		if (8 * g < first)
			bits &= 0xffu << (first - 8 * g);
		near[g / 8] |= (unsigned long long)bits << (8 * (g % 8));
	}
}

static inline double hsum8(const double *l)
{
	return ((l[0] + l[1]) + (l[2] + l[3])) + ((l[4] + l[5]) + (l[6] + l[7]));
}

__attribute__((target("avx512f"))) void rx_gmm_cross_avx512(double ax, double ay,
                                                            const struct rx_gmm_set *y,
                                                            double inv_s2, const double *tbl,
                                                            double out[3])
{
	const struct gauss512 c = gauss_consts(inv_s2, tbl);
	const __m512d vax = _mm512_set1_pd(ax), vay = _mm512_set1_pd(ay);
	__m512d vs = _mm512_setzero_pd(), vx = vs, vy = vs;
	double ls[8], lx[8], ly[8];

	unsigned long long near[RX_REGISTER_MAX_POINTS / 8 / 64];

	near_blocks(y, 0, ax, ay, inv_s2, near);
	for (size_t w = 0; 64 * w < y->nb; w++)
		for (unsigned long long bits = near[w]; bits; bits &= bits - 1) {
			const size_t b = 64 * w + (size_t)__builtin_ctzll(bits);
			__m512d dx = _mm512_sub_pd(vax, _mm512_loadu_pd(y->x + 8 * b));
			__m512d dy = _mm512_sub_pd(vay, _mm512_loadu_pd(y->y + 8 * b));
			__m512d g =
			        gauss8(&c, dx, dy, (__mmask8)(b + 1 == y->nb ? y->last : 0xffu));
			vs = _mm512_add_pd(vs, g);
			vx = _mm512_fmadd_pd(dx, g, vx);
			vy = _mm512_fmadd_pd(dy, g, vy);
		}
	_mm512_storeu_pd(ls, vs);
	_mm512_storeu_pd(lx, vx);
	_mm512_storeu_pd(ly, vy);
	out[0] = hsum8(ls);
	out[1] = hsum8(lx);
	out[2] = hsum8(ly);
}

/* The self term once per pair: row point a of block bi takes blocks k > bi
 * as lanes, adds them to its own sums and to k's column sums (col, 24
 * doubles per block: sums, x, y for its 8 points); block bi itself whole. */
__attribute__((target("avx512f"))) void rx_gmm_self_avx512(double ax, double ay,
                                                           const struct rx_gmm_set *t, size_t bi,
                                                           double inv_s2, const double *tbl,
                                                           double *col, double row[3])
{
	const struct gauss512 c = gauss_consts(inv_s2, tbl);
	const __m512d vax = _mm512_set1_pd(ax), vay = _mm512_set1_pd(ay);
	__m512d vs = _mm512_setzero_pd(), vx = vs, vy = vs;
	double ls[8], lx[8], ly[8];

	unsigned long long near[RX_REGISTER_MAX_POINTS / 8 / 64];

	near_blocks(t, bi, ax, ay, inv_s2, near);
	for (size_t w = bi / 64; 64 * w < t->nb; w++)
		for (unsigned long long bits = near[w]; bits; bits &= bits - 1) {
			const size_t k = 64 * w + (size_t)__builtin_ctzll(bits);
			__m512d dx = _mm512_sub_pd(vax, _mm512_loadu_pd(t->x + 8 * k));
			__m512d dy = _mm512_sub_pd(vay, _mm512_loadu_pd(t->y + 8 * k));
			__m512d g =
			        gauss8(&c, dx, dy, (__mmask8)(k + 1 == t->nb ? t->last : 0xffu));
			vs = _mm512_add_pd(vs, g);
			vx = _mm512_fmadd_pd(dx, g, vx);
			vy = _mm512_fmadd_pd(dy, g, vy);
			if (k > bi) {
				/* k's points see a at −(dx, dy). */
				double *cc = col + 24 * k;
				_mm512_storeu_pd(cc, _mm512_add_pd(_mm512_loadu_pd(cc), g));
				_mm512_storeu_pd(cc + 8,
				                 _mm512_fnmadd_pd(dx, g, _mm512_loadu_pd(cc + 8)));
				_mm512_storeu_pd(cc + 16,
				                 _mm512_fnmadd_pd(dy, g, _mm512_loadu_pd(cc + 16)));
			}
		}
	_mm512_storeu_pd(ls, vs);
	_mm512_storeu_pd(lx, vx);
	_mm512_storeu_pd(ly, vy);
	row[0] = hsum8(ls);
	row[1] = hsum8(lx);
	row[2] = hsum8(ly);
}
#endif
