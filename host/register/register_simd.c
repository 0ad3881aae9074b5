/* The vector kernels of the CPU registration (register_cpu.c and
 * register_tps.c drive them): register_gmm_kern.h instantiated for each
 * SIMD level this architecture has (core/simd.h). */
#include <float.h>
#include <stdint.h>
#include <string.h>

#include "register/register_impl.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>

/* GK_KROWS 8 at AVX-512: 16 accumulators of the 32 registers; K streams
 * from L2/L3, and more rows a pass load each chunk of v fewer times (4
 * rows: 1.2x slower). */
#define GK_SFX          avx512
#define GK_TARGET       __attribute__((target("avx512f,avx512vl,avx2,fma")))
#define GK_W            8
#define GK_KROWS        8
#define GK_FMA(a, b, c) ((GK(vd))_mm512_fmadd_pd((__m512d)(a), (__m512d)(b), (__m512d)(c)))
#define GK_LOOKUP(tbl, idx)                                                                        \
	((GK(vd))_mm512_permutex2var_pd(_mm512_loadu_pd(tbl), (__m512i)(idx),                      \
	                                _mm512_loadu_pd((tbl) + 8)))
#define GK_MOVEMASK(m) ((unsigned)_mm512_test_epi64_mask((__m512i)(m), (__m512i)(m)))
#define GK_MAX(a, b)   ((GK(vd))_mm512_max_pd((__m512d)(a), (__m512d)(b)))
#include "register/register_gmm_kern.h"

#define GK_SFX              avx2
#define GK_TARGET           __attribute__((target("avx2,fma")))
#define GK_W                4
#define GK_KROWS            2
#define GK_FMA(a, b, c)     ((GK(vd))_mm256_fmadd_pd((__m256d)(a), (__m256d)(b), (__m256d)(c)))
#define GK_LOOKUP(tbl, idx) ((GK(vd))_mm256_i64gather_pd((tbl), (__m256i)(idx), 8))
#define GK_MOVEMASK(m)      ((unsigned)_mm256_movemask_pd((__m256d)(m)))
#define GK_MAX(a, b)        ((GK(vd))_mm256_max_pd((__m256d)(a), (__m256d)(b)))

#include "register/register_gmm_kern.h"

/* x86-64's baseline: no FMA, so products and sums round apart. */
#define GK_SFX sse2
#define GK_TARGET
#define GK_W                2
#define GK_KROWS            1
#define GK_FMA(a, b, c)     ((a) * (b) + (c))
#define GK_LOOKUP(tbl, idx) GK(lookup)((tbl), (idx))
#define GK_MOVEMASK(m)      ((unsigned)_mm_movemask_pd((__m128d)(m)))
#define GK_MAX(a, b)        ((GK(vd))_mm_max_pd((__m128d)(a), (__m128d)(b)))
#include "register/register_gmm_kern.h"
#endif

#if defined(__aarch64__) && (defined(__GNUC__) || defined(__clang__))
#include <arm_neon.h>

#define GK_SFX neon
#define GK_TARGET
#define GK_W                2
#define GK_KROWS            2
#define GK_FMA(a, b, c)     ((GK(vd))vfmaq_f64((float64x2_t)(c), (float64x2_t)(a), (float64x2_t)(b)))
#define GK_LOOKUP(tbl, idx) GK(lookup)((tbl), (idx))
#include "register/register_gmm_kern.h"
#endif

const struct rx_gmm_kernels *rx_gmm_kernels(enum rx_simd s)
{
	switch (s) {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
	case RX_SIMD_AVX512: return &kernels_avx512;
	case RX_SIMD_AVX2: return &kernels_avx2;
	case RX_SIMD_SSE2: return &kernels_sse2;
#endif
#if defined(__aarch64__) && (defined(__GNUC__) || defined(__clang__))
	case RX_SIMD_NEON: return &kernels_neon;
#endif
	default: return NULL;
	}
}
