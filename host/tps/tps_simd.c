/* The CPU spline rows at every vector level (core/simd.h): tps_simd_kern.h
 * instantiated for each this architecture has. */
#include <stdint.h>
#include <string.h>

#include "tps/tps_impl.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>

#define TK_SFX              avx512
#define TK_TARGET           __attribute__((target("avx512f,avx512vl,avx2,fma")))
#define TK_W                8
#define TK_GATHER(tab, idx) ((TK(vd))_mm512_i64gather_pd((__m512i)(idx), (tab), 8))
#include "tps/tps_simd_kern.h"

#define TK_SFX              avx2
#define TK_TARGET           __attribute__((target("avx2,fma")))
#define TK_W                4
#define TK_GATHER(tab, idx) ((TK(vd))_mm256_i64gather_pd((tab), (__m256i)(idx), 8))
#include "tps/tps_simd_kern.h"

#define TK_SFX sse2
#define TK_TARGET
#define TK_W                2
#define TK_GATHER(tab, idx) TK(gather_any)((tab), (idx))
#include "tps/tps_simd_kern.h"
#endif

#if defined(__aarch64__) && (defined(__GNUC__) || defined(__clang__))
#define TK_SFX neon
#define TK_TARGET
#define TK_W                2
#define TK_GATHER(tab, idx) TK(gather_any)((tab), (idx))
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
