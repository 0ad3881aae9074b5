/* The CPU spline rows at the vector levels (core/simd.h): tps_simd_kern.h
 * instantiated for AVX-512, AVX2, SSE2 and NEON. Its logarithm needs no
 * table, so the two-lane levels need no gather either (with the table's
 * gathered pairs their rows ran at 0.7x the reference). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "tps/tps_impl.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>

#define TK_SFX          avx512
#define TK_TARGET       __attribute__((target("avx512f,avx512vl,avx2,fma")))
#define TK_W            8
#define TK_FMA(a, b, c) ((TK(vd))_mm512_fmadd_pd((__m512d)(a), (__m512d)(b), (__m512d)(c)))
#define TK_F2D(v, q)    ((TK(vd))_mm512_cvtps_pd((__m256)(v)))
#define TK_I2D(v, q)    ((TK(vd))_mm512_cvtepi32_pd((__m256i)(v)))
#define TK_I2Q(v, q)    ((TK(vi))_mm512_cvtepi32_epi64((__m256i)(v)))
#include "tps/tps_simd_kern.h"

#define TK_SFX          avx2
#define TK_TARGET       __attribute__((target("avx2,fma")))
#define TK_W            4
#define TK_FMA(a, b, c) ((TK(vd))_mm256_fmadd_pd((__m256d)(a), (__m256d)(b), (__m256d)(c)))
#define TK_HALF(v, q)                                                                              \
	((q) ? _mm256_extracti128_si256((__m256i)(v), 1) : _mm256_castsi256_si128((__m256i)(v)))
#define TK_F2D(v, q) ((TK(vd))_mm256_cvtps_pd(_mm_castsi128_ps(TK_HALF(v, q))))
#define TK_I2D(v, q) ((TK(vd))_mm256_cvtepi32_pd(TK_HALF(v, q)))
#define TK_I2Q(v, q) ((TK(vi))_mm256_cvtepi32_epi64(TK_HALF(v, q)))
#include "tps/tps_simd_kern.h"
#undef TK_HALF

/* x86-64's baseline: no FMA, the generic lane conversions. */
#define TK_SFX sse2
#define TK_TARGET
#define TK_W            2
#define TK_FMA(a, b, c) ((a) * (b) + (c))
#include "tps/tps_simd_kern.h"
#endif

#if defined(__aarch64__) && (defined(__GNUC__) || defined(__clang__))
#include <arm_neon.h>

#define TK_SFX neon
#define TK_TARGET
#define TK_W            2
#define TK_FMA(a, b, c) ((TK(vd))vfmaq_f64((float64x2_t)(c), (float64x2_t)(a), (float64x2_t)(b)))
#include "tps/tps_simd_kern.h"
#endif

rx_tps_rows_fn rx_tps_rows(enum rx_simd s)
{
	switch (s) {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
	case RX_SIMD_AVX512: return rx_tps_rows_avx512;
	case RX_SIMD_AVX2: return rx_tps_rows_avx2;
	case RX_SIMD_SSE2: return rx_tps_rows_sse2;
#endif
#if defined(__aarch64__) && (defined(__GNUC__) || defined(__clang__))
	case RX_SIMD_NEON: return rx_tps_rows_neon;
#endif
	default: return NULL;
	}
}
