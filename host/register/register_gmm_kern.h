/* The vector kernels of the registration (register_simd.c includes this
 * once per instruction set; no include guard): the Gaussian sums of
 * register_impl.h by blocks of 8 points and the K products, written once for
 * every vector width. GCC's generic vectors are lowered for the target of
 * the function they are written in, so the bodies cannot be inline functions
 * shared by the targets.
 *
 * Defined by the includer: GK_SFX (the names' suffix), GK_TARGET (the target
 * attribute), GK_W (doubles a vector: 8, 4, 2; a block of 8 is 8 / GK_W
 * vectors), GK_FMA(a, b, c) (a·b + c, fused where the target has it),
 * GK_LOOKUP(tbl, idx) (the 16-entry table at lanes idx, 0..15), GK_KROWS
 * (rows of K a pass: as many as the registers hold).
 *
 * Every level keeps 8 partial sums a block lane (lane l sums the points
 * j ≡ l mod 8, in order) added in one fixed order at the end, and computes
 * the exp by the same operations: the fused levels (AVX-512, AVX2, NEON)
 * give the same bits; SSE2 (no FMA) differs from them by rounding. */
#define GK_CAT2(a, b) a##_##b
#define GK_CAT(a, b)  GK_CAT2(a, b)
#define GK(name)      GK_CAT(name, GK_SFX)
#define GK_N          (8 / GK_W)
/* The block's vectors unrolled, so that their sums stay in registers. */
#define GK_UNROLL _Pragma("GCC unroll 8")

typedef double GK(vd) __attribute__((vector_size(8 * GK_W)));
typedef int64_t GK(vi) __attribute__((vector_size(8 * GK_W)));
typedef uint64_t GK(vu) __attribute__((vector_size(8 * GK_W)));

GK_TARGET static inline __attribute__((always_inline)) GK(vd) GK(ld)(const double *p)
{
	GK(vd) v;

	memcpy(&v, p, sizeof(v));
	return v;
}

GK_TARGET static inline __attribute__((always_inline)) void GK(st)(double *p, GK(vd) v)
{
	memcpy(p, &v, sizeof(v));
}

GK_TARGET static inline __attribute__((always_inline)) GK(vd) GK(splat)(double x)
{
	GK(vd) v;

	for (int l = 0; l < GK_W; l++)
		v[l] = x;
	return v;
}

/* The table at lanes idx, one lane at a time (a level without a permute or
 * gather that takes 16 entries). */
GK_TARGET static inline __attribute__((always_inline)) GK(vd)
        GK(lookup)(const double *tbl, GK(vi) idx)
{
	GK(vd) v;

	for (int l = 0; l < GK_W; l++)
		v[l] = tbl[idx[l]];
	return v;
}

/* Lanes of a where m is set, else b (m: all ones or zero per lane). */
GK_TARGET static inline __attribute__((always_inline)) GK(vd) GK(sel)(GK(vi) m, GK(vd) a, GK(vd) b)
{
	return (GK(vd))(((GK(vi))a & m) | ((GK(vi))b & ~m));
}

/* The max of a and b, b where either is NaN (as maxpd: GK_MAX, where the
 * includer gives it, is that instruction). */
GK_TARGET static inline __attribute__((always_inline)) GK(vd) GK(max)(GK(vd) a, GK(vd) b)
{
#ifdef GK_MAX
	return GK_MAX(a, b);
#else
	return GK(sel)(a > b, a, b);
#endif
}

/*
 * G = exp(−d²/σ²) for one point against a vector of lanes, masked by valid.
 * k = round(16 x / ln 2) (1.5·2^52 added, fused: its low mantissa bits are
 * then k),
 * r = x − k ln2/16 (ln 2 in two parts, exact to ~1e-19), |r| <= ln2/32;
 * e^r by Taylor to r^7 (truncation (ln2/32)^8 / 8! ≈ 1.2e-18 relative),
 * times 2^((k mod 16)/16) from the table and 2^floor(k/16) built in the
 * exponent bits (exact: no subnormal for x >= −700). ≈ 2 ulp. Lanes beyond
 * the cut-off (x < −cut, cut <= 700: RX_GMM_CUTOFF, or CPD's; a NaN is kept, so a diverged point
 * poisons its sums as exp(NaN) does in the reference) and invalid lanes give 0.
 */
struct GK(gc) {
	GK(vd) ninv, nt16, nl16hi, nl16lo, magic, cut;
	const double *tbl;
};

GK_TARGET static inline __attribute__((always_inline)) struct GK(gc)
        GK(consts)(double inv_s2, double cut, const double *tbl)
{
	struct GK(gc) c;

	c.ninv = GK(splat)(-inv_s2);
	c.nt16 = GK(splat)(-inv_s2 * (16.0 * 1.4426950408889634));
	/* −ln2/16, so that r needs no −k (fma(−k, a, x) = fma(k, −a, x)). */
	c.nl16hi = GK(splat)(-6.93147180369123816490e-01 / 16);
	c.nl16lo = GK(splat)(-1.90821492927058770002e-10 / 16);
	c.magic = GK(splat)(6755399441055744.0); /* 1.5 · 2^52 */
	c.cut = GK(splat)(-cut);
	c.tbl = tbl;
	return c;
}

GK_TARGET static inline __attribute__((always_inline)) GK(vd)
        GK(gauss)(const struct GK(gc) * c, GK(vd) dx, GK(vd) dy, GK(vi) valid)
{
	const GK(vd) d2 = GK_FMA(dx, dx, dy * dy);
	const GK(vd) x = d2 * c->ninv;
	const GK(vd) t = GK_FMA(d2, c->nt16, c->magic);
	const GK(vd) k = t - c->magic;
	const GK(vd) r = GK_FMA(k, c->nl16lo, GK_FMA(k, c->nl16hi, x));
	/* t's bits are those of 1.5·2^52 plus k: bits 0..3 are k mod 16, bits
	 * 4..15 floor(k / 16) mod 2^12; shifted into the exponent field of the
	 * table's entry (mod 2^64), that is 2^((k mod 16)/16) · 2^floor(k/16)
	 * in one integer add (exact: a power of two, no subnormal in range). */
	const GK(vu) tb = (GK(vu))t;
	const GK(vi) keep = ~(GK(vi))(x < c->cut) & valid;
	GK(vd) p = GK(splat)(1.0 / 5040.0);

	p = GK_FMA(p, r, GK(splat)(1.0 / 720.0));
	p = GK_FMA(p, r, GK(splat)(1.0 / 120.0));
	p = GK_FMA(p, r, GK(splat)(1.0 / 24.0));
	p = GK_FMA(p, r, GK(splat)(1.0 / 6.0));
	p = GK_FMA(p, r, GK(splat)(0.5));
	p = GK_FMA(p, r, GK(splat)(1.0));
	p = GK_FMA(p, r, GK(splat)(1.0));
	p = p * (GK(vd))((GK(vu))GK_LOOKUP(c->tbl, (GK(vi))(tb & 15)) + ((tb >> 4) << 52));
	return (GK(vd))((GK(vi))p & keep);
}

/* The lanes' masks of s's blocks, made once per call: vm[0] every lane,
 * vm[1] those set in last (the final block; vm[b + 1 == nb]). Built in the
 * loop, the masks went through the stack as two halves read back whole at
 * AVX-512: a failed store forwarding per block, 1.6x the pairs' time. */
GK_TARGET static inline __attribute__((always_inline)) void GK(masks)(const struct rx_gmm_set *s,
                                                                      GK(vi) vm[2][GK_N])
{
	for (int q = 0; q < GK_N; q++)
		for (int l = 0; l < GK_W; l++) {
			vm[0][q][l] = -1;
			vm[1][q][l] = -(int64_t)((s->last >> (q * GK_W + l)) & 1);
		}
}

#ifndef GK_MOVEMASK
/* Bit l set where lane l of m is set (m: all ones or zero per lane); the
 * includer may give the target's instruction. */
GK_TARGET static inline __attribute__((always_inline)) unsigned GK(movemask)(GK(vi) m)
{
	unsigned bits = 0;

	for (int l = 0; l < GK_W; l++)
		bits |= (unsigned)(m[l] != 0) << l;
	return bits;
}
#define GK_MOVEMASK(m) GK(movemask)(m)
#define GK_MOVEMASK_GENERIC
#endif

/* The blocks of s from first on whose boxes are not wholly beyond the
 * cut-off of (ax, ay), as bits (block b: bit b % 64 of near[b / 64]), eight
 * boxes a step: a scalar test per block cost as much as the pairs. The
 * margin covers the box test's rounding against the lanes' (fma): a skipped
 * block's lanes would all have been masked. A NaN point is near every block
 * (ordered compare), so it still poisons its sums. */
GK_TARGET static void GK(near_blocks)(const struct rx_gmm_set *s, size_t first, double ax,
                                      double ay, double inv_s2, double cut_off,
                                      unsigned long long *near)
{
	const GK(vd) vax = GK(splat)(ax), vay = GK(splat)(ay), zero = GK(splat)(0.0);
	const GK(vd) vinv = GK(splat)(inv_s2), cut = GK(splat)(cut_off * (1 + 1e-9));

	for (size_t g = first / 8; 8 * g < s->nb; g++) {
		unsigned bits = 0;
		for (int q = 0; q < GK_N; q++) {
			const size_t o = 8 * g + (size_t)(q * GK_W);
			GK(vd)
			ex = GK(max)(GK(max)(GK(ld)(s->bx0 + o) - vax, vax - GK(ld)(s->bx1 + o)),
			             zero);
			GK(vd)
			ey = GK(max)(GK(max)(GK(ld)(s->by0 + o) - vay, vay - GK(ld)(s->by1 + o)),
			             zero);
			GK(vi) far = (ex * ex + ey * ey) * vinv > cut;
			bits |= (~GK_MOVEMASK(far) & ((1u << GK_W) - 1)) << (q * GK_W);
		}
		if (8 * g < first)
			bits &= 0xffu << (first - 8 * g);
		if (8 * g + 8 > s->nb) /* the boxes past the last block are padding */
			bits &= 0xffu >> (8 * g + 8 - s->nb);
		/* Words from first's on are written (the callers read no other):
		 * no memset call, with its vzeroupper, per point. */
		if (g % 8 == 0 || g == first / 8)
			near[g / 8] = 0;
		near[g / 8] |= (unsigned long long)bits << (8 * (g % 8));
	}
}

GK_TARGET static inline __attribute__((always_inline)) double GK(hsum8)(const GK(vd) v[GK_N])
{
	double l[8];

	for (int q = 0; q < GK_N; q++)
		GK(st)(l + q * GK_W, v[q]);
	return ((l[0] + l[1]) + (l[2] + l[3])) + ((l[4] + l[5]) + (l[6] + l[7]));
}

/* One point against all of y's near blocks: out = Σ G, Σ (a − y) G. */
GK_TARGET static void GK(cross)(double ax, double ay, const struct rx_gmm_set *y, double inv_s2,
                                const double *tbl, double out[3])
{
	const struct GK(gc) c = GK(consts)(inv_s2, RX_GMM_CUTOFF, tbl);
	const GK(vd) vax = GK(splat)(ax), vay = GK(splat)(ay);
	GK(vd) vs[GK_N], vx[GK_N], vy[GK_N];
	GK(vi) vm[2][GK_N];
	unsigned long long near[RX_REGISTER_MAX_POINTS / 8 / 64];

	for (int q = 0; q < GK_N; q++)
		vs[q] = vx[q] = vy[q] = GK(splat)(0.0);
	GK(masks)(y, vm);
	GK(near_blocks)(y, 0, ax, ay, inv_s2, RX_GMM_CUTOFF, near);
	for (size_t w = 0; 64 * w < y->nb; w++)
		for (unsigned long long bits = near[w]; bits; bits &= bits - 1) {
			const size_t b = 64 * w + (size_t)__builtin_ctzll(bits);
			const GK(vi) *valid = vm[b + 1 == y->nb];
			GK_UNROLL
			for (int q = 0; q < GK_N; q++) {
				const size_t o = 8 * b + (size_t)(q * GK_W);
				GK(vd) dx = vax - GK(ld)(y->x + o), dy = vay - GK(ld)(y->y + o);
				GK(vd) g = GK(gauss)(&c, dx, dy, valid[q]);
				vs[q] += g;
				vx[q] = GK_FMA(dx, g, vx[q]);
				vy[q] = GK_FMA(dy, g, vy[q]);
			}
		}
	out[0] = GK(hsum8)(vs);
	out[1] = GK(hsum8)(vx);
	out[2] = GK(hsum8)(vy);
}

/* The self term once per pair: row point a of block bi takes blocks k > bi
 * as lanes, adds them to its own sums and to k's column sums (col, 24
 * doubles a block: sums, x, y of its 8 points); block bi itself whole. */
GK_TARGET static void GK(self)(double ax, double ay, const struct rx_gmm_set *t, size_t bi,
                               double inv_s2, const double *tbl, double *col, double row[3])
{
	const struct GK(gc) c = GK(consts)(inv_s2, RX_GMM_CUTOFF, tbl);
	const GK(vd) vax = GK(splat)(ax), vay = GK(splat)(ay);
	GK(vd) vs[GK_N], vx[GK_N], vy[GK_N];
	GK(vi) vm[2][GK_N];
	unsigned long long near[RX_REGISTER_MAX_POINTS / 8 / 64];

	for (int q = 0; q < GK_N; q++)
		vs[q] = vx[q] = vy[q] = GK(splat)(0.0);
	GK(masks)(t, vm);
	GK(near_blocks)(t, bi, ax, ay, inv_s2, RX_GMM_CUTOFF, near);
	for (size_t w = bi / 64; 64 * w < t->nb; w++)
		for (unsigned long long bits = near[w]; bits; bits &= bits - 1) {
			const size_t k = 64 * w + (size_t)__builtin_ctzll(bits);
			double *cc = col + 24 * k;
			const GK(vi) *valid = vm[k + 1 == t->nb];
			GK_UNROLL
			for (int q = 0; q < GK_N; q++) {
				const size_t o = 8 * k + (size_t)(q * GK_W);
				GK(vd) dx = vax - GK(ld)(t->x + o), dy = vay - GK(ld)(t->y + o);
				GK(vd) g = GK(gauss)(&c, dx, dy, valid[q]);
				vs[q] += g;
				vx[q] = GK_FMA(dx, g, vx[q]);
				vy[q] = GK_FMA(dy, g, vy[q]);
				if (k > bi) {
					/* k's points see a at −(dx, dy). */
					double *p = cc + q * GK_W;
					GK(st)(p, GK(ld)(p) + g);
					GK(st)(p + 8, GK_FMA(-dx, g, GK(ld)(p + 8)));
					GK(st)(p + 16, GK_FMA(-dy, g, GK(ld)(p + 16)));
				}
			}
		}
	row[0] = GK(hsum8)(vs);
	row[1] = GK(hsum8)(vx);
	row[2] = GK(hsum8)(vy);
}

/* Rows lo..hi−1 of (ox, oy) = K (vx, vy), GK_KROWS rows a pass (each chunk
 * of v loaded once for them; independent accumulators hide the FMA
 * latency). Every row sums over k ≡ lane (mod 8) in order, then the lanes
 * in a fixed order, then the tail k >= m8 in order: the same bits whatever
 * the rows a pass or the split into ranges. */
GK_TARGET static void GK(kmul)(const double *kmat, size_t m, size_t lo, size_t hi, const double *vx,
                               const double *vy, double *ox, double *oy)
{
	const size_t m8 = m / 8 * 8;
	size_t i = lo;

	for (; i < hi; i += GK_KROWS) {
		const size_t nr = hi - i < GK_KROWS ? hi - i : GK_KROWS;
		GK(vd) ax[GK_KROWS][GK_N], ay[GK_KROWS][GK_N];

		GK_UNROLL
		for (size_t r = 0; r < GK_KROWS; r++) {
			GK_UNROLL
			for (int q = 0; q < GK_N; q++)
				ax[r][q] = ay[r][q] = GK(splat)(0.0);
		}
		if (nr == GK_KROWS) {
			for (size_t k = 0; k < m8; k += 8)
				GK_UNROLL
			for (int q = 0; q < GK_N; q++) {
				const size_t o = k + (size_t)(q * GK_W);
				const GK(vd) a = GK(ld)(vx + o), b = GK(ld)(vy + o);
				/* Unrolled, or the accumulators live on the stack and
				 * each FMA waits for a store (AVX-512's 4 rows were
				 * not unrolled by default: 1.7× slower than AVX2). */
				GK_UNROLL
				for (size_t r = 0; r < GK_KROWS; r++) {
					const GK(vd) kr = GK(ld)(kmat + (i + r) * m + o);
					ax[r][q] = GK_FMA(kr, a, ax[r][q]);
					ay[r][q] = GK_FMA(kr, b, ay[r][q]);
				}
			}
		} else {
			for (size_t r = 0; r < nr; r++)
				for (size_t k = 0; k < m8; k += 8)
					GK_UNROLL
			for (int q = 0; q < GK_N; q++) {
				const size_t o = k + (size_t)(q * GK_W);
				const GK(vd) kr = GK(ld)(kmat + (i + r) * m + o);
				ax[r][q] = GK_FMA(kr, GK(ld)(vx + o), ax[r][q]);
				ay[r][q] = GK_FMA(kr, GK(ld)(vy + o), ay[r][q]);
			}
		}
		for (size_t r = 0; r < nr; r++) {
			const double *row = kmat + (i + r) * m;
			double x = GK(hsum8)(ax[r]), y = GK(hsum8)(ay[r]);
			for (size_t k = m8; k < m; k++) {
				x += row[k] * vx[k];
				y += row[k] * vy[k];
			}
			ox[i + r] = x;
			oy[i + r] = y;
		}
	}
}

/* CPD's E-step for one fixed point (x0, x1) against the centroids t
 * (cpd.c): kb = exp(−|x − t_j|² inv2s), 0 beyond RX_CPD_CUTOFF, den = c +
 * Σ kb (lane l sums j ≡ l mod 8 in order, then the lanes in a fixed order;
 * at least DBL_MIN), then P1 += kb / den and PX += kb / den · x (p = kb ·
 * (1 / den), then the adds, as the reference). Blocks of t beyond the
 * cut-off are skipped: their kb would all be 0, so nothing changes but
 * the time (at the last iterations' sigma most blocks are far). kb, p1,
 * px0, px1: 8 t->nb doubles. Returns den. */
GK_TARGET static double GK(cpd_point)(double x0, double x1, const struct rx_gmm_set *t,
                                      double inv2s, double c, const double *tbl, double *kb,
                                      double *p1, double *px0, double *px1)
{
	const struct GK(gc) gc = GK(consts)(inv2s, RX_CPD_CUTOFF, tbl);
	const GK(vd) vx = GK(splat)(x0), vy = GK(splat)(x1);
	GK(vd) vs[GK_N], vi;
	GK(vi) vm[2][GK_N];
	unsigned long long near[RX_CPD_MAX_BLOCKS / 64];
	double den;

	for (int q = 0; q < GK_N; q++)
		vs[q] = GK(splat)(0.0);
	GK(masks)(t, vm);
	GK(near_blocks)(t, 0, x0, x1, inv2s, RX_CPD_CUTOFF, near);
	for (size_t w = 0; 64 * w < t->nb; w++)
		for (unsigned long long bits = near[w]; bits; bits &= bits - 1) {
			const size_t b = 64 * w + (size_t)__builtin_ctzll(bits);
			const GK(vi) *valid = vm[b + 1 == t->nb];
			GK_UNROLL
			for (int q = 0; q < GK_N; q++) {
				const size_t o = 8 * b + (size_t)(q * GK_W);
				const GK(vd) g = GK(gauss)(&gc, vx - GK(ld)(t->x + o),
				                           vy - GK(ld)(t->y + o), valid[q]);
				GK(st)(kb + o, g);
				vs[q] += g;
			}
		}
	den = c + GK(hsum8)(vs);
	if (den < DBL_MIN)
		den = DBL_MIN; /* w = 0 and no centroid near: the point is ignored */
	vi = GK(splat)(1 / den);
	for (size_t w = 0; 64 * w < t->nb; w++)
		for (unsigned long long bits = near[w]; bits; bits &= bits - 1) {
			const size_t b = 64 * w + (size_t)__builtin_ctzll(bits);
			GK_UNROLL
			for (int q = 0; q < GK_N; q++) {
				const size_t o = 8 * b + (size_t)(q * GK_W);
				const GK(vd) p = GK(ld)(kb + o) * vi;
				GK(st)(p1 + o, GK(ld)(p1 + o) + p);
				GK(st)(px0 + o, GK(ld)(px0 + o) + p * vx);
				GK(st)(px1 + o, GK(ld)(px1 + o) + p * vy);
			}
		}
	return den;
}

/* CPD's M-step matrix (cpd.c): rows 0..k−1 of ap (k × kp, kp a multiple of
 * 8, row r from column r on; zeroed by the caller) += Σ_j p1_j q_j q_jᵀ, q
 * m × kp (zero beyond k). Each entry sums its products over j in order,
 * multiplied and added apart (no fusing), as the reference: the same bits
 * at every level. A row's vectors start at the one holding its diagonal,
 * so a few entries left of it are summed too (and not read). */
GK_TARGET static void GK(cpd_gram)(const double *q, const double *p1, size_t m, size_t k, size_t kp,
                                   double *ap)
{
	for (size_t j = 0; j < m; j++) {
		const double *qj = q + j * kp;
		for (size_t r = 0; r < k; r++) {
			const GK(vd) pq = GK(splat)(p1[j] * qj[r]);
			double *row = ap + r * kp;
			for (size_t c = r / GK_W * GK_W; c < kp; c += GK_W)
				GK(st)(row + c, GK(ld)(row + c) + pq * GK(ld)(qj + c));
		}
	}
}

/* CPD's M-step products (cpd.c), multiplied and added apart in the
 * reference's order: the same bits at every level. cpd_qt: z0, z1 (kp
 * each, zeroed by the caller) += Σ_j q_j b_j (q m × kp, zero beyond k;
 * over j in order). cpd_q: u0_j, u1_j = Σ_r qt_rj z_r (qt k × mp, zero
 * beyond m; z k pairs; over r in order, from 0), for j < mp. */
GK_TARGET static void GK(cpd_qt)(const double *q, size_t m, size_t kp, const double (*b)[2],
                                 double *z0, double *z1)
{
	for (size_t j = 0; j < m; j++) {
		const double *qj = q + j * kp;
		const GK(vd) b0 = GK(splat)(b[j][0]), b1 = GK(splat)(b[j][1]);
		for (size_t c = 0; c < kp; c += GK_W) {
			const GK(vd) v = GK(ld)(qj + c);
			GK(st)(z0 + c, GK(ld)(z0 + c) + v * b0);
			GK(st)(z1 + c, GK(ld)(z1 + c) + v * b1);
		}
	}
}

GK_TARGET static void GK(cpd_q)(const double *qt, size_t mp, size_t k, const double *z, double *u0,
                                double *u1)
{
	for (size_t j = 0; j < mp; j += 2 * GK_W) {
		GK(vd) a0 = GK(splat)(0.0), a1 = a0, c0 = a0, c1 = a0;
		for (size_t r = 0; r < k; r++) {
			const GK(vd) za = GK(splat)(z[2 * r]), zb = GK(splat)(z[2 * r + 1]);
			const GK(vd) v = GK(ld)(qt + r * mp + j),
			             w = GK(ld)(qt + r * mp + j + GK_W);
			a0 = a0 + v * za;
			a1 = a1 + v * zb;
			c0 = c0 + w * za;
			c1 = c1 + w * zb;
		}
		GK(st)(u0 + j, a0);
		GK(st)(u1 + j, a1);
		GK(st)(u0 + j + GK_W, c0);
		GK(st)(u1 + j + GK_W, c1);
	}
}

static const struct rx_gmm_kernels GK(kernels) = {GK(cross),    GK(self),   GK(kmul), GK(cpd_point),
                                                  GK(cpd_gram), GK(cpd_qt), GK(cpd_q)};

#undef GK_N
#undef GK_UNROLL
#undef GK
#undef GK_CAT
#undef GK_CAT2
#undef GK_SFX
#undef GK_TARGET
#undef GK_W
#undef GK_FMA
#undef GK_LOOKUP
#undef GK_KROWS
#undef GK_MOVEMASK
#undef GK_MAX
#ifdef GK_MOVEMASK_GENERIC
#undef GK_MOVEMASK_GENERIC
#endif
