/*
 * TPS evaluation (host/tps/tps.h): W_i = a0 + A·x_i + Σ_j κ(Γ_ij · inv_l) w_j,
 * κ(d) = d² log d, κ(0) = 0. One work-item per vertex.
 *
 * Build option: -DRX_TPS_FP64=1|0   real is double (device has cl_khr_fp64)
 *                                   | float
 * Arguments mirror struct rx_tps_model / rx_tps_job (host/tps/tps_impl.h):
 *	gamma   n_x*n floats, row i = vertex i: Γ(X_i, C_R_j)       (job.gamma)
 *	x       n_x*3 reals: x_i − centre (the host centres them)  (job.x)
 *	omega   2n + 8 reals, uploaded once per solve and kept on the device:
 *	        [2j, 2j+1] = w_j (u, v), j < n; [2n, 2n+1] = a0;
 *	        [2n+2 .. 2n+7] = A row-major (2×3)                  (model.w, a0, a)
 *	out     n_x*2 reals: (u, v) per vertex, garment pixels    (job.out)
 *	n       control points; n_x vertices; inv_l = 1 / L        (model.n, inv_l)
 *	ln_inv_l  ln(1 / L), from the host in double
 * NDRange: global n_x rounded up to the local size, any local size.
 */
#ifndef RX_TPS_FP64
#define RX_TPS_FP64 0
#endif

#if RX_TPS_FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double real;
typedef double8 real8;
typedef double16 real16;
typedef long8 mask8; /* what select() takes for real8 */
#define convert_real8 convert_double8
#define convert_mask8 convert_long8
#else
typedef float real;
typedef float8 real8;
typedef float16 real16;
typedef int8 mask8;
#define convert_real8 convert_float8
#define convert_mask8 convert_int8
#endif

/* ln g for a float g > 0 without a library call (PoCL called a scalar log
 * for each of the 1.8 M distances of a t-shirt: three quarters of the
 * kernel's time). g = 2^e·m, m in [√½, √2); ln m = 2 atanh(t), t = (m −
 * 1)/(m + 1), |t| ≤ 0.172: the odd series to t^21 (double: truncation below
 * 3e-17 of ln m) or t^9 (float). A subnormal float is scaled by 2^24
 * first. LN_SERIES works on scalars and vectors alike: the same digits. */
#if RX_TPS_FP64
#define LN2 0.69314718055994530942
/* The terms below t^9 that only double needs. */
#define LN_SERIES_HEAD(p, t2)                                                                      \
	p = 1.0 / 21;                                                                              \
	p = p * t2 + 1.0 / 19;                                                                     \
	p = p * t2 + 1.0 / 17;                                                                     \
	p = p * t2 + 1.0 / 15;                                                                     \
	p = p * t2 + 1.0 / 13;                                                                     \
	p = p * t2 + 1.0 / 11;                                                                     \
	p = p * t2 + 1.0 / 9
#else
#define LN2                   0.693147181f
#define LN_SERIES_HEAD(p, t2) p = 1.0f / 9
#endif
#define LN_SERIES(p, t2)                                                                           \
	LN_SERIES_HEAD(p, t2);                                                                     \
	p = p * t2 + (real)(1.0 / 7);                                                              \
	p = p * t2 + (real)(1.0 / 5);                                                              \
	p = p * t2 + (real)(1.0 / 3);                                                              \
	p = p * t2 + (real)1

static real ln_float(float gf)
{
	const int sub = gf < 0x1p-126f;
	const float g = sub ? gf * 0x1p24f : gf;
	const int b = as_int(g);
	int e = ((b >> 23) & 0xff) - 127 - (sub ? 24 : 0);
	float mf = as_float((b & 0x007fffff) | 0x3f800000);
	real m, t, t2, p;

	if (mf > 1.41421356f) {
		mf *= 0.5f; /* exact */
		e += 1;
	}
	m = (real)mf;
	t = (m - (real)1) / (m + (real)1);
	t2 = t * t;
	LN_SERIES(p, t2);
	return (real)e * LN2 + (real)2 * t * p;
}

/* The same for 8 distances: relational results are −1 (true) or 0. */
static real8 ln_float8(float8 gf)
{
	const int8 sub = gf < 0x1p-126f;
	const float8 g = select(gf, gf * 0x1p24f, sub);
	const int8 b = as_int8(g);
	int8 e = ((b >> 23) & 0xff) - 127 + (sub & -24);
	float8 mf = as_float8((b & 0x007fffff) | 0x3f800000);
	const int8 big = mf > 1.41421356f;
	real8 m, t, t2, p;

	mf = select(mf, mf * 0.5f, big);
	e -= big;
	m = convert_real8(mf);
	t = (m - (real)1) / (m + (real)1);
	t2 = t * t;
	LN_SERIES(p, t2);
	return convert_real8(e) * LN2 + (real)2 * t * p;
}

/* κ(d) = d² (ln Γ − ln L), d = Γ/L; κ(0) = 0 is the limit (log(0) = −inf
 * would give NaN); a negative or NaN Γ gives NaN, which the host reports. */
static real kappa(float gj, real inv_l, real ln_inv_l)
{
	real d = (real)gj * inv_l;

	return gj > 0.0f ? d * d * (ln_float(gj) + ln_inv_l) : gj == 0.0f ? (real)0 : (real)NAN;
}

/* One work-item per vertex; its row in explicit vectors of 8 (PoCL does
 * not vectorise the row loop of a work-item by itself, and across
 * work-items only without the branches), the rest one at a time. The
 * lanes' partial sums are added in a fixed order. */
__kernel void tps_eval(__global const float *gamma, __global const real *x,
                       __global const real *omega, __global real *out, int n, uint n_x, real inv_l,
                       real ln_inv_l)
{
	size_t i = get_global_id(0);
	__global const float *g;
	__global const real *a;
	real u, v;
	real8 su = (real8)0, sv = (real8)0;
	int j = 0;

	if (i >= n_x)
		return;
	g = gamma + i * (size_t)n;
	a = omega + 2 * n;
	u = a[0] + a[2] * x[3 * i] + a[3] * x[3 * i + 1] + a[4] * x[3 * i + 2];
	v = a[1] + a[5] * x[3 * i] + a[6] * x[3 * i + 1] + a[7] * x[3 * i + 2];
	for (; j + 8 <= n; j += 8) {
		const float8 gj = vload8(0, g + j);
		const real8 d = convert_real8(gj) * inv_l;
		const real16 w = vload16(0, omega + 2 * j);
		real8 k = d * d * (ln_float8(gj) + ln_inv_l);
		k = select(k, (real8)0, convert_mask8(gj == 0.0f));
		k = select(k, (real8)NAN, convert_mask8(!(gj >= 0.0f)));
		su += k * w.even;
		sv += k * w.odd;
	}
	u += ((su.s0 + su.s1) + (su.s2 + su.s3)) + ((su.s4 + su.s5) + (su.s6 + su.s7));
	v += ((sv.s0 + sv.s1) + (sv.s2 + sv.s3)) + ((sv.s4 + sv.s5) + (sv.s6 + sv.s7));
	for (; j < n; j++) {
		const real k = kappa(g[j], inv_l, ln_inv_l);
		u += k * omega[2 * j];
		v += k * omega[2 * j + 1];
	}
	out[2 * i] = u;
	out[2 * i + 1] = v;
}
