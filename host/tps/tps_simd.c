/* The CPU evaluation with AVX-512F: eight distances of a row at a time, the
 * reference's logarithm (the same table and series, tps.c) in vector form.
 * Partial sums over j ≡ lane (mod 8) are added at the row's end, so W
 * differs from the reference's in-order sum by rounding only (~1e-16
 * relative; test 401 compares both). A row with a distance the vector form
 * does not take (subnormal, negative, NaN or infinite: the last three the
 * host then reports) is evaluated by the reference. */
#include "tps/tps_impl.h"

#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>

int rx_tps_have_avx512(void)
{
	return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl");
}

/* κ for 8 distances g (lanes not in valid: 0); 0 when a valid lane is not a
 * positive normal float or zero, and then *ok = 0. */
__attribute__((target("avx512f,avx512vl"))) static __m512d
kappa8(const struct rx_tps_model *m, __m256 gf, __mmask8 valid, double ln_inv_l, int *ok)
{
	const __m256i b = _mm256_castps_si256(gf);
	const __m512d g = _mm512_cvtps_pd(gf);
	/* Positive normal floats: bits in [0x00800000, 0x7f800000) (unsigned,
	 * after subtracting the low end); zero: g == 0 (also -0). */
	const __mmask8 pos = _mm512_mask_cmp_epu64_mask(
	        valid, _mm512_cvtepu32_epi64(_mm256_sub_epi32(b, _mm256_set1_epi32(0x00800000))),
	        _mm512_set1_epi64(0x7f800000 - 0x00800000), _MM_CMPINT_LT);
	const __mmask8 zero = _mm512_mask_cmp_pd_mask(valid, g, _mm512_setzero_pd(), _CMP_EQ_OQ);
	__m256i e32, k32, mb;
	__m512d e, k2, lnc, inv_c, c, r, p, ln, s;

	if ((pos | zero) != valid) {
		*ok = 0;
		return _mm512_setzero_pd();
	}
	e32 = _mm256_sub_epi32(_mm256_srli_epi32(b, 23), _mm256_set1_epi32(127));
	k32 = _mm256_and_si256(_mm256_srli_epi32(b, 23 - RX_TPS_LN_BITS),
	                       _mm256_set1_epi32(RX_TPS_LN_TAB - 1));
	mb = _mm256_or_si256(_mm256_and_si256(b, _mm256_set1_epi32(0x7fffff)),
	                     _mm256_set1_epi32(0x3f800000));
	k2 = _mm512_cvtepi32_pd(k32);
	/* Table entries 2k and 2k + 1; lanes outside pos read entry 0. */
	k32 = _mm256_maskz_mov_epi32(pos, _mm256_slli_epi32(k32, 1));
	lnc = _mm512_i32gather_pd(k32, m->ln_tab, 8);
	inv_c = _mm512_i32gather_pd(_mm256_add_epi32(k32, _mm256_set1_epi32(1)), m->ln_tab, 8);
	/* c_k = 1 + k/4096, exact; r as the reference computes it. */
	c = _mm512_add_pd(_mm512_set1_pd(1.0),
	                  _mm512_mul_pd(k2, _mm512_set1_pd(1.0 / RX_TPS_LN_TAB)));
	r = _mm512_mul_pd(_mm512_sub_pd(_mm512_cvtps_pd(_mm256_castsi256_ps(mb)), c), inv_c);
	p = _mm512_sub_pd(_mm512_set1_pd(0.25), _mm512_mul_pd(r, _mm512_set1_pd(0.2)));
	p = _mm512_sub_pd(_mm512_set1_pd(1.0 / 3), _mm512_mul_pd(r, p));
	p = _mm512_sub_pd(_mm512_set1_pd(0.5), _mm512_mul_pd(r, p));
	p = _mm512_sub_pd(_mm512_set1_pd(1.0), _mm512_mul_pd(r, p));
	e = _mm512_cvtepi32_pd(e32);
	ln = _mm512_add_pd(
	        _mm512_add_pd(_mm512_mul_pd(e, _mm512_set1_pd(0.69314718055994530942)), lnc),
	        _mm512_mul_pd(r, p));
	s = _mm512_mul_pd(g, _mm512_set1_pd(m->inv_l));
	return _mm512_maskz_mul_pd(pos, _mm512_mul_pd(s, s),
	                           _mm512_add_pd(ln, _mm512_set1_pd(ln_inv_l)));
}

__attribute__((target("avx512f,avx512vl"))) void rx_tps_eval_avx512(const struct rx_tps_model *m,
                                                                    const struct rx_tps_job *job,
                                                                    const double *wu,
                                                                    const double *wv)
{
	const size_t n = (size_t)m->n;
	const double ln_inv_l = log(m->inv_l);

	for (size_t i = 0; i < job->n_x; i++) {
		const double *x = job->x + 3 * i;
		const float *g = job->gamma + i * n;
		__m512d su = _mm512_setzero_pd(), sv = _mm512_setzero_pd();
		double a[2];
		int ok = 1;

		for (size_t j = 0; j < n && ok; j += 8) {
			const __mmask8 valid = n - j >= 8 ? 0xff : (__mmask8)((1u << (n - j)) - 1);
			__m512d k = kappa8(m, _mm256_maskz_loadu_ps(valid, g + j), valid, ln_inv_l,
			                   &ok);
			su = _mm512_add_pd(su,
			                   _mm512_mul_pd(k, _mm512_maskz_loadu_pd(valid, wu + j)));
			sv = _mm512_add_pd(sv,
			                   _mm512_mul_pd(k, _mm512_maskz_loadu_pd(valid, wv + j)));
		}
		if (!ok) {
			struct rx_tps_job row = {1, x, g, job->out + 2 * i};
			rx_tps_eval_ref(m, &row);
			continue;
		}
		rx_tps_affine(m, x, a);
		job->out[2 * i] = a[0] + _mm512_reduce_add_pd(su);
		job->out[2 * i + 1] = a[1] + _mm512_reduce_add_pd(sv);
	}
}
#else
int rx_tps_have_avx512(void)
{
	return 0;
}

void rx_tps_eval_avx512(const struct rx_tps_model *m, const struct rx_tps_job *job,
                        const double *wu, const double *wv)
{
	(void)wu, (void)wv;
	rx_tps_eval_ref(m, job);
}
#endif
