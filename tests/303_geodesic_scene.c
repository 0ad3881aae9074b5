/* The whole per-scene path on a synth t-shirt: depth mesh of the garment
 * mask, its largest component, contour-like sources, the table. The drape is
 * isometric, so for nearby pairs the geodesic on the depth mesh must match
 * the distance in the flat garment (truth.uv) within a few percent, and
 * never fall below the straight line between the points. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geodesic/geodesic.h"
#include "synth/synth.h"
#include "rxtest.h"

#define N_SRC 24

int main(void)
{
	struct rx_ctx *ctx = NULL;
	struct rx_synth_params sp;
	struct rx_synth_out so;
	struct rx_smooth *sm = NULL;
	struct rx_geodesic *g = NULL;
	struct rx_geodesic_table *t = NULL;
	struct rx_mesh_params mp;
	struct rx_mesh all = {0}, m = {0};
	uint32_t *label = NULL, nc = 0, src[N_SRC], big = 0;
	const float *f;
	double ratio = 0, chord_bad = 0;
	long pairs = 0;

	memset(&so, 0, sizeof(so));
	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	rx_synth_defaults(&sp, RX_GARMENT_TSHIRT, 1);
	sp.noise_scale = 0; /* the ratio wants the surface itself: no noise, */
	sp.fold_scale = 0;  /* and no folds finer than the depth pixels resolve */
	RXT_OK(ctx, rx_synth_generate(ctx, &sp, &so));
	RXT_OK(ctx, rx_smooth_create(ctx, RX_IMPL_CPU, &sm));
	rx_mesh_params_default(&mp);
	RXT_OK(ctx, rx_mesh_from_depth(ctx, sm, &so.scene, NULL, &mp, &all));
	RXT_REQUIRE(all.n_vertices > 0, "mesh");
	label = calloc(all.n_vertices, sizeof(*label));
	RXT_REQUIRE(label != NULL, "memory");
	RXT_OK(ctx, rx_mesh_components(ctx, &all, label, &nc));
	while (label[big])
		big++;
	RXT_OK(ctx, rx_mesh_keep_component(ctx, &all, big, &m));
	fprintf(stderr, "tshirt: %u vertices in %u components, largest %u vertices, %u triangles\n",
	        all.n_vertices, nc, m.n_vertices, m.n_triangles);
	RXT_CHECK(m.n_vertices > 8000 && m.n_vertices < 25000, "about 15K vertices: %u",
	          m.n_vertices);
	RXT_CHECK(m.n_vertices > 0.9 * all.n_vertices, "the largest component is most of it");
	for (int j = 0; j < N_SRC; j++)
		src[j] = (uint32_t)((uint64_t)m.n_vertices * (2 * j + 1) / (2 * N_SRC));
	RXT_OK(ctx, rx_geodesic_create(ctx, RX_IMPL_CPU, &g));
	RXT_OK(ctx, rx_geodesic_table_create(g, &m, src, N_SRC, &t));
	RXT_REQUIRE(t != NULL, "table");
	f = rx_geodesic_table_field(t, NULL, NULL);
	for (uint32_t v = 0; v < m.n_vertices; v += 7)
		for (int j = 0; j < N_SRC; j++) {
			const float *p = m.xyz + 3 * (size_t)v, *q = m.xyz + 3 * (size_t)src[j];
			const float *uv_p =
			        rx_image_f32(&so.truth.uv, (int)(m.vertex_pixel[v] % m.width),
			                     (int)(m.vertex_pixel[v] / m.width));
			const float *uv_q =
			        rx_image_f32(&so.truth.uv, (int)(m.vertex_pixel[src[j]] % m.width),
			                     (int)(m.vertex_pixel[src[j]] / m.width));
			double chord = sqrt(pow(p[0] - q[0], 2) + pow(p[1] - q[1], 2) +
			                    pow(p[2] - q[2], 2));
			double gd = f[(size_t)v * N_SRC + j], flat;
			RXT_CHECK(isfinite(gd), "finite on the component");
			chord_bad += gd < chord * (1 - 1e-4);
			if (uv_p[2] == 0 || uv_q[2] == 0 || chord < 0.03 || chord > 0.10)
				continue;
			flat = hypot(uv_p[0] - uv_q[0], uv_p[1] - uv_q[1]) / so.garment_px_per_m;
			ratio += gd / flat;
			pairs++;
		}
	ratio /= pairs ? pairs : 1;
	fprintf(stderr, "geodesic / flat-garment distance over %ld pairs 3-10 cm apart: %.4f\n",
	        pairs, ratio);
	/* Measured 0.944 (seed 1) and 0.975 (seed 3): the depth surface comes out a
	 * few percent short of the cloth (docs/geodesic.md); 8% still catches a
	 * wrong scale, unit or intrinsics. */
	RXT_CHECK(pairs > 500 && fabs(ratio - 1) < 0.08, "isometry: mean ratio %.4f over %ld",
	          ratio, pairs);
	RXT_CHECK(chord_bad == 0, "%g values below the straight line", chord_bad);
	RXT_CHECK(rx_geodesic_table_matches(t, &m, src, N_SRC), "reusable for its scene");
	rx_geodesic_table_destroy(t);
	rx_geodesic_destroy(g);
	free(label);
	rx_mesh_free(&m);
	rx_mesh_free(&all);
	rx_smooth_destroy(sm);
	rx_synth_free(&so);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
