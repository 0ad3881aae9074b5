/* The CPU spline rows at the vector levels (core/simd.h): tps_simd_kern.h
 * instantiated for AVX-512 and AVX2. Two-lane levels (SSE2, NEON) have no
 * gather: instantiated, their rows ran at 0.7x the scalar reference (bench
 * simd, AMD EPYC), so those levels run the reference rows. */
#include <stdint.h>
#include <string.h>

#include "tps/tps_impl.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>

#define TK_SFX              avx512
#define TK_TARGET           __attribute__((target("avx512f,avx512vl,avx2,fma")))
#define TK_W                8
#define TK_GATHER(tab, idx) ((TK(vd))_mm512_i64gather_pd((__m512i)(idx), (tab), 8))
#define TK_F2D(v, q)        ((TK(vd))_mm512_cvtps_pd((__m256)(v)))
#define TK_I2D(v, q)        ((TK(vd))_mm512_cvtepi32_pd((__m256i)(v)))
#define TK_I2Q(v, q)        ((TK(vi))_mm512_cvtepi32_epi64((__m256i)(v)))
#include "tps/tps_simd_kern.h"

/* The table's (ln c, 1/c) pairs by four 16-byte loads: two gathers per
 * four lanes were most of the AVX2 rows on AMD's cores. */
__attribute__((target("avx2,fma"))) static inline __attribute__((always_inline)) void
pairs_avx2(const double *tab, __m256i idx, __m256d *a, __m256d *b)
{
	const __m128i i01 = _mm256_castsi256_si128(idx), i23 = _mm256_extracti128_si256(idx, 1);
	const __m128d p0 = _mm_loadu_pd(tab + _mm_cvtsi128_si64(i01));
	const __m128d p1 = _mm_loadu_pd(tab + _mm_extract_epi64(i01, 1));
	const __m128d p2 = _mm_loadu_pd(tab + _mm_cvtsi128_si64(i23));
	const __m128d p3 = _mm_loadu_pd(tab + _mm_extract_epi64(i23, 1));
	const __m256d lo = _mm256_insertf128_pd(_mm256_castpd128_pd256(p0), p2, 1);
	const __m256d hi = _mm256_insertf128_pd(_mm256_castpd128_pd256(p1), p3, 1);

	*a = _mm256_unpacklo_pd(lo, hi);
	*b = _mm256_unpackhi_pd(lo, hi);
}

#define TK_SFX                   avx2
#define TK_TARGET                __attribute__((target("avx2,fma")))
#define TK_W                     4
#define TK_GATHER(tab, idx)      ((TK(vd))_mm256_i64gather_pd((tab), (__m256i)(idx), 8))
#define TK_PAIRS(tab, idx, a, b) pairs_avx2((tab), (__m256i)(idx), (__m256d *)&(a), (__m256d *)&(b))
#define TK_HALF(v, q)                                                                              \
	((q) ? _mm256_extracti128_si256((__m256i)(v), 1) : _mm256_castsi256_si128((__m256i)(v)))
#define TK_F2D(v, q) ((TK(vd))_mm256_cvtps_pd(_mm_castsi128_ps(TK_HALF(v, q))))
#define TK_I2D(v, q) ((TK(vd))_mm256_cvtepi32_pd(TK_HALF(v, q)))
#define TK_I2Q(v, q) ((TK(vi))_mm256_cvtepi32_epi64(TK_HALF(v, q)))
#include "tps/tps_simd_kern.h"
#undef TK_HALF
#endif

rx_tps_rows_fn rx_tps_rows(enum rx_simd s)
{
	switch (s) {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
	case RX_SIMD_AVX512: return rx_tps_rows_avx512;
	case RX_SIMD_AVX2: return rx_tps_rows_avx2;
#endif
	default: return NULL;
	}
}
