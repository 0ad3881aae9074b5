/* The mapping's explicit last step (map.h, rx_map_opts.project_inside):
 * mapped coordinates outside the flat garment mask moved onto its nearest
 * pixel. docs/tps.md says why it exists and what it hides. */
#include <math.h>
#include <stdlib.h>

#include "pipeline/map_impl.h"

enum rx_status rx_map_nearest_inside(struct rx_ctx *ctx, const struct rx_image *mask, int32_t **out)
{
	int32_t *nr = rx_alloc_array((size_t)mask->width * (size_t)mask->height, sizeof(*nr));
	enum rx_status st;

	*out = NULL;
	if (!nr)
		return rx_error(ctx, RX_ERR_NOMEM, "map: out of memory");
	if ((st = rx_image_nearest_set(ctx, mask, nr)) != RX_OK) {
		free(nr);
		return st == RX_ERR_INVALID_ARG
		               ? rx_error(ctx, st, "map: the flat garment mask is empty")
		               : st;
	}
	*out = nr;
	return RX_OK;
}

/* Inside exactly as rx_eval_inside counts it: the rounded pixel is set. */
static int inside(const struct rx_image *mask, double u, double v)
{
	long x = lround(u), y = lround(v);
	return x >= 0 && y >= 0 && x < mask->width && y < mask->height &&
	       ((const uint8_t *)mask->data)[(size_t)y * mask->width + x];
}

void rx_map_project_inside(const struct rx_image *mask, const int32_t *nearest, size_t n,
                           double *uv, int move, size_t *n_outside)
{
	const int w = mask->width, h = mask->height;

	*n_outside = 0;
	for (size_t i = 0; i < n; i++) {
		double *p = uv + 2 * i;
		long x, y;
		int32_t c;
		if (inside(mask, p[0], p[1]))
			continue;
		(*n_outside)++;
		if (!move)
			continue;
		x = lround(fmin(fmax(p[0], 0), w - 1));
		y = lround(fmin(fmax(p[1], 0), h - 1));
		c = nearest[(size_t)y * w + x];
		p[0] = c % w;
		p[1] = c / w;
	}
}

enum rx_status rx_map_result_image(struct rx_ctx *ctx, const struct rx_mesh *m,
                                   struct rx_map_result *out)
{
	enum rx_status st;

	if ((st = rx_image_alloc(ctx, &out->mapping, m->width, m->height, 3, RX_PIX_F32)) != RX_OK)
		return st;
	for (uint32_t v = 0; v < m->n_vertices; v++) {
		float *p = (float *)out->mapping.data + 3 * (size_t)m->vertex_pixel[v];
		p[0] = (float)out->uv[2 * v];
		p[1] = (float)out->uv[2 * v + 1];
		p[2] = 1;
	}
	return RX_OK;
}
