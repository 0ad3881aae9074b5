/* The spline's rows (tps_simd.c includes this once per instruction set; no
 * include guard): κ and the weighted sums of the reference (tps.c), eight
 * distances of a row a block, written once for every vector width (GCC's
 * generic vectors are lowered for the target of the function they are
 * written in, so the body is not shared as an inline function).
 *
 * Defined by the includer: TK_SFX (the names' suffix), TK_TARGET (the target
 * attribute), TK_W (doubles a vector: 8, 4, 2), TK_FMA(a, b, c) (a·b + c,
 * fused where the target has it); optionally TK_F2D, TK_I2D, TK_I2Q(v, q)
 * (lanes q·W.. of an 8-lane float or int32 vector as doubles or int64: the
 * target's conversions).
 *
 * The same operations and 8 lane sums a row added in one fixed order at
 * every level: the fused levels (AVX-512, AVX2, NEON) give the same bits,
 * SSE2 (no FMA) differs from them by rounding, and all differ from the
 * reference by rounding only (their logarithm is another one, below;
 * ~1e-16 relative; test 401). */
#define TK_CAT2(a, b) a##_##b
#define TK_CAT(a, b)  TK_CAT2(a, b)
#define TK(name)      TK_CAT(name, TK_SFX)
#define TK_N          (8 / TK_W)

typedef double TK(vd) __attribute__((vector_size(8 * TK_W)));
typedef int64_t TK(vi) __attribute__((vector_size(8 * TK_W)));
typedef int32_t TK(vi8) __attribute__((vector_size(32)));
typedef uint32_t TK(vu8) __attribute__((vector_size(32)));
typedef float TK(vf8) __attribute__((vector_size(32)));
/* The block's vectors unrolled, so that their sums stay in registers. */
#define TK_UNROLL _Pragma("GCC unroll 8")

TK_TARGET static inline __attribute__((always_inline)) TK(vd) TK(splat)(double x)
{
	TK(vd) v;

	for (int l = 0; l < TK_W; l++)
		v[l] = x;
	return v;
}

/* Lanes q·W.. of an 8-lane vector as W doubles or int64 (TK_F2D, TK_I2D,
 * TK_I2Q), unless the includer has a target's conversion. */
#ifndef TK_F2D
#define TK_F2D(v, q) TK(lanes_f)((v), (q))
#define TK_I2D(v, q) TK(lanes_i)((v), (q))
#define TK_I2Q(v, q) TK(lanes_q)((v), (q))
#endif

TK_TARGET static inline __attribute__((always_inline)) TK(vd) TK(lanes_f)(TK(vf8) v, int q)
{
	TK(vd) r;

	for (int l = 0; l < TK_W; l++)
		r[l] = (double)v[q * TK_W + l];
	return r;
}

TK_TARGET static inline __attribute__((always_inline)) TK(vd) TK(lanes_i)(TK(vi8) v, int q)
{
	TK(vd) r;

	for (int l = 0; l < TK_W; l++)
		r[l] = (double)v[q * TK_W + l];
	return r;
}

TK_TARGET static inline __attribute__((always_inline)) TK(vi) TK(lanes_q)(TK(vi8) v, int q)
{
	TK(vi) r;

	for (int l = 0; l < TK_W; l++)
		r[l] = v[q * TK_W + l];
	return r;
}

/* κ(g_j) of the 8 distances g into kout (8 doubles); 0 when one is not a
 * positive normal float or zero (subnormal, negative,
 * NaN, infinite: the reference takes the row). The bit work on all 8
 * lanes at once, the doubles W at a time.
 *
 * ln g without a table: the reference's 4096-pair table (64 KB, more than
 * L1) costs a gather or four scalar loads per four lanes. Instead fdlibm's
 * log (e_log.c) in its short form: g = 2^e · z with z in [√½, √2) from the
 * bits (z a float, so f = z − 1 is exact), s = f / (2 + f), ln z = 2 atanh
 * s = s (2 + R(s²)) with fdlibm's minimax R (|error| < 2^-58.45 over the
 * range). Without fdlibm's f − f²/2 split the result is a few ulp, as the
 * reference's is: the two differ by rounding (~1e-16 of a term; test 401
 * holds every level to 1e-13 of the largest |W|). */
TK_TARGET static inline __attribute__((always_inline)) int
TK(block)(const struct rx_tps_model *m, const float *g, double ln_inv_l, double *kout)
{
	TK(vf8) gf, zf, ff;
	TK(vi8) b, pos, bad, ix, e32, zb;
	uint64_t any[4];

	memcpy(&gf, g, sizeof(gf));
	memcpy(&b, g, sizeof(b));
	/* Positive normal floats: bits in [0x00800000, 0x7f800000) (unsigned,
	 * after subtracting the low end); zero: +0 or −0. */
	pos = (TK(vi8))((b & 0x7fffffff) != 0);
	/* unsigned: a negative float's bits minus the low end would overflow int32 */
	bad = (TK(vi8))((TK(vu8))b - 0x00800000u >= 0x7f800000u - 0x00800000u) & pos;
	/* Four 64-bit words, not eight lane extracts: those cost a tenth
	 * of the block. */
	memcpy(any, &bad, sizeof(any));
	if (any[0] | any[1] | any[2] | any[3])
		return 0;
	/* z = g / 2^e in [√½, √2): the bits less those of √½ (0x3f3504f3)
	 * give e in their exponent field (arithmetic shift: e may be < 0) and
	 * z's mantissa below it. Zero lanes give some z in range. */
	ix = (TK(vi8))((TK(vu8))b - 0x3f3504f3u); /* unsigned: −0's bits would overflow */
	e32 = ix >> 23;
	zb = (ix & 0x007fffff) + 0x3f3504f3;
	memcpy(&zf, &zb, sizeof(zf));
	ff = zf - 1.0f; /* exact (Sterbenz: z in [½, 2]) */
	TK_UNROLL
	for (int q = 0; q < TK_N; q++) {
		const TK(vd) f = TK_F2D(ff, q);
		const TK(vd) s = f / (TK(splat)(2.0) + f), z = s * s, w = z * z;
		/* R(z) = Lg1 z + … + Lg7 z^7 in two halves (odd and even powers
		 * of w) for a shorter chain than Horner's. */
		const TK(vd) t1 = w * TK_FMA(w,
		                             TK_FMA(w, TK(splat)(1.531383769920937332e-01),
		                                    TK(splat)(2.222219843214978396e-01)),
		                             TK(splat)(3.999999999940941908e-01));
		const TK(vd) t2 = z * TK_FMA(w,
		                             TK_FMA(w,
		                                    TK_FMA(w, TK(splat)(1.479819860511658591e-01),
		                                           TK(splat)(1.818357216161805012e-01)),
		                                    TK(splat)(2.857142874366239149e-01)),
		                             TK(splat)(6.666666666666735130e-01));
		const TK(vd) sg = TK_F2D(gf, q) * TK(splat)(m->inv_l);
		/* ln g − ln L = e ln 2 + ln z − ln L, ln z = 2 atanh s = s (2 + R) */
		const TK(vd) ln = TK_FMA(s, TK(splat)(2.0) + (t1 + t2),
		                         TK_FMA(TK_I2D(e32, q), TK(splat)(0.69314718055994530942),
		                                TK(splat)(ln_inv_l)));
		/* A zero lane: sg 0 and ln finite (z in range), so κ is 0
		 * without a mask. */
		const TK(vd) k = (sg * sg) * ln;

		memcpy(kout + q * TK_W, &k, sizeof(k));
	}
	return 1;
}

TK_TARGET static inline __attribute__((always_inline)) double TK(hsum8)(const TK(vd) v[TK_N])
{
	double l[8];

	memcpy(l, v, sizeof(l));
	return ((l[0] + l[1]) + (l[2] + l[3])) + ((l[4] + l[5]) + (l[6] + l[7]));
}

/* Σ_j k_j u_j and Σ_j k_j v_j over nb blocks of 8, lane l summing the j ≡ l
 * (mod 8) in order. */
TK_TARGET static inline __attribute__((always_inline)) void
TK(dot2)(const double *k, const double *wu, const double *wv, size_t nb, double out[2])
{
	TK(vd) su[TK_N], sv[TK_N];

	for (int q = 0; q < TK_N; q++)
		su[q] = sv[q] = TK(splat)(0.0);
	for (size_t b = 0; b < nb; b++)
		TK_UNROLL
	for (int q = 0; q < TK_N; q++) {
		const size_t o = 8 * b + (size_t)(q * TK_W);
		TK(vd) kv, u, v;
		memcpy(&kv, k + o, sizeof(kv));
		memcpy(&u, wu + o, sizeof(u));
		memcpy(&v, wv + o, sizeof(v));
		su[q] += kv * u;
		sv[q] += kv * v;
	}
	out[0] = TK(hsum8)(su);
	out[1] = TK(hsum8)(sv);
}

/* The rows of job, wu, wv the u and v columns of m->w (n each, zero from n
 * to the next multiple of 8). A row's κ first, into a buffer, then its two
 * sums: accumulating in the κ loop left too few registers for the sums,
 * which went to the stack (a store and a reload in every block's chain of
 * adds: about half the AVX2 rows' time). */
TK_TARGET static void TK(rx_tps_rows)(const struct rx_tps_model *m, const struct rx_tps_job *job,
                                      const double *wu, const double *wv)
{
	const size_t n = (size_t)m->n, nb = (n + 7) / 8;
	const double ln_inv_l = log(m->inv_l);
	double *kb = rx_malloc_array(8 * nb, sizeof(double));

	if (!kb) {
		rx_tps_eval_ref(m, job);
		return;
	}
	for (size_t i = 0; i < job->n_x; i++) {
		const double *x = job->x + 3 * i;
		const float *g = job->gamma + i * n;
		double a[2], s[2];
		int ok = 1;
		size_t j = 0;

		for (; j + 8 <= n && ok; j += 8)
			ok = TK(block)(m, g + j, ln_inv_l, kb + j);
		if (j < n && ok) {
			/* The tail: zero distances beyond n (κ 0, weights 0). */
			float gt[8] = {0};
			memcpy(gt, g + j, (n - j) * sizeof(float));
			ok = TK(block)(m, gt, ln_inv_l, kb + j);
		}
		if (!ok) {
			struct rx_tps_job row = {1, x, g, job->out + 2 * i};
			rx_tps_eval_ref(m, &row);
			continue;
		}
		TK(dot2)(kb, wu, wv, nb, s);
		rx_tps_affine(m, x, a);
		job->out[2 * i] = a[0] + s[0];
		job->out[2 * i + 1] = a[1] + s[1];
	}
	free(kb);
}

#undef TK_N
#undef TK
#undef TK_CAT
#undef TK_CAT2
#undef TK_SFX
#undef TK_TARGET
#undef TK_W
#undef TK_FMA
#undef TK_F2D
#undef TK_I2D
#undef TK_I2Q
#undef TK_UNROLL
