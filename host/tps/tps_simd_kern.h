/* The spline's rows (tps_simd.c includes this once per instruction set; no
 * include guard): the reference's logarithm (the same table and series,
 * tps.c) in vector form, eight distances of a row a block, written once for
 * every vector width (GCC's generic vectors are lowered for the target of
 * the function they are written in, so the body is not shared as an inline
 * function).
 *
 * Defined by the includer: TK_SFX (the names' suffix), TK_TARGET (the target
 * attribute), TK_W (doubles a vector: 8, 4, 2), TK_GATHER(tab, idx) (the
 * doubles tab[idx] for a vector of int64 indices); optionally TK_F2D,
 * TK_I2D, TK_I2Q(v, q) (lanes q·W.. of an 8-lane float or int32 vector as
 * doubles or int64: the target's conversions), TK_PAIRS(tab, idx, a, b)
 * (a = tab[idx], b = tab[idx + 1] by another route than two gathers).
 *
 * No fused operation and 8 lane sums a block added in one fixed order: every
 * level gives the same bits, and differs from the reference's in-order sum
 * by rounding only (~1e-16 relative; test 401). */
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

TK_TARGET static inline __attribute__((always_inline)) TK(vd)
        TK(gather_any)(const double *tab, TK(vi) idx)
{
	TK(vd) v;

	for (int l = 0; l < TK_W; l++)
		v[l] = tab[idx[l]];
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

/* Adds κ(g_j) w_j for the 8 distances g and weights wu, wv to su, sv;
 * 0 when one is not a positive normal float or zero (subnormal, negative,
 * NaN, infinite: the reference takes the row). The bit work on all 8
 * lanes at once, the doubles W at a time. */
TK_TARGET static inline __attribute__((always_inline)) int
TK(block)(const struct rx_tps_model *m, const float *g, const double *wu, const double *wv,
          double ln_inv_l, TK(vd) su[TK_N], TK(vd) sv[TK_N])
{
	TK(vf8) gf, mf;
	TK(vi8) b, pos, bad, e32, k32, mb, ki;
	int any = 0;

	memcpy(&gf, g, sizeof(gf));
	memcpy(&b, g, sizeof(b));
	/* Positive normal floats: bits in [0x00800000, 0x7f800000) (unsigned,
	 * after subtracting the low end); zero: +0 or −0. */
	pos = (TK(vi8))((b & 0x7fffffff) != 0);
	/* unsigned: a negative float's bits minus the low end would overflow int32 */
	bad = (TK(vi8))((TK(vu8))b - 0x00800000u >= 0x7f800000u - 0x00800000u) & pos;
	for (int l = 0; l < 8; l++)
		any |= bad[l];
	if (any)
		return 0;
	e32 = ((b >> 23) & 0xff) - 127;
	k32 = (b >> (23 - RX_TPS_LN_BITS)) & (RX_TPS_LN_TAB - 1);
	mb = (b & 0x7fffff) | 0x3f800000;
	memcpy(&mf, &mb, sizeof(mf));
	/* Table entries 2k and 2k + 1; zero lanes read entry 0. */
	ki = (k32 & pos) * 2;
	TK_UNROLL
	for (int q = 0; q < TK_N; q++) {
		const TK(vi) kq = TK_I2Q(ki, q);
#ifdef TK_PAIRS
		TK(vd) lnc, inv_c;
		TK_PAIRS(m->ln_tab, kq, lnc, inv_c);
#else
		const TK(vd) lnc = TK_GATHER(m->ln_tab, kq), inv_c = TK_GATHER(m->ln_tab, kq + 1);
#endif
		/* c_k = 1 + k/4096, exact; r as the reference computes it. */
		const TK(vd) c = TK(splat)(1.0) + TK_I2D(k32, q) * TK(splat)(1.0 / RX_TPS_LN_TAB);
		const TK(vd) r = (TK_F2D(mf, q) - c) * inv_c;
		const TK(vd) s = TK_F2D(gf, q) * TK(splat)(m->inv_l);
		TK(vd) p, ln, k, u, v;

		p = TK(splat)(0.25) - r * TK(splat)(0.2);
		p = TK(splat)(1.0 / 3) - r * p;
		p = TK(splat)(0.5) - r * p;
		p = TK(splat)(1.0) - r * p;
		ln = (TK_I2D(e32, q) * TK(splat)(0.69314718055994530942) + lnc) + r * p;
		k = (TK(vd))((TK(vi))((s * s) * (ln + TK(splat)(ln_inv_l))) & TK_I2Q(pos, q));
		memcpy(&u, wu + q * TK_W, sizeof(u));
		memcpy(&v, wv + q * TK_W, sizeof(v));
		su[q] += k * u;
		sv[q] += k * v;
	}
	return 1;
}

TK_TARGET static inline __attribute__((always_inline)) double TK(hsum8)(const TK(vd) v[TK_N])
{
	double l[8];

	memcpy(l, v, sizeof(l));
	return ((l[0] + l[1]) + (l[2] + l[3])) + ((l[4] + l[5]) + (l[6] + l[7]));
}

/* The rows of job, wu, wv the u and v columns of m->w (n each). */
TK_TARGET static void TK(rx_tps_rows)(const struct rx_tps_model *m, const struct rx_tps_job *job,
                                      const double *wu, const double *wv)
{
	const size_t n = (size_t)m->n;
	const double ln_inv_l = log(m->inv_l);

	for (size_t i = 0; i < job->n_x; i++) {
		const double *x = job->x + 3 * i;
		const float *g = job->gamma + i * n;
		TK(vd) su[TK_N], sv[TK_N];
		double a[2];
		int ok = 1;

		for (int q = 0; q < TK_N; q++)
			su[q] = sv[q] = TK(splat)(0.0);
		size_t j = 0;
		for (; j + 8 <= n && ok; j += 8)
			ok = TK(block)(m, g + j, wu + j, wv + j, ln_inv_l, su, sv);
		if (j < n && ok) {
			/* The tail: zero distances and weights beyond n. */
			float gt[8] = {0};
			double ut[8] = {0}, vt[8] = {0};
			memcpy(gt, g + j, (n - j) * sizeof(float));
			memcpy(ut, wu + j, (n - j) * sizeof(double));
			memcpy(vt, wv + j, (n - j) * sizeof(double));
			ok = TK(block)(m, gt, ut, vt, ln_inv_l, su, sv);
		}
		if (!ok) {
			struct rx_tps_job row = {1, x, g, job->out + 2 * i};
			rx_tps_eval_ref(m, &row);
			continue;
		}
		rx_tps_affine(m, x, a);
		job->out[2 * i] = a[0] + TK(hsum8)(su);
		job->out[2 * i + 1] = a[1] + TK(hsum8)(sv);
	}
}

#undef TK_N
#undef TK
#undef TK_CAT
#undef TK_CAT2
#undef TK_SFX
#undef TK_TARGET
#undef TK_W
#undef TK_GATHER
#undef TK_PAIRS
#undef TK_F2D
#undef TK_I2D
#undef TK_I2Q
#undef TK_UNROLL
