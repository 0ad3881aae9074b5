/* The refinement's coarse level (map_refine.c): the worn depth mesh on
 * every second pixel each way. An as-rigid-as-possible round costs what
 * the mesh has vertices, and what the rounds are slow to settle is the
 * smooth part (the placement, the scale, a sleeve's turn at the armhole):
 * a quarter of the vertices carries it as well. So most rounds run here
 * and the fine mesh only settles the detail (docs/eval.md).
 *
 * A coarse triangle spans three corners of a 2x2 block of fine blocks and
 * is kept only where the fine blocks under it are all meshed, so the coarse
 * mesh never bridges a gap the fine one has (a depth jump, a hole, an arm
 * in front). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pipeline/map_impl.h"

/* The fine blocks (by their top-left pixel) that have triangles. */
static unsigned char *fine_blocks(const struct rx_mesh *m)
{
	unsigned char *b = rx_alloc_array((size_t)m->width * m->height, 1);

	if (!b)
		return NULL;
	for (uint32_t t = 0; t < m->n_triangles; t++) {
		uint32_t x0 = UINT32_MAX, y0 = UINT32_MAX;
		for (int c = 0; c < 3; c++) {
			uint32_t p = m->vertex_pixel[m->tri[3 * t + c]];
			uint32_t x = p % (uint32_t)m->width, y = p / (uint32_t)m->width;
			x0 = x < x0 ? x : x0;
			y0 = y < y0 ? y : y0;
		}
		b[(size_t)y0 * m->width + x0] = 1;
	}
	return b;
}

/* Mesh m's quality of the triangle of vertices v. */
static double quality(const struct rx_mesh *m, const int32_t v[3])
{
	return rx_mesh_triangle_quality(m->xyz + 3 * (size_t)v[0], m->xyz + 3 * (size_t)v[1],
	                                m->xyz + 3 * (size_t)v[2]);
}

/* The four triangles a coarse block may have: corners (0 top-left, 1
 * top-right, 2 bottom-left, 3 bottom-right) and the fine blocks (same
 * numbering) under each. */
static const int tri_corner[4][3] = {{0, 1, 2}, {1, 3, 2}, {0, 1, 3}, {0, 3, 2}};
static const int tri_blocks[4][3] = {{0, 1, 2}, {1, 2, 3}, {0, 1, 3}, {0, 2, 3}};

void rx_map_coarse_destroy(struct rx_map_coarse *c)
{
	if (!c)
		return;
	rx_mesh_free(&c->mesh);
	free(c->fine);
	free(c->pv);
	free(c->pw);
	free(c->rim);
	free(c);
}

/* Adds block (x, y)'s triangles (x, y even) to c, numbering new vertices
 * in cidx (per fine vertex, -1 before). */
static void block_triangles(const struct rx_mesh *m, const unsigned char *fb, int x, int y,
                            int32_t *cidx, struct rx_map_coarse *c)
{
	int w = m->width, h = m->height, has[4], pick[2] = {-1, -1};
	int32_t cv[4];

	if (x + 2 >= w || y + 2 >= h)
		return;
	for (int k = 0; k < 4; k++) {
		int dx = k & 1, dy = k >> 1;
		cv[k] = m->pixel_vertex[(size_t)(y + 2 * dy) * w + x + 2 * dx];
		has[k] = fb[(size_t)(y + dy) * w + x + dx];
	}
	/* both halves of one diagonal when all four fine blocks are there (the
	 * better-shaped split, as the fine mesh's), else the one half that is */
	if (has[0] && has[1] && has[2] && has[3]) {
		int32_t a[3], b[3], d[3], e[3];
		for (int k = 0; k < 3; k++) {
			a[k] = cv[tri_corner[0][k]];
			b[k] = cv[tri_corner[1][k]];
			d[k] = cv[tri_corner[2][k]];
			e[k] = cv[tri_corner[3][k]];
		}
		if (fmin(quality(m, a), quality(m, b)) >= fmin(quality(m, d), quality(m, e))) {
			pick[0] = 0;
			pick[1] = 1;
		} else {
			pick[0] = 2;
			pick[1] = 3;
		}
	} else {
		for (int q = 0; q < 4 && pick[0] < 0; q++)
			if (has[tri_blocks[q][0]] && has[tri_blocks[q][1]] && has[tri_blocks[q][2]])
				pick[0] = q;
	}
	for (int i = 0; i < 2; i++) {
		uint32_t *t;
		if (pick[i] < 0)
			continue;
		t = c->mesh.tri + 3 * (size_t)c->mesh.n_triangles++;
		for (int k = 0; k < 3; k++) {
			int32_t f = cv[tri_corner[pick[i]][k]];
			if (cidx[f] < 0) {
				cidx[f] = (int32_t)c->mesh.n_vertices;
				c->fine[c->mesh.n_vertices++] = (uint32_t)f;
			}
			t[k] = (uint32_t)cidx[f];
		}
	}
}

/* Each fine vertex's coarse triangle (barycentric weights in pixels), else
 * its nearest coarse vertex two pixels round, else none (weights 0). */
static void prolongation(const struct rx_mesh *m, const int32_t *cidx, struct rx_map_coarse *c)
{
	const struct rx_mesh *cm = &c->mesh;
	int w = m->width;

	for (uint32_t t = 0; t < cm->n_triangles; t++) {
		double px[3], py[3], det;
		int x0 = w, y0 = m->height, x1 = 0, y1 = 0;
		for (int k = 0; k < 3; k++) {
			uint32_t p = m->vertex_pixel[c->fine[cm->tri[3 * t + k]]];
			px[k] = p % (uint32_t)w;
			py[k] = p / (uint32_t)w;
			x0 = px[k] < x0 ? (int)px[k] : x0;
			y0 = py[k] < y0 ? (int)py[k] : y0;
			x1 = px[k] > x1 ? (int)px[k] : x1;
			y1 = py[k] > y1 ? (int)py[k] : y1;
		}
		det = (px[1] - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (py[1] - py[0]);
		for (int y = y0; y <= y1; y++)
			for (int x = x0; x <= x1; x++) {
				int32_t f = m->pixel_vertex[(size_t)y * w + x];
				double b1, b2;
				if (f < 0 || c->pw[f][0] + c->pw[f][1] + c->pw[f][2] > 0)
					continue;
				b1 = ((x - px[0]) * (py[2] - py[0]) -
				      (px[2] - px[0]) * (y - py[0])) /
				     det;
				b2 = ((px[1] - px[0]) * (y - py[0]) -
				      (x - px[0]) * (py[1] - py[0])) /
				     det;
				if (b1 < -1e-9 || b2 < -1e-9 || b1 + b2 > 1 + 1e-9)
					continue;
				for (int k = 0; k < 3; k++)
					c->pv[f][k] = cm->tri[3 * t + k];
				c->pw[f][0] = (float)(1 - b1 - b2);
				c->pw[f][1] = (float)b1;
				c->pw[f][2] = (float)b2;
			}
	}
	for (uint32_t f = 0; f < m->n_vertices; f++) {
		uint32_t p = m->vertex_pixel[f];
		int x = (int)(p % (uint32_t)w), y = (int)(p / (uint32_t)w), best = 99;
		if (c->pw[f][0] + c->pw[f][1] + c->pw[f][2] > 0)
			continue;
		for (int dy = -2; dy <= 2; dy++)
			for (int dx = -2; dx <= 2; dx++) {
				int32_t g;
				if (x + dx < 0 || y + dy < 0 || x + dx >= w ||
				    y + dy >= m->height || dx * dx + dy * dy >= best)
					continue;
				g = m->pixel_vertex[(size_t)(y + dy) * w + x + dx];
				if (g >= 0 && cidx[g] >= 0) {
					best = dx * dx + dy * dy;
					c->pv[f][0] = c->pv[f][1] = c->pv[f][2] = (uint32_t)cidx[g];
					c->pw[f][0] = 1;
				}
			}
	}
}

/* A coarse vertex's rim: its own, else a cloth edge or another boundary
 * one pixel round (the coarse outline lies up to a pixel inside the fine). */
static void coarse_rim(const struct rx_mesh *m, const uint8_t *rim, struct rx_map_coarse *c)
{
	int w = m->width;

	for (uint32_t i = 0; i < c->mesh.n_vertices; i++) {
		uint32_t f = c->fine[i], p = m->vertex_pixel[f];
		int x = (int)(p % (uint32_t)w), y = (int)(p / (uint32_t)w), r = rim[f];
		for (int dy = -1; dy <= 1 && r != 1; dy++)
			for (int dx = -1; dx <= 1; dx++) {
				int32_t g;
				if (x + dx < 0 || y + dy < 0 || x + dx >= w || y + dy >= m->height)
					continue;
				g = m->pixel_vertex[(size_t)(y + dy) * w + x + dx];
				if (g >= 0 && rim[g] && (r == 0 || rim[g] == 1))
					r = rim[g];
			}
		c->rim[i] = (uint8_t)r;
	}
}

enum rx_status rx_map_coarse_create(struct rx_ctx *ctx, const struct rx_mesh *m, const uint8_t *rim,
                                    struct rx_map_coarse **out)
{
	struct rx_map_coarse *c = NULL;
	unsigned char *fb = NULL;
	int32_t *cidx = NULL;
	size_t nb = (size_t)(m->width / 2 + 1) * (size_t)(m->height / 2 + 1);

	*out = NULL;
	if (!m->pixel_vertex || !m->vertex_pixel || !m->n_vertices)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "map refine: the coarse level needs a depth mesh");
	if (!(c = rx_alloc_array(1, sizeof(*c))) || !(fb = fine_blocks(m)) ||
	    !(cidx = rx_alloc_array(m->n_vertices, sizeof(*cidx))) ||
	    !(c->fine = rx_alloc_array(m->n_vertices, sizeof(*c->fine))) ||
	    !(c->mesh.tri = rx_alloc_array(2 * nb * 3, sizeof(uint32_t))) ||
	    !(c->pv = rx_alloc_array(m->n_vertices, sizeof(*c->pv))) ||
	    !(c->pw = rx_alloc_array(m->n_vertices, sizeof(*c->pw))))
		goto nomem;
	memset(cidx, 0xff, m->n_vertices * sizeof(*cidx));
	for (int y = 0; y < m->height; y += 2)
		for (int x = 0; x < m->width; x += 2)
			block_triangles(m, fb, x, y, cidx, c);
	if (!(c->mesh.xyz = rx_alloc_array((size_t)c->mesh.n_vertices * 3 + 1, sizeof(float))) ||
	    !(c->rim = rx_alloc_array((size_t)c->mesh.n_vertices + 1, 1)))
		goto nomem;
	for (uint32_t i = 0; i < c->mesh.n_vertices; i++)
		memcpy(c->mesh.xyz + 3 * (size_t)i, m->xyz + 3 * (size_t)c->fine[i],
		       3 * sizeof(float));
	prolongation(m, cidx, c);
	coarse_rim(m, rim, c);
	free(fb);
	free(cidx);
	*out = c;
	return RX_OK;
nomem:
	free(fb);
	free(cidx);
	rx_map_coarse_destroy(c);
	return rx_error(ctx, RX_ERR_NOMEM, "map refine: coarse level: out of memory");
}

void rx_map_coarse_prolong(const struct rx_map_coarse *c, size_t nv, const double *cu,
                           const double *cu0, double *uv)
{
	for (size_t f = 0; f < nv; f++)
		for (int k = 0; k < 3; k++) {
			uint32_t q = c->pv[f][k];
			double wk = c->pw[f][k];
			if (wk == 0)
				continue;
			uv[2 * f] += wk * (cu[2 * q] - cu0[2 * q]);
			uv[2 * f + 1] += wk * (cu[2 * q + 1] - cu0[2 * q + 1]);
		}
}

void rx_map_coarse_interp(const struct rx_map_coarse *c, size_t nv, const double *cx, double *x)
{
	for (size_t f = 0; f < nv; f++) {
		x[f] = 0;
		for (int k = 0; k < 3; k++)
			x[f] += c->pw[f][k] * cx[c->pv[f][k]];
	}
}
