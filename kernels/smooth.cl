/*
 * Masked Gaussian smoothing (host/mesh/smooth.h), two separable passes.
 *
 * Build options (the host builds one program per combination):
 *	-DRX_SRC_U16=1|0   src is ushort (0 = no reading) | float
 *	-DRX_HAS_MASK=1|0  mask is read | every pixel is in the mask
 *
 * Arguments mirror struct rx_smooth_job (host/mesh/smooth_impl.h):
 *	src      width*height samples, rows packed             (job.src)
 *	mask     width*height uchar, nonzero = valid           (job.mask; any
 *	         buffer of >= 1 byte when RX_HAS_MASK=0)
 *	weights  radius+1 floats, g(0..radius), g(0) = 1       (job.weights_f)
 *	num, den width*height floats: the row pass writes them, the column
 *	         pass reads them; they stay on the device between passes
 *	out      width*height floats                           (job.out)
 *	width, height, radius: ints                             (job.*)
 * NDRange: global (width, height), any local size.
 */
#ifndef RX_SRC_U16
#define RX_SRC_U16 0
#endif
#ifndef RX_HAS_MASK
#define RX_HAS_MASK 1
#endif

#if RX_SRC_U16
typedef ushort src_t;
#else
typedef float src_t;
#endif

/* m(i): in the mask and, for depth, a reading. */
int rx_valid(__global const src_t *src, __global const uchar *mask, int i)
{
#if RX_HAS_MASK
	if (!mask[i])
		return 0;
#endif
#if RX_SRC_U16
	if (src[i] == 0)
		return 0;
#endif
	return 1;
}

__kernel void smooth_rows(__global const src_t *src, __global const uchar *mask,
                          __global const float *weights, __global float *num, __global float *den,
                          int width, int height, int radius)
{
	int x = get_global_id(0), y = get_global_id(1);
	int row, lo, hi;
	float n = 0.0f, d = 0.0f;

	if (x >= width || y >= height)
		return;
	row = y * width;
	lo = max(x - radius, 0);
	hi = min(x + radius, width - 1);
	for (int xx = lo; xx <= hi; xx++) {
		int i = row + xx;
		float g;
		if (!rx_valid(src, mask, i))
			continue;
		g = weights[abs(xx - x)];
		n += g * (float)src[i];
		d += g;
	}
	num[row + x] = n;
	den[row + x] = d;
}

__kernel void smooth_cols(__global const src_t *src, __global const uchar *mask,
                          __global const float *weights, __global const float *num,
                          __global const float *den, __global float *out, int width, int height,
                          int radius)
{
	int x = get_global_id(0), y = get_global_id(1);
	int p, lo, hi;
	float n = 0.0f, d = 0.0f;

	if (x >= width || y >= height)
		return;
	p = y * width + x;
	if (!rx_valid(src, mask, p)) {
		out[p] = 0.0f;
		return;
	}
	lo = max(y - radius, 0);
	hi = min(y + radius, height - 1);
	for (int yy = lo; yy <= hi; yy++) {
		float g = weights[abs(yy - y)];
		n += g * num[yy * width + x];
		d += g * den[yy * width + x];
	}
	out[p] = n / d; /* d >= 1: p itself is valid */
}
