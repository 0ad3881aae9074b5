/* The nearest set pixel of every pixel: an exact Euclidean distance
 * transform with labels (Felzenszwalb & Huttenlocher), column pass then the
 * lower envelope of parabolas along each row. OpenCV's labelled
 * distanceTransform is a chamfer approximation only (DIST_MASK_PRECISE is
 * not supported with labels), and the nearest pixel must be exact here. */
#include <math.h>
#include <stdlib.h>

#include "core/image.h"

enum rx_status rx_image_nearest_set(struct rx_ctx *ctx, const struct rx_image *seeds,
                                    int32_t *nearest)
{
	int w = seeds->width, h = seeds->height, any = 0;
	int32_t *col = rx_alloc_array((size_t)w * (size_t)h, sizeof(*col));
	int *v = rx_alloc_array((size_t)w, sizeof(int));
	double *f = rx_alloc_array((size_t)w, sizeof(double)),
	       *z = rx_alloc_array((size_t)w + 1, sizeof(double));
	enum rx_status st = RX_OK;

	if (!col || !v || !f || !z) {
		st = rx_error(ctx, RX_ERR_NOMEM, "nearest pixel: out of memory");
		goto out;
	}
	/* Columns: the row of the nearest seed in the same column (-1: none). */
	for (int x = 0; x < w; x++) {
		int last = -1, next = -1;
		for (int y = 0; y < h; y++) {
			if (*rx_image_u8(seeds, x, y))
				last = y;
			col[(size_t)y * (size_t)w + (size_t)x] = last;
		}
		for (int y = h - 1; y >= 0; y--) {
			int32_t *c = &col[(size_t)y * (size_t)w + (size_t)x];
			if (*rx_image_u8(seeds, x, y))
				next = y;
			if (next >= 0 && (*c < 0 || next - y < y - *c))
				*c = next;
		}
		any |= col[x] >= 0;
	}
	if (!any) {
		st = rx_error(ctx, RX_ERR_INVALID_ARG, "nearest pixel: the mask is empty");
		goto out;
	}
	/* Rows: the lower envelope of the parabolas (x - q)^2 + f(q). */
	for (int y = 0; y < h; y++) {
		const int32_t *cr = col + (size_t)y * (size_t)w;
		int k = -1;
		for (int q = 0; q < w; q++) {
			double s = -INFINITY;
			if (cr[q] < 0)
				continue;
			f[q] = (double)(y - cr[q]) * (y - cr[q]);
			while (k >= 0) {
				s = ((f[q] + (double)q * q) - (f[v[k]] + (double)v[k] * v[k])) /
				    (2.0 * (q - v[k]));
				if (s > z[k])
					break;
				k--;
			}
			k++;
			v[k] = q;
			z[k] = k ? s : -INFINITY;
			z[k + 1] = INFINITY;
		}
		k = 0;
		for (int x = 0; x < w; x++) {
			while (z[k + 1] < x)
				k++;
			nearest[(size_t)y * (size_t)w + (size_t)x] = cr[v[k]] * w + v[k];
		}
	}
out:
	free(col);
	free(v);
	free(f);
	free(z);
	return st;
}
