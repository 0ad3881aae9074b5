/* The vector kernels of the CPU registration (register_cpu.c and
 * register_tps.c drive them): register_gmm_kern.h instantiated for each
 * SIMD level this architecture has (core/simd.h). */
#include <float.h>
#include <math.h>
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

/* tbl[idx] (idx 0..15 a lane) without a gather: AMD's cores before Zen 4
 * run gathers as microcode, and on this Zen 4 the two are as fast. vpermps picks dwords across the
 * register by the low 3 bits of each index: the entries' low dwords from one pair of registers,
 * their high dwords from another, bit 3 of idx choosing the register. The entry itself, so the
 * gather's bits. tbl: 32 doubles, entries 0..15 as their low dwords then their high dwords
 * (rx_gmm_table). */
__attribute__((target("avx2"))) static inline __m256d rx_lookup16_avx2(const double *tbl,
                                                                       __m256i idx)
{
	const float *t = (const float *)(tbl + 16);
	const __m256i d = _mm256_shuffle_epi32(idx, 0xa0); /* each lane's index in both dwords */
	const __m256 hi3 = _mm256_castsi256_ps(_mm256_slli_epi32(d, 28));
	const __m256 lo =
	        _mm256_blendv_ps(_mm256_permutevar8x32_ps(_mm256_loadu_ps(t), d),
	                         _mm256_permutevar8x32_ps(_mm256_loadu_ps(t + 8), d), hi3);
	const __m256 hi =
	        _mm256_blendv_ps(_mm256_permutevar8x32_ps(_mm256_loadu_ps(t + 16), d),
	                         _mm256_permutevar8x32_ps(_mm256_loadu_ps(t + 24), d), hi3);

	return _mm256_castps_pd(_mm256_blend_ps(lo, hi, 0xaa));
}

#define GK_SFX              avx2
#define GK_TARGET           __attribute__((target("avx2,fma")))
#define GK_W                4
#define GK_KROWS            2
#define GK_FMA(a, b, c)     ((GK(vd))_mm256_fmadd_pd((__m256d)(a), (__m256d)(b), (__m256d)(c)))
#define GK_LOOKUP(tbl, idx) ((GK(vd))rx_lookup16_avx2((tbl), (__m256i)(idx)))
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

void rx_gmm_table(double tbl[RX_GMM_TABLE])
{
	uint32_t half[32];

	for (int i = 0; i < 16; i++) {
		uint64_t u;
		tbl[i] = exp2(i / 16.0);
		memcpy(&u, &tbl[i], sizeof(u));
		half[i] = (uint32_t)u;
		half[16 + i] = (uint32_t)(u >> 32);
	}
	memcpy(tbl + 16, half, sizeof(half));
}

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
