/* Mesh memory, validation, components and the pixel -> vertex lookup. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "mesh/mesh.h"

enum rx_status rx_mesh_alloc(struct rx_ctx *ctx, struct rx_mesh *m, uint32_t n_v, uint32_t n_t)
{
	memset(m, 0, sizeof(*m));
	if (n_v > RX_MESH_MAX_VERTICES || n_t > RX_MESH_MAX_TRIANGLES)
		return rx_error(ctx, RX_ERR_LIMIT,
		                "mesh: %u vertices, %u triangles: at most %u, %u", n_v, n_t,
		                RX_MESH_MAX_VERTICES, RX_MESH_MAX_TRIANGLES);
	/* +1: a valid pointer for empty parts. */
	m->xyz = rx_alloc_array((size_t)n_v + 1, 3 * sizeof(float));
	m->tri = rx_alloc_array((size_t)n_t + 1, 3 * sizeof(uint32_t));
	if (!m->xyz || !m->tri) {
		rx_mesh_free(m);
		return rx_error(ctx, RX_ERR_NOMEM, "mesh: out of memory for %u vertices", n_v);
	}
	m->n_vertices = n_v;
	m->n_triangles = n_t;
	return RX_OK;
}

void rx_mesh_free(struct rx_mesh *m)
{
	if (!m)
		return;
	free(m->xyz);
	free(m->tri);
	free(m->pixel_vertex);
	free(m->vertex_pixel);
	memset(m, 0, sizeof(*m));
}

enum rx_status rx_mesh_validate(struct rx_ctx *ctx, const struct rx_mesh *m)
{
	if (!m || (m->n_vertices && !m->xyz) || (m->n_triangles && !m->tri))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "mesh: NULL mesh or arrays");
	if (m->n_vertices > RX_MESH_MAX_VERTICES || m->n_triangles > RX_MESH_MAX_TRIANGLES)
		return rx_error(ctx, RX_ERR_LIMIT,
		                "mesh: %u vertices, %u triangles: at most %u, %u", m->n_vertices,
		                m->n_triangles, RX_MESH_MAX_VERTICES, RX_MESH_MAX_TRIANGLES);
	for (size_t i = 0; i < 3 * (size_t)m->n_vertices; i++)
		if (!isfinite(m->xyz[i]))
			return rx_error(ctx, RX_ERR_FORMAT,
			                "mesh: vertex %zu: coordinate not finite", i / 3);
	for (size_t k = 0; k < 3 * (size_t)m->n_triangles; k++)
		if (m->tri[k] >= m->n_vertices)
			return rx_error(ctx, RX_ERR_FORMAT,
			                "mesh: triangle %zu: vertex %u out of range (%u vertices)",
			                k / 3, m->tri[k], m->n_vertices);
	return RX_OK;
}

static uint32_t find(uint32_t *parent, uint32_t v)
{
	while (parent[v] != v) {
		parent[v] = parent[parent[v]]; /* path halving */
		v = parent[v];
	}
	return v;
}

struct comp {
	uint32_t root, first, count;
};

static int by_size(const void *a, const void *b)
{
	const struct comp *x = a, *y = b;

	if (x->count != y->count)
		return x->count > y->count ? -1 : 1;
	return x->first < y->first ? -1 : x->first > y->first;
}

enum rx_status rx_mesh_components(struct rx_ctx *ctx, const struct rx_mesh *m, uint32_t *label,
                                  uint32_t *n_components)
{
	uint32_t *parent = NULL, *slot = NULL;
	struct comp *c = NULL;
	uint32_t nc = 0;
	enum rx_status st;

	if ((st = rx_mesh_validate(ctx, m)) != RX_OK || !n_components)
		return st ? st : rx_error(ctx, RX_ERR_INVALID_ARG, "mesh components: NULL count");
	parent = rx_alloc_array((size_t)m->n_vertices + 1, sizeof(*parent));
	slot = rx_alloc_array((size_t)m->n_vertices + 1, sizeof(*slot));
	c = rx_alloc_array((size_t)m->n_vertices + 1, sizeof(*c));
	if (!parent || !slot || !c) {
		st = rx_error(ctx, RX_ERR_NOMEM, "mesh components: out of memory");
		goto done;
	}
	for (uint32_t v = 0; v < m->n_vertices; v++)
		parent[v] = v;
	for (size_t t = 0; t < m->n_triangles; t++) {
		const uint32_t *tv = m->tri + 3 * t;
		for (int k = 1; k < 3; k++) {
			uint32_t a = find(parent, tv[0]), b = find(parent, tv[k]);
			if (a != b)
				parent[a > b ? a : b] = a < b ? a : b;
		}
	}
	for (uint32_t v = 0; v < m->n_vertices; v++) {
		uint32_t r = find(parent, v);
		if (r == v) { /* roots are the smallest vertex of their set */
			slot[v] = nc;
			c[nc].root = v;
			c[nc].first = v;
			c[nc].count = 0;
			nc++;
		}
		c[slot[r]].count++;
	}
	qsort(c, nc, sizeof(*c), by_size);
	for (uint32_t k = 0; k < nc; k++)
		slot[c[k].root] = k;
	if (label)
		for (uint32_t v = 0; v < m->n_vertices; v++)
			label[v] = slot[find(parent, v)];
	*n_components = nc;
done:
	free(parent);
	free(slot);
	free(c);
	return st;
}

enum rx_status rx_mesh_keep_component(struct rx_ctx *ctx, const struct rx_mesh *m, uint32_t v,
                                      struct rx_mesh *out)
{
	uint32_t *label = NULL, *remap = NULL, nc, nv = 0, nt = 0;
	enum rx_status st;

	if (!out || out == m)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "mesh keep: bad output");
	memset(out, 0, sizeof(*out));
	if ((st = rx_mesh_validate(ctx, m)) != RX_OK)
		return st;
	if (v >= m->n_vertices)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "mesh keep: vertex %u of %u", v,
		                m->n_vertices);
	label = rx_alloc_array(m->n_vertices, sizeof(*label));
	remap = rx_alloc_array(m->n_vertices, sizeof(*remap));
	if (!label || !remap) {
		st = rx_error(ctx, RX_ERR_NOMEM, "mesh keep: out of memory");
		goto done;
	}
	if ((st = rx_mesh_components(ctx, m, label, &nc)) != RX_OK)
		goto done;
	for (uint32_t i = 0; i < m->n_vertices; i++)
		remap[i] = label[i] == label[v] ? nv++ : UINT32_MAX;
	for (size_t t = 0; t < m->n_triangles; t++)
		nt += remap[m->tri[3 * t]] != UINT32_MAX;
	if ((st = rx_mesh_alloc(ctx, out, nv, nt)) != RX_OK)
		goto done;
	for (uint32_t i = 0; i < m->n_vertices; i++)
		if (remap[i] != UINT32_MAX)
			memcpy(out->xyz + 3 * (size_t)remap[i], m->xyz + 3 * (size_t)i,
			       3 * sizeof(float));
	nt = 0;
	for (size_t t = 0; t < m->n_triangles; t++)
		if (remap[m->tri[3 * t]] != UINT32_MAX) {
			for (int k = 0; k < 3; k++)
				out->tri[3 * (size_t)nt + k] = remap[m->tri[3 * t + k]];
			nt++;
		}
	if (m->pixel_vertex && m->vertex_pixel) {
		size_t np = (size_t)m->width * (size_t)m->height;
		out->width = m->width;
		out->height = m->height;
		out->pixel_vertex = rx_alloc_array(np, sizeof(*out->pixel_vertex));
		out->vertex_pixel = rx_alloc_array((size_t)nv + 1, sizeof(*out->vertex_pixel));
		if (!out->pixel_vertex || !out->vertex_pixel) {
			rx_mesh_free(out);
			st = rx_error(ctx, RX_ERR_NOMEM, "mesh keep: out of memory");
			goto done;
		}
		for (size_t i = 0; i < np; i++) {
			int32_t pv = m->pixel_vertex[i];
			out->pixel_vertex[i] =
			        pv >= 0 && remap[pv] != UINT32_MAX ? (int32_t)remap[pv] : -1;
		}
		for (uint32_t i = 0; i < m->n_vertices; i++)
			if (remap[i] != UINT32_MAX)
				out->vertex_pixel[remap[i]] = m->vertex_pixel[i];
	}
done:
	free(label);
	free(remap);
	return st;
}

enum rx_status rx_mesh_pixel_to_vertex(struct rx_ctx *ctx, const struct rx_mesh *m, double x,
                                       double y, int max_radius, uint32_t *v)
{
	long px, py, best_d2 = -1;
	int32_t best = -1;

	if (!m || !m->pixel_vertex || !v)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "mesh pixel: not a depth mesh");
	if (!isfinite(x) || !isfinite(y) || max_radius < 0 || max_radius > RX_IMAGE_MAX_SIDE)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "mesh pixel: bad position or radius");
	px = lround(x);
	py = lround(y);
	if (px < -max_radius || py < -max_radius || px > m->width + max_radius ||
	    py > m->height + max_radius)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "mesh pixel (%g, %g): outside the frame",
		                x, y);
	/* A square window is enough: any hit in it bounds the search radius. */
	for (long yy = py - max_radius; yy <= py + max_radius; yy++) {
		if (yy < 0 || yy >= m->height)
			continue;
		for (long xx = px - max_radius; xx <= px + max_radius; xx++) {
			long d2 = (xx - px) * (xx - px) + (yy - py) * (yy - py);
			int32_t pv;
			if (xx < 0 || xx >= m->width || d2 > (long)max_radius * max_radius)
				continue;
			pv = m->pixel_vertex[yy * m->width + xx];
			if (pv >= 0 && (best_d2 < 0 || d2 < best_d2)) {
				best_d2 = d2;
				best = pv;
			}
		}
	}
	if (best < 0)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "mesh pixel (%g, %g): no vertex within %d px", x, y, max_radius);
	*v = (uint32_t)best;
	return RX_OK;
}

double rx_mesh_mean_edge(const struct rx_mesh *m)
{
	double s = 0;

	for (size_t t = 0; t < m->n_triangles; t++)
		for (int k = 0; k < 3; k++) {
			const float *a = m->xyz + 3 * (size_t)m->tri[3 * t + k];
			const float *b = m->xyz + 3 * (size_t)m->tri[3 * t + (k + 1) % 3];
			s += sqrt(pow(a[0] - b[0], 2) + pow(a[1] - b[1], 2) + pow(a[2] - b[2], 2));
		}
	return m->n_triangles ? s / (3.0 * m->n_triangles) : 0;
}
