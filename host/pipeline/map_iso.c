/* The isometric refinement's scene part (map_refine.c says what it is):
 * for the fine mesh and its coarse level (map_coarse.c) each triangle laid
 * flat in its own plane, the data weights from the rim, the matrix (the
 * coarse level's ordered and factored; the fine one's solved on it when
 * there is a coarse level). None of it depends on the garment: made once
 * per scene, beside the garment's registration in a frame. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pipeline/map_impl.h"

/* Measured on retex eval (docs/eval.md): */
#define REFINE_W_INITIAL  2e-4 /* against a side's weight 1: placement only */
#define REFINE_W_EDGE     2.0  /* cloth edge onto the flat outline */
#define REFINE_W_INSIDE   0.5  /* outside the flat mask back onto it */
#define REFINE_COARSE_MIN 2000

/* The data terms' weights, fixed so that the matrix is factored once:
 * every vertex weakly to the initial mapping, a cloth edge's vertex onto
 * the flat outline, another boundary vertex (a wrap, an occlusion) back
 * into the flat mask. */
static double data_weight(uint8_t rim, const double w[3])
{
	return w[0] + (rim == 1 ? w[1] : rim == 2 ? w[2] : 0);
}

static void level_free(struct rx_map_iso_level *l)
{
	rx_map_lap_destroy(l->lap);
	free(l->p);
	free(l->keep);
	free(l->w);
}

void rx_map_iso_free(struct rx_map_iso *iso)
{
	if (!iso)
		return;
	level_free(&iso->fine);
	level_free(&iso->coarse);
	rx_map_coarse_destroy(iso->co);
	free(iso);
}

/* Each triangle of mesh m laid flat in its own plane; the weights, the
 * matrix ordered and factored. */
static enum rx_status level_create(struct rx_ctx *ctx, const struct rx_mesh *m, const uint8_t *rim,
                                   const double wt[3], int factor, struct rx_map_iso_level *l)
{
	size_t nv = m->n_vertices, nt = m->n_triangles;

	l->nv = nv;
	l->nt = nt;
	l->tri = m->tri;
	l->rim = rim;
	memcpy(l->wt, wt, sizeof(l->wt));
	if (!(l->p = rx_alloc_array(nt + 1, sizeof(*l->p))) ||
	    !(l->keep = rx_alloc_array(nt + 1, 1)) ||
	    !(l->w = rx_alloc_array(nv + 1, sizeof(double))))
		return rx_error(ctx, RX_ERR_NOMEM, "map: out of memory");
	for (size_t t = 0; t < nt; t++) {
		const uint32_t *v = m->tri + 3 * t;
		const float *a0 = m->xyz + 3 * (size_t)v[0], *a1 = m->xyz + 3 * (size_t)v[1],
		            *a2 = m->xyz + 3 * (size_t)v[2];
		double e1[3] = {(double)a1[0] - a0[0], (double)a1[1] - a0[1],
		                (double)a1[2] - a0[2]};
		double e2[3] = {(double)a2[0] - a0[0], (double)a2[1] - a0[1],
		                (double)a2[2] - a0[2]};
		double l1 = sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
		double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
		               e1[0] * e2[1] - e1[1] * e2[0]};
		double ln = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
		if (l1 <= 0 || ln <= 1e-12 * l1 * l1)
			continue; /* no extent: nothing to keep rigid */
		l->p[t][1][0] = l1;
		l->p[t][2][0] = (e2[0] * e1[0] + e2[1] * e1[1] + e2[2] * e1[2]) / l1;
		l->p[t][2][1] = ln / l1;
		l->keep[t] = 1;
	}
	for (size_t i = 0; i < nv; i++)
		l->w[i] = data_weight(rim[i], wt);
	return rx_map_lap_create(ctx, nv, m->tri, l->keep, nt, l->w, factor, &l->lap);
}

/* The scene's part of the refinement (it does not depend on the garment):
 * both levels' flat triangles, weights and matrices. */
enum rx_status rx_map_scene_isometric(struct rx_map_scene *ms)
{
	const double w[3] = {REFINE_W_INITIAL, REFINE_W_EDGE, REFINE_W_INSIDE};
	/* a quarter of the vertices, half of the outline's: the data terms'
	 * share of the energy kept against the sides' (which keep theirs:
	 * a quarter as many, each twice as long) */
	const double wc[3] = {4 * REFINE_W_INITIAL, 2 * REFINE_W_EDGE, 2 * REFINE_W_INSIDE};
	struct rx_map_iso *iso;
	enum rx_status st;

	if (ms->iso)
		return RX_OK;
	if (!ms->finished || !ms->rim)
		return rx_error(ms->ctx, RX_ERR_INVALID_ARG, "map: isometric part before the mesh");
	if (!(iso = rx_alloc_array(1, sizeof(*iso))))
		return rx_error(ms->ctx, RX_ERR_NOMEM, "map: out of memory");
	if (ms->mesh.n_vertices >= REFINE_COARSE_MIN) {
		if ((st = rx_map_coarse_create(ms->ctx, &ms->mesh, ms->rim, &iso->co)) != RX_OK)
			goto fail;
		if (!iso->co->mesh.n_triangles) { /* nothing meshed at two pixels */
			rx_map_coarse_destroy(iso->co);
			iso->co = NULL;
		} else if ((st = level_create(ms->ctx, &iso->co->mesh, iso->co->rim, wc, 1,
		                              &iso->coarse)) != RX_OK)
			goto fail;
	}
	/* with a coarse level the fine one is solved on it (rx_map_lap_solve_2grid) */
	if ((st = level_create(ms->ctx, &ms->mesh, ms->rim, w, !iso->co, &iso->fine)) != RX_OK)
		goto fail;
	ms->iso = iso;
	return RX_OK;
fail:
	rx_map_iso_free(iso);
	return st;
}
