/*
 * Gaussian sums and bending-kernel products of the GMM L2 registration
 * (host/register/register_impl.h), in double: the device must support
 * cl_khr_fp64 (the host checks first). No contraction into fma, so that each
 * product and sum rounds as in the C reference.
 *
 * gmm_sums arguments:
 *	t       m × 2 doubles: the warped model points (x, y), rewritten by the
 *	        host before each evaluation
 *	y       n × 2 doubles: the target points, written once per prepare and
 *	        kept on the device across evaluations and levels
 *	m, n    point counts (int)
 *	inv_s2  1 / sigma² (double)
 *	out     m × 6 doubles, per point i, in RX_GSUM_* order:
 *	        Σ_k G(t_i,t_k), Σ_k (t_i−t_k) G (x, y),
 *	        Σ_j G(t_i,y_j), Σ_j (t_i−y_j) G (x, y),   G(a,b) = exp(−|a−b|²·inv_s2)
 * NDRange: global ≥ m (one work-item per moving point), any local size.
 *
 * Each work-item sums over k and j in index order, exactly as the C reference's
 * plain path (host/register/register_cpu.c); its vector paths sum in another
 * fixed order with an inlined exp, so the two differ by rounding only (~1e-15).
 *
 * gmm_kmul arguments (out = K v, two columns):
 *	kmat    m × m doubles, row-major: K_ik = U(|c_i − c_k|), written once per
 *	        prepare and kept on the device
 *	v       2m doubles: the x column, then the y column
 *	m       int
 *	out     2m doubles, the same layout
 * NDRange: global ≥ m, any local size; sums over k in index order as
 * rx_register_kmul's plain path (host/register/register_tps.c).
 */
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#pragma OPENCL FP_CONTRACT OFF

void gmm_one(double ax, double ay, __global const double *b, int n, double inv_s2,
             __global double *o)
{
	double sum = 0.0, sx = 0.0, sy = 0.0;

	for (int j = 0; j < n; j++) {
		double dx = ax - b[2 * j], dy = ay - b[2 * j + 1];
		double e = (dx * dx + dy * dy) * inv_s2, g;
		if (e > 40.0) /* exp(-40) ~ 4e-18: skipped as the C reference does */
			continue;
		g = exp(-e);
		sum += g;
		sx += dx * g;
		sy += dy * g;
	}
	o[0] = sum;
	o[1] = sx;
	o[2] = sy;
}

__kernel void gmm_sums(__global const double *t, __global const double *y, int m, int n,
                       double inv_s2, __global double *out)
{
	int i = get_global_id(0);

	if (i >= m)
		return;
	gmm_one(t[2 * i], t[2 * i + 1], t, m, inv_s2, out + 6 * i);
	gmm_one(t[2 * i], t[2 * i + 1], y, n, inv_s2, out + 6 * i + 3);
}

__kernel void gmm_kmul(__global const double *kmat, __global const double *v, int m,
                       __global double *out)
{
	int i = get_global_id(0);
	__global const double *row;
	double x = 0.0, y = 0.0;

	if (i >= m)
		return;
	row = kmat + (size_t)i * (size_t)m;
	for (int k = 0; k < m; k++) {
		x += row[k] * v[k];
		y += row[k] * v[m + k];
	}
	out[i] = x;
	out[m + i] = y;
}
