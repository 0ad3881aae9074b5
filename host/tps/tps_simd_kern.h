/* The spline's rows (tps_simd.c includes this once per instruction set; no
 * include guard): the reference's logarithm (the same table and series,
 * tps.c) in vector form, eight distances of a row a block, written once for
 * every vector width (GCC's generic vectors are lowered for the target of
 * the function they are written in, so the body is not shared as an inline
 * function).
 *
 * Defined by the includer: TK_SFX (the names' suffix), TK_TARGET (the target
 * attribute), TK_W (doubles a vector: 8, 4, 2), TK_GATHER(tab, idx) (the
 * doubles tab[idx] for a vector of int64 indices).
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
typedef int32_t TK(vi32) __attribute__((vector_size(4 * TK_W)));
typedef float TK(vf) __attribute__((vector_size(4 * TK_W)));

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

/* Adds κ(g_j) w_j for the 8 distances g and weights wu, wv to su, sv;
 * 0 when one is not a positive normal float or zero (subnormal, negative,
 * NaN, infinite: the reference takes the row). */
TK_TARGET static inline __attribute__((always_inline)) int
TK(block)(const struct rx_tps_model *m, const float *g, const double *wu, const double *wv,
          double ln_inv_l, TK(vd) su[TK_N], TK(vd) sv[TK_N])
{
	float gf[8];
	uint32_t b[8];
	unsigned bad = 0;

	memcpy(gf, g, sizeof(gf));
	memcpy(b, gf, sizeof(b));
	/* Positive normal floats: bits in [0x00800000, 0x7f800000) (unsigned,
	 * after subtracting the low end); zero: +0 or −0. */
	for (int l = 0; l < 8; l++)
		bad |= (unsigned)(b[l] - 0x00800000u >= 0x7f800000u - 0x00800000u &&
		                  (b[l] & 0x7fffffffu) != 0);
	if (bad)
		return 0;
	for (int q = 0; q < TK_N; q++) {
		TK(vi32) bq, e32, k32, pos;
		TK(vf) fq, mf;
		TK(vd) gd, e, k2, lnc, inv_c, c, r, p, ln, s, k, u, v;
		TK(vi) ki;

		memcpy(&bq, b + q * TK_W, sizeof(bq));
		memcpy(&fq, gf + q * TK_W, sizeof(fq));
		pos = (TK(vi32))((bq & 0x7fffffff) != 0);
		e32 = (TK(vi32))((bq >> 23) & 0xff) - 127;
		k32 = (TK(vi32))(bq >> (23 - RX_TPS_LN_BITS)) & (RX_TPS_LN_TAB - 1);
		{
			TK(vi32) mb = (bq & 0x7fffff) | 0x3f800000;
			memcpy(&mf, &mb, sizeof(mf));
		}
		gd = __builtin_convertvector(fq, TK(vd));
		k2 = __builtin_convertvector(k32, TK(vd));
		/* Table entries 2k and 2k + 1; zero lanes read entry 0. */
		ki = __builtin_convertvector(k32 & pos, TK(vi)) * 2;
		lnc = TK_GATHER(m->ln_tab, ki);
		inv_c = TK_GATHER(m->ln_tab, ki + 1);
		/* c_k = 1 + k/4096, exact; r as the reference computes it. */
		c = TK(splat)(1.0) + k2 * TK(splat)(1.0 / RX_TPS_LN_TAB);
		r = (__builtin_convertvector(mf, TK(vd)) - c) * inv_c;
		p = TK(splat)(0.25) - r * TK(splat)(0.2);
		p = TK(splat)(1.0 / 3) - r * p;
		p = TK(splat)(0.5) - r * p;
		p = TK(splat)(1.0) - r * p;
		e = __builtin_convertvector(e32, TK(vd));
		ln = (e * TK(splat)(0.69314718055994530942) + lnc) + r * p;
		s = gd * TK(splat)(m->inv_l);
		k = (TK(vd))((TK(vi))((s * s) * (ln + TK(splat)(ln_inv_l))) &
		             __builtin_convertvector(pos, TK(vi)));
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
