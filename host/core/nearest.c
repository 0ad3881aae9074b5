/* The nearest set pixel of every pixel: an exact Euclidean distance
 * transform with labels (Felzenszwalb & Huttenlocher), column pass then the
 * lower envelope of parabolas along each row. OpenCV's labelled
 * distanceTransform is a chamfer approximation only (DIST_MASK_PRECISE is
 * not supported with labels), and the nearest pixel must be exact here. */
#include <math.h>
#include <stdlib.h>

#include "core/image.h"
#include "core/par.h"

/* One thread's rows of the row pass, with its own envelope arrays. */
struct rows_job {
	const int32_t *col;
	int32_t *nearest;
	int w, y0, y1;
	enum rx_status st;
};

/* Rows: the lower envelope of the parabolas (x - q)^2 + f(q). */
static void rows_run(void *arg)
{
	struct rows_job *j = arg;
	const int w = j->w;
	int *v = rx_alloc_array((size_t)w, sizeof(int));
	double *f = rx_alloc_array((size_t)w, sizeof(double)),
	       *z = rx_alloc_array((size_t)w + 1, sizeof(double));

	if (!v || !f || !z) {
		j->st = RX_ERR_NOMEM;
		goto out;
	}
	for (int y = j->y0; y < j->y1; y++) {
		const int32_t *cr = j->col + (size_t)y * (size_t)w;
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
			j->nearest[(size_t)y * (size_t)w + (size_t)x] = cr[v[k]] * w + v[k];
		}
	}
out:
	free(v);
	free(f);
	free(z);
}

enum rx_status rx_image_nearest_set(struct rx_ctx *ctx, const struct rx_image *seeds,
                                    int32_t *nearest)
{
	const int w = seeds->width, h = seeds->height, ch = seeds->channels;
	int32_t *col = rx_alloc_array((size_t)w * (size_t)h, sizeof(*col));
	int32_t *near = rx_alloc_array((size_t)w, sizeof(*near));
	struct rows_job jobs[RX_PAR_MAX_THREADS];
	size_t nt;
	int any = 0;
	enum rx_status st = RX_OK;

	if (!col || !near) {
		st = rx_error(ctx, RX_ERR_NOMEM, "nearest pixel: out of memory");
		goto out;
	}
	/* Columns: the row of the nearest seed in the same column (-1: none),
	 * all columns at once a row at a time (a column at a time strode
	 * through the image). Down: the last seed above; up: the next below
	 * where it is strictly nearer. */
	for (int x = 0; x < w; x++)
		near[x] = -1;
	for (int y = 0; y < h; y++) {
		const uint8_t *s = rx_image_u8(seeds, 0, y);
		int32_t *c = col + (size_t)y * (size_t)w;
		for (int x = 0; x < w; x++) {
			if (s[(size_t)x * (size_t)ch])
				near[x] = y;
			c[x] = near[x];
		}
	}
	for (int x = 0; x < w; x++)
		near[x] = -1;
	for (int y = h - 1; y >= 0; y--) {
		const uint8_t *s = rx_image_u8(seeds, 0, y);
		int32_t *c = col + (size_t)y * (size_t)w;
		for (int x = 0; x < w; x++) {
			if (s[(size_t)x * (size_t)ch])
				near[x] = y;
			if (near[x] >= 0 && (c[x] < 0 || near[x] - y < y - c[x]))
				c[x] = near[x];
		}
	}
	for (int x = 0; x < w && h > 0; x++)
		any |= col[x] >= 0;
	if (!any) {
		st = rx_error(ctx, RX_ERR_INVALID_ARG, "nearest pixel: the mask is empty");
		goto out;
	}
	/* Rows are independent: contiguous ranges of them on the CPUs. */
	nt = rx_par_threads(ctx, (size_t)h / 64);
	for (size_t k = 0; k < nt; k++)
		jobs[k] = (struct rows_job){col,
		                            nearest,
		                            w,
		                            (int)((size_t)h * k / nt),
		                            (int)((size_t)h * (k + 1) / nt),
		                            RX_OK};
	rx_par_run(nt, rows_run, jobs, sizeof(jobs[0]));
	for (size_t k = 0; k < nt; k++)
		if (jobs[k].st != RX_OK)
			st = rx_error(ctx, jobs[k].st, "nearest pixel: out of memory");
out:
	free(col);
	free(near);
	return st;
}
