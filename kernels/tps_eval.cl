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
 * NDRange: global n_x rounded up to the local size, any local size.
 */
#ifndef RX_TPS_FP64
#define RX_TPS_FP64 0
#endif

#if RX_TPS_FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double real;
#else
typedef float real;
#endif

__kernel void tps_eval(__global const float *gamma, __global const real *x,
                       __global const real *omega, __global real *out, int n, uint n_x, real inv_l)
{
	size_t i = get_global_id(0);
	__global const float *g;
	__global const real *a;
	real u, v;

	if (i >= n_x)
		return;
	g = gamma + i * (size_t)n;
	a = omega + 2 * n;
	u = a[0] + a[2] * x[3 * i] + a[3] * x[3 * i + 1] + a[4] * x[3 * i + 2];
	v = a[1] + a[5] * x[3 * i] + a[6] * x[3 * i + 1] + a[7] * x[3 * i + 2];
	for (int j = 0; j < n; j++) {
		real d = (real)g[j] * inv_l;
		/* κ(0) = 0 is the limit (log(0) = −inf would give NaN); a
		 * negative or NaN Γ gives NaN, which the host reports. */
		real k = d > (real)0 ? d * d * log(d) : d == (real)0 ? (real)0 : (real)NAN;
		u += k * omega[2 * j];
		v += k * omega[2 * j + 1];
	}
	out[2 * i] = u;
	out[2 * i + 1] = v;
}
