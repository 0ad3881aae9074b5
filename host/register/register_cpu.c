/* The CPU reference of the registration's Gaussian sums
 * (register_impl.h), in double, split over the CPUs by point. Three paths,
 * picked per call by what the CPU has: plain loops in index order with libm's
 * exp (what kernels/gmm.cl mirrors term for term); AVX2 + FMA, four pairs at a
 * time with an inlined exp; AVX-512F, eight at a time, the self term once per
 * pair and whole blocks of 8 points skipped when beyond the cut-off. The
 * vector paths sum in another (fixed) order and round exp within ~2 ulp, so
 * they differ from the plain path by ~1e-15 relative (tests/205 checks 1e-9
 * against an exact sum); each is deterministic whatever the thread count. */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "register/register_impl.h"

#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
#define RX_GMM_X86 1
#include <immintrin.h>
#else
#define RX_GMM_X86 0
#endif

/* Pairs with |a − b|²/σ² beyond this contribute exp(−40) ≈ 4e-18 of a
 * self term (≥ 1): skipped, which changes no sum by more than its last bits
 * but saves half the exps at small sigma. kernels/gmm.cl skips the same. */
#define RX_GMM_CUTOFF 40.0

/* Σ_j G(a, b_j) and Σ_j (a − b_j) G(a, b_j) for one point a: the portable
 * path, libm's exp, pairs in index order. */
static void one_point_scalar(double ax, double ay, const double *b, size_t n, double inv_s2,
                             double *s, double *gx, double *gy)
{
	double sum = 0, sx = 0, sy = 0;

	for (size_t j = 0; j < n; j++) {
		double dx = ax - b[2 * j], dy = ay - b[2 * j + 1];
		double e = (dx * dx + dy * dy) * inv_s2, g;
		if (e > RX_GMM_CUTOFF)
			continue;
		g = exp(-e);
		sum += g;
		sx += dx * g;
		sy += dy * g;
	}
	*s = sum;
	*gx = sx;
	*gy = sy;
}

#if RX_GMM_X86
/*
 * The same sums four pairs at a time (AVX2 + FMA), with exp inlined: libm's
 * scalar exp was ~2/3 of an evaluation. exp(x) for x in [−40, 0]:
 * n = round(x / ln 2), r = x − n ln 2 (ln 2 in two parts, so r is exact to
 * ~1e-19), |r| <= ln2 / 2; e^r by its Taylor series to r^13 (truncation
 * below (ln2/2)^14 / 14! ≈ 4e-18 relative), times 2^n built in the exponent
 * bits (n >= −58: no subnormals). Relative error ≈ 2 ulp against the exact
 * exp, so every sum agrees with the scalar path to ~1e-15 relative.
 * Lanes keep partial sums over j ≡ lane (mod 4), added in a fixed order at
 * the end: the result depends on the data only, not on threads.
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

__attribute__((target("avx2,fma"))) static void one_point_avx2(double ax, double ay,
                                                               const double *b, size_t n,
                                                               double inv_s2, double *s, double *gx,
                                                               double *gy)
{
	const __m256d vax = _mm256_set1_pd(ax), vay = _mm256_set1_pd(ay);
	const __m256d vinv = _mm256_set1_pd(inv_s2), cut = _mm256_set1_pd(RX_GMM_CUTOFF);
	const __m256d mcut = _mm256_set1_pd(-RX_GMM_CUTOFF);
	__m256d vs = _mm256_setzero_pd(), vx = vs, vy = vs;
	double ls[4], lx[4], ly[4], sum, sx, sy;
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
	sum = (ls[0] + ls[1]) + (ls[2] + ls[3]);
	sx = (lx[0] + lx[1]) + (lx[2] + lx[3]);
	sy = (ly[0] + ly[1]) + (ly[2] + ly[3]);
	if (j < n) {
		double ts, tx, ty;
		one_point_scalar(ax, ay, b + 2 * j, n - j, inv_s2, &ts, &tx, &ty);
		sum += ts;
		sx += tx;
		sy += ty;
	}
	*s = sum;
	*gx = sx;
	*gy = sy;
}
/* The same with eight pairs per step (AVX-512F), for CPUs that have it: the
 * same exp (2^n by scalef), the same cut-off; lanes j ≡ lane (mod 8). */
__attribute__((target("avx512f"))) static void
one_point_avx512(double ax, double ay, const double *b, const double *box, size_t n, unsigned last,
                 double inv_s2, double *s, double *gx, double *gy)
{
	const __m512d vax = _mm512_set1_pd(ax), vay = _mm512_set1_pd(ay);
	const __m512d vinv = _mm512_set1_pd(inv_s2), cut = _mm512_set1_pd(RX_GMM_CUTOFF);
	const __m512d mcut = _mm512_set1_pd(-RX_GMM_CUTOFF);
	const __m512d log2e = _mm512_set1_pd(1.4426950408889634);
	const __m512d ln2_hi = _mm512_set1_pd(6.93147180369123816490e-01);
	const __m512d ln2_lo = _mm512_set1_pd(1.90821492927058770002e-10);
	const __m512i even = _mm512_set_epi64(14, 12, 10, 8, 6, 4, 2, 0);
	const __m512i odd = _mm512_set_epi64(15, 13, 11, 9, 7, 5, 3, 1);
	__m512d vs = _mm512_setzero_pd(), vx = vs, vy = vs;
	double ls[8], lx[8], ly[8], sum, sx, sy;
	size_t j = 0;

	for (; j + 8 <= n; j += 8) {
		/* A block whose bounding box lies beyond the cut-off has all eight
		 * lanes masked to 0: skipping it gives the same bits. The margin
		 * covers the box test's rounding against the lanes' (fma). */
		const double *bb = box + 4 * (j / 8);
		/* Plain compares, not fmax: a libm call here would spill the
		 * accumulators (all vector registers are caller-saved). */
		double ex = bb[0] - ax > 0 ? bb[0] - ax : ax - bb[1] > 0 ? ax - bb[1] : 0.0;
		double ey = bb[2] - ay > 0 ? bb[2] - ay : ay - bb[3] > 0 ? ay - bb[3] : 0.0;
		if ((ex * ex + ey * ey) * inv_s2 > RX_GMM_CUTOFF * (1 + 1e-9))
			continue;
		__m512d p0 = _mm512_loadu_pd(b + 2 * j), p1 = _mm512_loadu_pd(b + 2 * j + 8);
		__m512d bx = _mm512_permutex2var_pd(p0, even, p1);
		__m512d by = _mm512_permutex2var_pd(p0, odd, p1);
		__m512d dx = _mm512_sub_pd(vax, bx), dy = _mm512_sub_pd(vay, by);
		__m512d e = _mm512_mul_pd(_mm512_fmadd_pd(dx, dx, _mm512_mul_pd(dy, dy)), vinv);
		__m512d x = _mm512_max_pd(mcut, _mm512_sub_pd(_mm512_setzero_pd(), e));
		__m512d nn = _mm512_roundscale_pd(_mm512_mul_pd(x, log2e),
		                                  _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
		__m512d r = _mm512_fnmadd_pd(nn, ln2_lo, _mm512_fnmadd_pd(nn, ln2_hi, x));
		__m512d p = _mm512_set1_pd(1.0 / 6227020800.0), g;
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 479001600.0));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 39916800.0));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 3628800.0));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 362880.0));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 40320.0));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 5040.0));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 720.0));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 120.0));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 24.0));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 6.0));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(0.5));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0));
		/* last: the lanes that hold points in the final block (the rest is
		 * padding); 0xff when the caller has whole blocks. */
		g = _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(e, cut, _CMP_NGT_UQ) &
		                                (__mmask8)(j + 8 >= n ? last : 0xffu),
		                        _mm512_scalef_pd(p, nn));
		vs = _mm512_add_pd(vs, g);
		vx = _mm512_fmadd_pd(dx, g, vx);
		vy = _mm512_fmadd_pd(dy, g, vy);
	}
	_mm512_storeu_pd(ls, vs);
	_mm512_storeu_pd(lx, vx);
	_mm512_storeu_pd(ly, vy);
	sum = ((ls[0] + ls[1]) + (ls[2] + ls[3])) + ((ls[4] + ls[5]) + (ls[6] + ls[7]));
	sx = ((lx[0] + lx[1]) + (lx[2] + lx[3])) + ((lx[4] + lx[5]) + (lx[6] + lx[7]));
	sy = ((ly[0] + ly[1]) + (ly[2] + ly[3])) + ((ly[4] + ly[5]) + (ly[6] + ly[7]));
	if (j < n) {
		double ts, tx, ty;
		one_point_avx2(ax, ay, b + 2 * j, n - j, inv_s2, &ts, &tx, &ty);
		sum += ts;
		sx += tx;
		sy += ty;
	}
	*s = sum;
	*gx = sx;
	*gy = sy;
}

/*
 * The self term once per pair (AVX-512 path): G(t_i, t_k) = G(t_k, t_i), so
 * row point a (in block I of 8) takes blocks K > I as lanes, adds them to its
 * own sums and subtracts/adds them into K's column sums; block I itself is
 * taken whole (both directions, and the i = k pair). Half the exps of the
 * m × m part. The points are padded to whole blocks with far points (masked
 * like any pair beyond the cut-off). Column sums go to the buffer of the
 * row's slab, one of a fixed number of slabs, whatever the thread count; the
 * buffers are added in slab order at the end: the result does not depend on
 * the threads.
 */
#define RX_GMM_SLABS 8

__attribute__((target("avx512f"))) static void
self_row_avx512(double ax, double ay, const double *tp, const double *box, size_t bi, size_t nb,
                unsigned last, double inv_s2, double *col, double row[3])
{
	const __m512d vax = _mm512_set1_pd(ax), vay = _mm512_set1_pd(ay);
	const __m512d vinv = _mm512_set1_pd(inv_s2), cut = _mm512_set1_pd(RX_GMM_CUTOFF);
	const __m512d mcut = _mm512_set1_pd(-RX_GMM_CUTOFF);
	const __m512d log2e = _mm512_set1_pd(1.4426950408889634);
	const __m512d ln2_hi = _mm512_set1_pd(6.93147180369123816490e-01);
	const __m512d ln2_lo = _mm512_set1_pd(1.90821492927058770002e-10);
	const __m512i even = _mm512_set_epi64(14, 12, 10, 8, 6, 4, 2, 0);
	const __m512i odd = _mm512_set_epi64(15, 13, 11, 9, 7, 5, 3, 1);
	__m512d vs = _mm512_setzero_pd(), vx = vs, vy = vs;
	double ls[8], lx[8], ly[8];

	for (size_t k = bi; k < nb; k++) {
		const double *bb = box + 4 * k;
		double ex = bb[0] - ax > 0 ? bb[0] - ax : ax - bb[1] > 0 ? ax - bb[1] : 0.0;
		double ey = bb[2] - ay > 0 ? bb[2] - ay : ay - bb[3] > 0 ? ay - bb[3] : 0.0;
		if ((ex * ex + ey * ey) * inv_s2 > RX_GMM_CUTOFF * (1 + 1e-9))
			continue;
		__m512d p0 = _mm512_loadu_pd(tp + 16 * k), p1 = _mm512_loadu_pd(tp + 16 * k + 8);
		__m512d bx = _mm512_permutex2var_pd(p0, even, p1);
		__m512d by = _mm512_permutex2var_pd(p0, odd, p1);
		__m512d dx = _mm512_sub_pd(vax, bx), dy = _mm512_sub_pd(vay, by);
		__m512d e = _mm512_mul_pd(_mm512_fmadd_pd(dx, dx, _mm512_mul_pd(dy, dy)), vinv);
		__m512d x = _mm512_max_pd(mcut, _mm512_sub_pd(_mm512_setzero_pd(), e));
		__m512d nn = _mm512_roundscale_pd(_mm512_mul_pd(x, log2e),
		                                  _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
		__m512d r = _mm512_fnmadd_pd(nn, ln2_lo, _mm512_fnmadd_pd(nn, ln2_hi, x));
		__m512d p = _mm512_set1_pd(1.0 / 6227020800.0), g;
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 479001600.0));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 39916800.0));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 3628800.0));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 362880.0));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 40320.0));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 5040.0));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 720.0));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 120.0));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 24.0));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 6.0));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(0.5));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0));
		p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0));
		g = _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(e, cut, _CMP_NGT_UQ) &
		                                (__mmask8)(k + 1 == nb ? last : 0xffu),
		                        _mm512_scalef_pd(p, nn));
		vs = _mm512_add_pd(vs, g);
		vx = _mm512_fmadd_pd(dx, g, vx);
		vy = _mm512_fmadd_pd(dy, g, vy);
		if (k > bi) {
			/* K's points see a at −(dx, dy). */
			double *c = col + 24 * k;
			_mm512_storeu_pd(c, _mm512_add_pd(_mm512_loadu_pd(c), g));
			_mm512_storeu_pd(c + 8, _mm512_fnmadd_pd(dx, g, _mm512_loadu_pd(c + 8)));
			_mm512_storeu_pd(c + 16, _mm512_fnmadd_pd(dy, g, _mm512_loadu_pd(c + 16)));
		}
	}
	_mm512_storeu_pd(ls, vs);
	_mm512_storeu_pd(lx, vx);
	_mm512_storeu_pd(ly, vy);
	row[0] = ((ls[0] + ls[1]) + (ls[2] + ls[3])) + ((ls[4] + ls[5]) + (ls[6] + ls[7]));
	row[1] = ((lx[0] + lx[1]) + (lx[2] + lx[3])) + ((lx[4] + lx[5]) + (lx[6] + lx[7]));
	row[2] = ((ly[0] + ly[1]) + (ly[2] + ly[3])) + ((ly[4] + ly[5]) + (ly[6] + ly[7]));
}

struct sym_job {
	const double *tp, *tbox, *y, *ybox;
	size_t m, n, nb;
	const size_t *slab_lo; /* RX_GMM_SLABS + 1 block boundaries */
	size_t s0, s1;         /* this job's slabs */
	unsigned tlast, ylast; /* valid lanes of the last block of tp, y */
	double inv_s2;
	double *col; /* RX_GMM_SLABS × nb × 24 */
	double *out;
};

static void *sym_range(void *arg)
{
	const struct sym_job *j = arg;

	for (size_t s = j->s0; s < j->s1; s++) {
		double *col = j->col + s * j->nb * 24;
		for (size_t bi = j->slab_lo[s]; bi < j->slab_lo[s + 1]; bi++)
			for (size_t i = 8 * bi; i < 8 * bi + 8 && i < j->m; i++) {
				double *o = j->out + i * RX_GSUM_N;
				self_row_avx512(j->tp[2 * i], j->tp[2 * i + 1], j->tp, j->tbox, bi,
				                j->nb, j->tlast, j->inv_s2, col, &o[RX_GSUM_SELF]);
				one_point_avx512(j->tp[2 * i], j->tp[2 * i + 1], j->y, j->ybox,
				                 j->n, j->ylast, j->inv_s2, &o[RX_GSUM_CROSS],
				                 &o[RX_GSUM_CROSS_X], &o[RX_GSUM_CROSS_Y]);
			}
	}
	return NULL;
}
#endif

/* Which vector path runs: decided once per call of rx_register_cpu_sums,
 * before any thread starts; every path gives the same sums to ~1e-15
 * relative. RETEX_REGISTER_SIMD=avx2|scalar caps it (for measurements). */
enum simd { SIMD_SCALAR, SIMD_AVX2, SIMD_AVX512 };

static enum simd pick_simd(void)
{
#if RX_GMM_X86
	const char *cap = getenv("RETEX_REGISTER_SIMD");
	int avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
	int avx512 = avx2 && __builtin_cpu_supports("avx512f");

	if (cap && !strcmp(cap, "scalar"))
		return SIMD_SCALAR;
	if (cap && !strcmp(cap, "avx2"))
		avx512 = 0;
	return avx512 ? SIMD_AVX512 : avx2 ? SIMD_AVX2 : SIMD_SCALAR;
#else
	return SIMD_SCALAR;
#endif
}

static void one_point(enum simd v, double ax, double ay, const double *b, const double *box,
                      size_t n, double inv_s2, double *s, double *gx, double *gy)
{
#if RX_GMM_X86
	if (v == SIMD_AVX512) {
		one_point_avx512(ax, ay, b, box, n, 0xffu, inv_s2, s, gx, gy);
		return;
	}
	if (v == SIMD_AVX2) {
		one_point_avx2(ax, ay, b, n, inv_s2, s, gx, gy);
		return;
	}
#endif
	(void)v, (void)box;
	one_point_scalar(ax, ay, b, n, inv_s2, s, gx, gy);
}

struct sums_job {
	const double *t, *y;
	size_t m, n, lo, hi; /* moving points lo..hi-1 */
	double inv_s2;
	double *out;
	enum simd simd;
	const double *tbox, *ybox; /* per 8 consecutive points: x min, max, y min, max */
};

static void *sums_range(void *arg)
{
	const struct sums_job *j = arg;

	for (size_t i = j->lo; i < j->hi; i++) {
		double *o = j->out + i * RX_GSUM_N;
		one_point(j->simd, j->t[2 * i], j->t[2 * i + 1], j->t, j->tbox, j->m, j->inv_s2,
		          &o[RX_GSUM_SELF], &o[RX_GSUM_SELF_X], &o[RX_GSUM_SELF_Y]);
		one_point(j->simd, j->t[2 * i], j->t[2 * i + 1], j->y, j->ybox, j->n, j->inv_s2,
		          &o[RX_GSUM_CROSS], &o[RX_GSUM_CROSS_X], &o[RX_GSUM_CROSS_Y]);
	}
	return NULL;
}

/* Bounding boxes of the points in blocks of 8 (the vector width of the
 * AVX-512 path): contour points come in contour order, so a block is a short
 * arc and at small sigma most blocks are beyond the cut-off of a given point. */
static void block_boxes(const double *p, size_t n, double *box)
{
	for (size_t b = 0; 8 * b < n; b++) {
		double *o = box + 4 * b;
		o[0] = o[1] = p[16 * b];
		o[2] = o[3] = p[16 * b + 1];
		for (size_t k = 1; k < 8 && 8 * b + k < n; k++) {
			o[0] = fmin(o[0], p[16 * b + 2 * k]);
			o[1] = fmax(o[1], p[16 * b + 2 * k]);
			o[2] = fmin(o[2], p[16 * b + 2 * k + 1]);
			o[3] = fmax(o[3], p[16 * b + 2 * k + 1]);
		}
	}
}

#if RX_GMM_X86
/* The AVX-512 sums with the self term once per pair (self_row_avx512), on nt
 * threads; 0 when done, −1 when out of memory (the caller then takes the
 * plain path, same sums to rounding). */
static int sums_sym(const double *t, size_t m, const double *y, size_t n, double inv_s2,
                    double *out, size_t nt)
{
	const size_t nb = (m + 7) / 8;
	struct sym_job jobs[RX_REGISTER_MAX_THREADS];
	pthread_t tid[RX_REGISTER_MAX_THREADS];
	int started[RX_REGISTER_MAX_THREADS] = {0};
	size_t slab_lo[RX_GMM_SLABS + 1], total = 0, acc = 0, s = 1;
	const size_t nyb = (n + 7) / 8;
	double *buf = rx_malloc_array(20 * nb + 20 * nyb + RX_GMM_SLABS * nb * 24, sizeof(double));
	double *tp, *tbox, *yp, *ybox, *col;

	if (!buf)
		return -1;
	tp = buf;
	tbox = tp + 16 * nb;
	yp = tbox + 4 * nb;
	ybox = yp + 16 * nyb;
	col = ybox + 4 * nyb;
	/* Both sets padded to whole blocks (zeros; the lanes are masked off by
	 * tlast, ylast and the boxes cover the real points only), so no loop has
	 * a scalar tail. */
	memset(tp, 0, 16 * nb * sizeof(double));
	memcpy(tp, t, 2 * m * sizeof(double));
	memset(yp, 0, 16 * nyb * sizeof(double));
	memcpy(yp, y, 2 * n * sizeof(double));
	block_boxes(tp, m, tbox);
	block_boxes(yp, n, ybox);
	memset(col, 0, RX_GMM_SLABS * nb * 24 * sizeof(double));
	/* Slabs of equal work: block I has 8 rows of n cross pairs and
	 * 8 (nb − I) self pairs. */
	for (size_t b = 0; b < nb; b++)
		total += n + 8 * (nb - b);
	slab_lo[0] = 0;
	for (size_t b = 0; b < nb && s < RX_GMM_SLABS; b++) {
		acc += n + 8 * (nb - b);
		while (s < RX_GMM_SLABS && acc * RX_GMM_SLABS >= total * s)
			slab_lo[s++] = b + 1;
	}
	while (s <= RX_GMM_SLABS)
		slab_lo[s++] = nb;
	if (nt > RX_GMM_SLABS)
		nt = RX_GMM_SLABS;
	for (size_t k = 0; k < nt; k++) {
		jobs[k] = (struct sym_job){tp,
		                           tbox,
		                           yp,
		                           ybox,
		                           m,
		                           8 * nyb,
		                           nb,
		                           slab_lo,
		                           RX_GMM_SLABS * k / nt,
		                           RX_GMM_SLABS * (k + 1) / nt,
		                           0xffu >> (8 * nb - m),
		                           0xffu >> (8 * nyb - n),
		                           inv_s2,
		                           col,
		                           out};
		if (k > 0)
			started[k] = pthread_create(&tid[k], NULL, sym_range, &jobs[k]) == 0;
	}
	sym_range(&jobs[0]);
	for (size_t k = 1; k < nt; k++) {
		if (started[k])
			pthread_join(tid[k], NULL);
		else
			sym_range(&jobs[k]);
	}
	for (size_t i = 0; i < m; i++) {
		double *o = out + i * RX_GSUM_N;
		for (size_t sl = 0; sl < RX_GMM_SLABS; sl++) {
			const double *c = col + (sl * nb + i / 8) * 24 + i % 8;
			o[RX_GSUM_SELF] += c[0];
			o[RX_GSUM_SELF_X] += c[8];
			o[RX_GSUM_SELF_Y] += c[16];
		}
	}
	free(buf);
	return 0;
}
#endif

/* Each point's sums are one thread's, in index order: the result does not
 * depend on the thread count. Threads are started per call (tens of µs
 * against milliseconds of exps) and only for enough work. */
void rx_register_cpu_sums(const double *t, size_t m, const double *y, size_t n, double sigma,
                          double *out)
{
	struct sums_job jobs[RX_REGISTER_MAX_THREADS];
	pthread_t tid[RX_REGISTER_MAX_THREADS];
	int started[RX_REGISTER_MAX_THREADS] = {0};
	long cpus = sysconf(_SC_NPROCESSORS_ONLN);
	size_t nt = cpus > 1 ? (size_t)cpus : 1;
	enum simd simd = pick_simd();
	double tbox[4 * (RX_REGISTER_MAX_POINTS / 8)], ybox[4 * (RX_REGISTER_MAX_POINTS / 8)];

	if (nt > RX_REGISTER_MAX_THREADS)
		nt = RX_REGISTER_MAX_THREADS;
	if (m * (m + n) < 20000 || nt > m)
		nt = 1;
#if RX_GMM_X86
	if (simd == SIMD_AVX512 && sums_sym(t, m, y, n, 1.0 / (sigma * sigma), out, nt) == 0)
		return;
#endif
	if (m > RX_REGISTER_MAX_POINTS || n > RX_REGISTER_MAX_POINTS)
		simd = SIMD_SCALAR; /* no room for the boxes; the callers never ask */
	block_boxes(t, simd == SIMD_AVX512 ? m : 0, tbox);
	block_boxes(y, simd == SIMD_AVX512 ? n : 0, ybox);
	for (size_t k = 0; k < nt; k++) {
		jobs[k] = (struct sums_job){
		        t,   y,    m,    n,   m * k / nt, m * (k + 1) / nt, 1.0 / (sigma * sigma),
		        out, simd, tbox, ybox};
		/* A thread that cannot start leaves its share to this one. */
		if (k > 0)
			started[k] = pthread_create(&tid[k], NULL, sums_range, &jobs[k]) == 0;
	}
	sums_range(&jobs[0]);
	for (size_t k = 1; k < nt; k++) {
		if (started[k])
			pthread_join(tid[k], NULL);
		else
			sums_range(&jobs[k]);
	}
}

struct reg_cpu {
	const double *y; /* r->target, borrowed */
	size_t n;
};

static enum rx_status cpu_init(struct rx_register *r)
{
	r->priv = rx_alloc_array(1, sizeof(struct reg_cpu));
	if (!r->priv)
		return rx_error(r->ctx, RX_ERR_NOMEM, "register cpu: out of memory");
	return RX_OK;
}

static enum rx_status cpu_set_target(struct rx_register *r, const double *y, size_t n)
{
	struct reg_cpu *p = r->priv;

	p->y = y;
	p->n = n;
	return RX_OK;
}

static enum rx_status cpu_set_kernel(struct rx_register *r, const double *k, size_t m)
{
	(void)r, (void)k, (void)m; /* rx_register_kmul reads r->kmat */
	return RX_OK;
}

static enum rx_status cpu_kmul(struct rx_register *r, const double *vx, const double *vy,
                               double *ox, double *oy)
{
	rx_register_kmul(r, vx, vy, ox, oy);
	return RX_OK;
}

static enum rx_status cpu_sums(struct rx_register *r, const double *t, size_t m, double sigma,
                               double *out)
{
	struct reg_cpu *p = r->priv;

	rx_register_cpu_sums(t, m, p->y, p->n, sigma, out);
	return RX_OK;
}

static void cpu_fini(struct rx_register *r)
{
	free(r->priv);
	r->priv = NULL;
}

const struct rx_register_ops rx_register_cpu_ops = {
        "cpu", cpu_init, cpu_set_target, cpu_set_kernel, cpu_kmul, cpu_sums, cpu_fini};
