/* Which of the worn mesh's boundary is the garment's own edge (hem,
 * neckline, cuffs) and which is only where the camera stops seeing it (the
 * cloth wrapping round the body out of view, or something in front). Only
 * the first has its partner on the flat garment's outline; the second's
 * partner lies inside it by the hidden width (issue 15). A cloth edge faces
 * the camera; a wrap is seen edge-on; an occlusion has nearer depth just
 * outside it. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/sort.h"
#include "pipeline/map_impl.h"

/* Facing the camera: |cos| between the normal and the line of sight above
 * this. A wrap's last meshed pixels are at 0.2-0.5 (the mesh stops where a
 * 2x2 block spans 3 % of the depth). */
#define RIM_FACING 0.6
/* Something in front: depth just outside nearer by this much (metres). */
#define RIM_IN_FRONT 0.03
/* Leaning away: the sine of the normal's lean towards the outside above
 * this (a side wrapping round the torso leans 25 degrees or more). */
#define RIM_TILT  0.3
#define RIM_REACH 3 /* pixels looked at round a boundary vertex */

struct edge {
	uint32_t a, b;
};

enum rx_status rx_map_rim(struct rx_ctx *ctx, struct rx_map_scene *ms, const struct rx_scene *s)
{
	const struct rx_mesh *m = &ms->mesh;
	size_t nv = m->n_vertices, nt = m->n_triangles, ne = 0;
	struct edge *e = NULL;
	float *nrm = NULL, *cosv = NULL;
	const uint8_t *mask = ms->mask.data && ms->mask.width == m->width ? ms->mask.data : NULL;
	uint8_t *rim = NULL;
	const uint16_t *depth = s->depth.data;

	free(ms->rim);
	ms->rim = NULL;
	e = rx_alloc_array(nt * 3 + 1, sizeof(*e));
	nrm = rx_alloc_array(nv * 3 + 1, sizeof(*nrm));
	rim = rx_alloc_array(nv + 1, 1);
	cosv = rx_alloc_array(nv + 1, sizeof(*cosv));
	if (!e || !nrm || !rim || !cosv)
		goto nomem;
	for (size_t t = 0; t < nt; t++) {
		const uint32_t *v = m->tri + 3 * t;
		const float *a = m->xyz + 3 * (size_t)v[0], *b = m->xyz + 3 * (size_t)v[1],
		            *c = m->xyz + 3 * (size_t)v[2];
		float u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
		float w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
		float n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
		              u[0] * w[1] - u[1] * w[0]};
		for (int k = 0; k < 3; k++) {
			uint32_t i = v[k], j = v[(k + 1) % 3];
			e[ne++] = i < j ? (struct edge){i, j} : (struct edge){j, i};
			for (int c3 = 0; c3 < 3; c3++)
				nrm[3 * (size_t)v[k] + c3] += n[c3]; /* area-weighted */
		}
	}
	_Static_assert(sizeof(struct edge) == 2 * sizeof(uint32_t), "an edge is two indices");
	if (rx_sort_pairs_u32(&e->a, ne, (uint32_t)nv, 0))
		goto nomem;
	for (size_t i = 0; i < ne;) {
		size_t j = i + 1;
		while (j < ne && e[j].a == e[i].a && e[j].b == e[i].b)
			j++;
		if (j - i == 1) /* a side of one triangle only */
			rim[e[i].a] = rim[e[i].b] = 2;
		i = j;
	}
	for (size_t i = 0; i < nv; i++) { /* |cos| to the line of sight, per vertex */
		const float *p = m->xyz + 3 * i, *n = nrm + 3 * i;
		double lp = sqrt((double)p[0] * p[0] + (double)p[1] * p[1] + (double)p[2] * p[2]);
		double ln = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
		cosv[i] = lp > 0 && ln > 0
		                  ? (float)(fabs((double)p[0] * n[0] + (double)p[1] * n[1] +
		                                 (double)p[2] * n[2]) /
		                            (lp * ln))
		                  : 0;
	}
	for (size_t i = 0; i < nv; i++) {
		int px, py, front = 0, outside = 0;
		float cmin = 1;
		double ox = 0, oy = 0, nx = 0, ny = 0, nz = 0, tilt;
		if (rim[i] != 2 || !m->vertex_pixel)
			continue;
		px = (int)(m->vertex_pixel[i] % (uint32_t)m->width);
		py = (int)(m->vertex_pixel[i] / (uint32_t)m->width);
		if (px < RIM_REACH || py < RIM_REACH || px >= m->width - RIM_REACH ||
		    py >= m->height - RIM_REACH)
			continue; /* the frame's edge: nothing known beyond */
		for (int dy = -RIM_REACH; dy <= RIM_REACH; dy++)
			for (int dx = -RIM_REACH; dx <= RIM_REACH; dx++) {
				size_t q = (size_t)(py + dy) * (size_t)m->width + (size_t)(px + dx);
				int32_t vq = m->pixel_vertex[q];
				double d = depth ? depth[q] * s->depth_unit_m : 0;
				if (vq >= 0) {
					const float *n = nrm + 3 * (size_t)vq;
					double ln = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] +
					                 (double)n[2] * n[2]);
					/* towards the camera (-z) */
					double sg = n[2] > 0 ? -1 : 1;
					cmin = cosv[vq] < cmin ? cosv[vq] : cmin;
					if (ln > 0) {
						nx += sg * n[0] / ln;
						ny += sg * n[1] / ln;
						nz += sg * n[2] / ln;
					}
					continue;
				}
				ox += dx;
				oy += dy;
				if (mask && !mask[q])
					outside = 1;
				if (d > 0 && d < m->xyz[3 * i + 2] - RIM_IN_FRONT)
					front = 1;
			}
		/* a hole in the depth is no edge; a wrap is steep somewhere near,
		 * or leans away towards the outside */
		tilt = (nx * ox + ny * oy) /
		       (sqrt(nx * nx + ny * ny + nz * nz) * sqrt(ox * ox + oy * oy) + 1e-30);
		if (outside && !front && cmin >= RIM_FACING && tilt < RIM_TILT)
			rim[i] = 1;
	}
	free(e);
	free(nrm);
	free(cosv);
	ms->rim = rim;
	return RX_OK;
nomem:
	free(cosv);
	free(e);
	free(nrm);
	free(rim);
	return rx_error(ctx, RX_ERR_NOMEM, "map: out of memory");
}
