/* The depth mesh against the synth's own worn surface (grid_xyz, meshed and
 * marched the same way), on a fold-free, noise-free t-shirt: why mesh
 * geodesics came out 3-6 % short of the flat garment (docs/tps.md,
 * "Diagnosis").
 *  - Depth at the garment's steep sides (true normal 73-80° from the view
 *    ray): local-linear smoothing keeps it within a few mm of the surface
 *    (the plain masked mean was 8.6 mm too near).
 *  - Crease triangles: where the sleeve meets the torso the visible surface
 *    folds into a concave crease that hides cloth; the mesh joins the two
 *    sides (their cloth > 5 cm apart in the flat). With those triangles
 *    removed by the truth, mesh geodesics match the true surface's within
 *    2 %; with them they are about 10 % short (printed). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geodesic/geodesic.h"
#include "rxtest.h"
#include "synth/synth.h"

#define N_SRC 24

/* The worn grid as a mesh; node_vertex[k]: vertex of grid node k or -1. */
static enum rx_status grid_mesh(struct rx_ctx *ctx, const struct rx_synth_out *o, struct rx_mesh *m,
                                int32_t *node_vertex)
{
	const int w = o->grid_w, h = o->grid_h;
	uint32_t nv = 0, nt = 0;
	enum rx_status st;

	for (int k = 0; k < w * h; k++)
		node_vertex[k] = -1;
	for (int pass = 0; pass < 2; pass++) {
		nt = 0;
		for (int j = 0; j + 1 < h; j++)
			for (int i = 0; i + 1 < w; i++) {
				int a = j * w + i, c[4] = {a, a + 1, a + w, a + w + 1};
				if (!o->grid_inside[c[0]] || !o->grid_inside[c[1]] ||
				    !o->grid_inside[c[2]] || !o->grid_inside[c[3]])
					continue;
				for (int q = 0; pass == 0 && q < 4; q++)
					if (node_vertex[c[q]] < 0)
						node_vertex[c[q]] = (int32_t)nv++;
				if (pass == 1) {
					const uint32_t t6[6] = {(uint32_t)node_vertex[c[0]],
					                        (uint32_t)node_vertex[c[2]],
					                        (uint32_t)node_vertex[c[3]],
					                        (uint32_t)node_vertex[c[0]],
					                        (uint32_t)node_vertex[c[3]],
					                        (uint32_t)node_vertex[c[1]]};
					memcpy(m->tri + 3 * (size_t)nt, t6, sizeof(t6));
				}
				nt += 2;
			}
		if (pass == 0 && (st = rx_mesh_alloc(ctx, m, nv, nt)) != RX_OK)
			return st;
	}
	for (int k = 0; k < w * h; k++)
		if (node_vertex[k] >= 0)
			memcpy(m->xyz + 3 * (size_t)node_vertex[k], o->grid_xyz + 3 * (size_t)k,
			       3 * sizeof(float));
	return RX_OK;
}

/* Grid node of a garment coordinate (nearest), or -1. */
static int node_of(const struct rx_synth_out *o, const float *uv)
{
	int i = (int)lround((uv[0] - o->grid_origin_px[0]) / o->grid_step_px);
	int j = (int)lround((uv[1] - o->grid_origin_px[1]) / o->grid_step_px);
	return i < 1 || j < 1 || i + 1 >= o->grid_w || j + 1 >= o->grid_h ? -1 : j * o->grid_w + i;
}

/* |cos| between the true normal at grid node k and the view ray. */
static double view_cos(const struct rx_synth_out *o, int k)
{
	const float *p = o->grid_xyz + 3 * (size_t)k, *xp = p + 3, *xm = p - 3,
	            *yp = p + 3 * (size_t)o->grid_w, *ym = p - 3 * (size_t)o->grid_w;
	double a[3], b[3], n[3], pn = 0, nn = 0, pp = 0;

	for (int c = 0; c < 3; c++) {
		a[c] = xp[c] - xm[c];
		b[c] = yp[c] - ym[c];
	}
	n[0] = a[1] * b[2] - a[2] * b[1];
	n[1] = a[2] * b[0] - a[0] * b[2];
	n[2] = a[0] * b[1] - a[1] * b[0];
	for (int c = 0; c < 3; c++) {
		pn += p[c] * n[c];
		nn += n[c] * n[c];
		pp += p[c] * p[c];
	}
	return nn > 0 && pp > 0 ? fabs(pn) / sqrt(nn * pp) : NAN;
}

static const float *uv_of(const struct rx_synth_out *o, const struct rx_mesh *m, uint32_t v)
{
	return (const float *)o->truth.uv.data + 3 * (size_t)m->vertex_pixel[v];
}

/* Drops triangles with an edge whose cloth is > 2 × its length + 5 mm apart
 * in the flat garment (or off the garment); returns how many. */
static uint32_t cut_creases(const struct rx_synth_out *o, struct rx_mesh *m)
{
	uint32_t k = 0, n0 = m->n_triangles;

	for (uint32_t t = 0; t < n0; t++) {
		int bad = 0;
		for (int q = 0; q < 3; q++) {
			uint32_t a = m->tri[3 * t + q], b = m->tri[3 * t + (q + 1) % 3];
			const float *ua = uv_of(o, m, a), *ub = uv_of(o, m, b);
			const float *A = m->xyz + 3 * (size_t)a, *B = m->xyz + 3 * (size_t)b;
			double e = sqrt(pow(A[0] - B[0], 2) + pow(A[1] - B[1], 2) +
			                pow(A[2] - B[2], 2));
			bad |= ua[2] != 1.0f || ub[2] != 1.0f ||
			       hypot(ua[0] - ub[0], ua[1] - ub[1]) / o->garment_px_per_m >
			               2 * e + 0.005;
		}
		if (!bad)
			memmove(m->tri + 3 * (size_t)k++, m->tri + 3 * (size_t)t,
			        3 * sizeof(uint32_t));
	}
	m->n_triangles = k;
	return n0 - k;
}

/* Mean mesh-geodesic / true-surface-geodesic over pairs 3-10 cm apart. */
static double ratio(struct rx_ctx *ctx, const struct rx_synth_out *o, const struct rx_mesh *m,
                    const struct rx_mesh *gm, const int32_t *node_vertex, long *pairs)
{
	struct rx_geodesic *g = NULL;
	uint32_t src[N_SRC], gsrc[N_SRC];
	float *f = NULL, *fg = NULL;
	double sum = 0;
	int ns = 0;

	*pairs = 0;
	for (int j = 0; ns < N_SRC && j < 4 * N_SRC; j++) {
		uint32_t v = (uint32_t)((uint64_t)m->n_vertices * (2 * j + 1) / (8 * N_SRC));
		int k = uv_of(o, m, v)[2] == 1.0f ? node_of(o, uv_of(o, m, v)) : -1;
		if (k < 0 || node_vertex[k] < 0)
			continue;
		src[ns] = v;
		gsrc[ns++] = (uint32_t)node_vertex[k];
	}
	f = malloc(sizeof(float) * m->n_vertices * (size_t)ns);
	fg = malloc(sizeof(float) * gm->n_vertices * (size_t)ns);
	if (!f || !fg || ns < 8 || rx_geodesic_create(ctx, RX_IMPL_CPU, &g) != RX_OK ||
	    rx_geodesic_fields(g, m, src, (size_t)ns, f) != RX_OK ||
	    rx_geodesic_fields(g, gm, gsrc, (size_t)ns, fg) != RX_OK)
		goto done;
	for (uint32_t v = 0; v < m->n_vertices; v += 3) {
		int k = uv_of(o, m, v)[2] == 1.0f ? node_of(o, uv_of(o, m, v)) : -1;
		if (k < 0 || node_vertex[k] < 0)
			continue;
		for (int j = 0; j < ns; j++) {
			const float *a = m->xyz + 3 * (size_t)v, *b = m->xyz + 3 * (size_t)src[j];
			double chord = sqrt(pow(a[0] - b[0], 2) + pow(a[1] - b[1], 2) +
			                    pow(a[2] - b[2], 2));
			double gd = f[(size_t)v * ns + j], gg = fg[(size_t)node_vertex[k] * ns + j];
			if (chord < 0.03 || chord > 0.10 || !isfinite(gd) || !isfinite(gg) ||
			    gg <= 0)
				continue;
			sum += gd / gg;
			(*pairs)++;
		}
	}
done:
	rx_geodesic_destroy(g);
	free(f);
	free(fg);
	return *pairs ? sum / (double)*pairs : NAN;
}

int main(void)
{
	struct rx_ctx *ctx = NULL;
	struct rx_synth_params sp;
	struct rx_synth_out so;
	struct rx_smooth *sm = NULL;
	struct rx_mesh_params mp;
	struct rx_mesh all = {0}, m = {0}, gm = {0};
	uint32_t *label = NULL, nc = 0, big = 0, cut;
	int32_t *node_vertex = NULL;
	double steep_dz = 0, r_all, r_cut;
	long steep_n = 0, pairs_all, pairs_cut;

	memset(&so, 0, sizeof(so));
	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	rx_synth_defaults(&sp, RX_GARMENT_TSHIRT, 1);
	sp.noise_scale = 0;
	sp.fold_scale = 0;
	RXT_OK(ctx, rx_synth_generate(ctx, &sp, &so));
	RXT_OK(ctx, rx_smooth_create(ctx, RX_IMPL_CPU, &sm));
	rx_mesh_params_default(&mp);
	RXT_OK(ctx, rx_mesh_from_depth(ctx, sm, &so.scene, NULL, &mp, &all));
	RXT_REQUIRE(all.n_vertices > 0, "mesh");
	label = calloc(all.n_vertices, sizeof(*label));
	node_vertex = calloc((size_t)so.grid_w * so.grid_h, sizeof(*node_vertex));
	RXT_REQUIRE(label && node_vertex, "memory");
	RXT_OK(ctx, rx_mesh_components(ctx, &all, label, &nc));
	while (label[big])
		big++;
	RXT_OK(ctx, rx_mesh_keep_component(ctx, &all, big, &m));
	RXT_OK(ctx, grid_mesh(ctx, &so, &gm, node_vertex));
	for (uint32_t v = 0; v < m.n_vertices; v++) {
		int k = uv_of(&so, &m, v)[2] == 1.0f ? node_of(&so, uv_of(&so, &m, v)) : -1;
		double c = k >= 0 ? view_cos(&so, k) : NAN;
		if (!(c > 0.17 && c <= 0.3))
			continue;
		steep_dz += (double)m.xyz[3 * (size_t)v + 2] - so.grid_xyz[3 * (size_t)k + 2];
		steep_n++;
	}
	steep_dz = steep_n ? 1000 * steep_dz / (double)steep_n : NAN;
	r_all = ratio(ctx, &so, &m, &gm, node_vertex, &pairs_all);
	cut = cut_creases(&so, &m);
	r_cut = ratio(ctx, &so, &m, &gm, node_vertex, &pairs_cut);
	fprintf(stderr,
	        "steep sides (%ld vertices): mean depth error %+.2f mm; mesh / true-surface "
	        "geodesic %.4f over %ld pairs, %.4f over %ld with the %u crease triangles cut\n",
	        steep_n, steep_dz, r_all, pairs_all, r_cut, pairs_cut, cut);
	RXT_CHECK(steep_n > 100 && fabs(steep_dz) < 3, "steep sides: %+.2f mm over %ld", steep_dz,
	          steep_n);
	RXT_CHECK(pairs_cut > 2000 && fabs(r_cut - 1) < 0.02, "crease-free ratio %.4f over %ld",
	          r_cut, pairs_cut);
	RXT_CHECK(cut < m.n_triangles / 50, "%u crease triangles of %u", cut, m.n_triangles);
	free(label);
	free(node_vertex);
	rx_mesh_free(&m);
	rx_mesh_free(&all);
	rx_mesh_free(&gm);
	rx_smooth_destroy(sm);
	rx_synth_free(&so);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
