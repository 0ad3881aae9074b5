/*
 * Gaussian sums and bending-kernel products of the GMM L2 registration
 * (host/register/register_impl.h), in double: the device must support
 * cl_khr_fp64 (the host checks first). No contraction into fma, so that each
 * product rounds as in the C reference.
 *
 * Eight pairs at a time in double8 (explicit vectors: PoCL does not turn a
 * work-item's loop into vector lanes by itself, and ran this scalar); lanes
 * keep partial sums over j ≡ lane (mod 8), added in a fixed order at the
 * end, as the C reference's AVX-512 path does. Both differ from an exact sum
 * by rounding only (~1e-15).
 *
 * gmm_sums arguments:
 *	t       the warped model points: mp x values, then mp y values (m
 *	        points, mp = m rounded up to a multiple of 8, padding ignored),
 *	        then per block of 8 points its box (x min, x max, y min,
 *	        y max; 4 · mp/8 values), rewritten by the host before each
 *	        evaluation
 *	y       the target points likewise (n points, np), written once per
 *	        prepare and kept on the device across evaluations and levels
 *	m, mp, n, np  point counts and padded counts (int)
 *	inv_s2  1 / sigma² (double)
 *	out     m × 6 doubles, per point i, in RX_GSUM_* order:
 *	        Σ_k G(t_i,t_k), Σ_k (t_i−t_k) G (x, y),
 *	        Σ_j G(t_i,y_j), Σ_j (t_i−y_j) G (x, y),   G(a,b) = exp(−|a−b|²·inv_s2)
 *	        pairs with |a−b|²·inv_s2 > 40 (G < 4e-18) skipped, as on the CPU;
 *	        a block whose box lies beyond that (with a margin for rounding)
 *	        is not visited: its lanes would all add 0
 * NDRange: global ≥ m (one work-item per moving point), any local size.
 *
 * gmm_kmul arguments (out = K v, two columns):
 *	kmat    m × m doubles, row-major: K_ik = U(|c_i − c_k|), written once per
 *	        prepare and kept on the device
 *	v       2m doubles: the x column, then the y column
 *	m       int
 *	out     2m doubles, the same layout
 * NDRange: global ≥ m, any local size.
 */
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#pragma OPENCL FP_CONTRACT OFF

double gmm_hsum8(double8 v)
{
	return ((v.s0 + v.s1) + (v.s2 + v.s3)) + ((v.s4 + v.s5) + (v.s6 + v.s7));
}

void gmm_one(double ax, double ay, __global const double *bx, __global const double *by,
             __global const double *box, int n, double inv_s2, __global double *o)
{
	const long8 lane = (long8)(0, 1, 2, 3, 4, 5, 6, 7);
	double8 sum = 0.0, sx = 0.0, sy = 0.0;

	for (int j = 0; j < n; j += 8) {
		__global const double *bb = box + j / 2; /* 4 values per block of 8 */
		/* fmax drops a NaN: a NaN point is near every block and still
		 * poisons its sums. */
		double ex = fmax(fmax(bb[0] - ax, ax - bb[1]), 0.0);
		double ey = fmax(fmax(bb[2] - ay, ay - bb[3]), 0.0);
		if ((ex * ex + ey * ey) * inv_s2 > 40.0 * (1 + 1e-9))
			continue;
		double8 dx = ax - vload8(0, bx + j), dy = ay - vload8(0, by + j);
		double8 e = (dx * dx + dy * dy) * inv_s2;
		/* A select, not a branch: skipped pairs and the padding beyond n
		 * add 0; a NaN point still gives NaN (NaN > 40 is false). */
		double8 g = select(exp(-e), (double8)0.0, (e > 40.0) | (lane + j >= (long)n));
		sum += g;
		sx += dx * g;
		sy += dy * g;
	}
	o[0] = gmm_hsum8(sum);
	o[1] = gmm_hsum8(sx);
	o[2] = gmm_hsum8(sy);
}

__kernel void gmm_sums(__global const double *t, __global const double *y, int m, int mp, int n,
                       int np, double inv_s2, __global double *out)
{
	int i = get_global_id(0);

	if (i >= m)
		return;
	gmm_one(t[i], t[mp + i], t, t + mp, t + 2 * mp, m, inv_s2, out + 6 * i);
	gmm_one(t[i], t[mp + i], y, y + np, y + 2 * np, n, inv_s2, out + 6 * i + 3);
}

__kernel void gmm_kmul(__global const double *kmat, __global const double *v, int m,
                       __global double *out)
{
	int i = get_global_id(0), k = 0;
	__global const double *row;
	double8 ax = 0.0, ay = 0.0;
	double x, y;

	if (i >= m)
		return;
	row = kmat + (size_t)i * (size_t)m;
	for (; k + 8 <= m; k += 8) {
		double8 kr = vload8(0, row + k);
		ax += kr * vload8(0, v + k);
		ay += kr * vload8(0, v + m + k);
	}
	x = gmm_hsum8(ax);
	y = gmm_hsum8(ay);
	for (; k < m; k++) {
		x += row[k] * v[k];
		y += row[k] * v[m + k];
	}
	out[i] = x;
	out[m + i] = y;
}
