/* Geodesic fields, the CPU reference: accuracy against analytic geodesics on
 * depth meshes of a plane, a sphere cap and a cylinder (thresholds of issue
 * 5), error falling with refinement, fast marching against Dijkstra, the
 * per-scene table, and argument checks. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geodesic/geodesic.h"
#include "geodesic/shapes.h"
#include "rxtest.h"

struct shape_mesh {
	struct rx_mesh mesh;
	uint32_t source;
	double edge; /* mean edge length */
};

/* The shape's depth mesh and a source at the mask's centroid. */
static enum rx_status make(struct rx_ctx *ctx, enum rx_geodesic_shape s, int scale,
                           struct shape_mesh *out)
{
	struct rx_scene sc;
	struct rx_smooth *sm = NULL;
	struct rx_mesh_params p;
	double sx = 0, sy = 0, n = 0;
	enum rx_status st;

	memset(out, 0, sizeof(*out));
	if ((st = rx_geodesic_shape_scene(ctx, s, scale, 0.001, &sc)) != RX_OK)
		return st;
	for (int y = 0; y < sc.height; y++)
		for (int x = 0; x < sc.width; x++)
			if (*rx_image_u8(&sc.mask, x, y)) {
				sx += x;
				sy += y;
				n++;
			}
	rx_mesh_params_default(&p);
	p.sigma_px *= (float)scale;
	if ((st = rx_smooth_create(ctx, RX_IMPL_CPU, &sm)) == RX_OK &&
	    (st = rx_mesh_from_depth(ctx, sm, &sc, NULL, &p, &out->mesh)) == RX_OK)
		st = rx_mesh_pixel_to_vertex(ctx, &out->mesh, sx / n, sy / n, 4, &out->source);
	if (st == RX_OK)
		out->edge = rx_mesh_mean_edge(&out->mesh);
	rx_smooth_destroy(sm);
	rx_scene_free(&sc);
	return st;
}

/* Mean relative error of field (stride apart) from source, beyond excl
 * edge lengths. */
static double rel_err(enum rx_geodesic_shape s, const struct shape_mesh *sm, const float *field,
                      size_t stride, uint32_t source, double excl)
{
	const struct rx_mesh *m = &sm->mesh;
	const float *q = m->xyz + 3 * (size_t)source;
	double sum = 0;
	long n = 0;

	for (uint32_t v = 0; v < m->n_vertices; v++) {
		double ex = rx_geodesic_shape_exact(s, m->xyz + 3 * (size_t)v, q);
		if (ex <= excl * sm->edge)
			continue;
		sum += fabs(field[(size_t)v * stride] - ex) / ex;
		n++;
	}
	return n ? sum / n : INFINITY;
}

/* The measure (beyond 4 edge lengths of the source) and the same
 * beyond 12, past the start ball of RX_GEODESIC_INIT_RINGS rings, so the
 * exactly initialised vertices cannot carry the mean. */
static void accuracy(struct rx_ctx *ctx, struct rx_geodesic *g, enum rx_geodesic_shape s,
                     double limit)
{
	const char *name = rx_geodesic_shape_name(s);
	double err[2] = {0, 0}, far = 0, dij = 0;

	for (int k = 0; k < 2; k++) {
		struct shape_mesh sm;
		float *d = NULL, *dd = NULL;
		RXT_OK(ctx, make(ctx, s, k + 1, &sm));
		d = calloc(sm.mesh.n_vertices + 1, sizeof(*d));
		dd = calloc(sm.mesh.n_vertices + 1, sizeof(*dd));
		if (d && dd && sm.mesh.n_vertices) {
			RXT_OK(ctx, rx_geodesic_fields(g, &sm.mesh, &sm.source, 1, d));
			err[k] = rel_err(s, &sm, d, 1, sm.source, 4);
			if (k == 0) {
				far = rel_err(s, &sm, d, 1, sm.source, 12);
				RXT_OK(ctx, rx_geodesic_dijkstra(ctx, &sm.mesh, sm.source, dd));
				dij = rel_err(s, &sm, dd, 1, sm.source, 4);
			}
		}
		fprintf(stderr, "%s scale %d: %u vertices, edge %.2f mm: fmm mean rel err %.4f%%",
		        name, k + 1, sm.mesh.n_vertices, 1e3 * sm.edge, 100 * err[k]);
		if (k == 0)
			fprintf(stderr, " (beyond 12 edges %.4f%%), dijkstra %.3f%%", 100 * far,
			        100 * dij);
		fputc('\n', stderr);
		free(d);
		free(dd);
		rx_mesh_free(&sm.mesh);
	}
	RXT_CHECK(err[0] <= limit, "%s: mean relative error %.4f%% > %.2f%%", name, 100 * err[0],
	          100 * limit);
	RXT_CHECK(far <= limit, "%s: beyond the start ball %.4f%% > %.2f%%", name, 100 * far,
	          100 * limit);
	RXT_CHECK(err[1] < err[0], "%s: refining does not lower the error (%.4f%% -> %.4f%%)", name,
	          100 * err[0], 100 * err[1]);
	RXT_CHECK(dij > 5 * err[0],
	          "%s: dijkstra (%.3f%%) not far worse than fast marching (%.3f%%)", name,
	          100 * dij, 100 * err[0]);
}

/* The per-scene table: N × n matches single-source fields, n × n is
 * symmetric with a zero diagonal, the match check tells meshes apart. */
static void table(struct rx_ctx *ctx, struct rx_geodesic *g)
{
	struct shape_mesh sm;
	struct rx_geodesic_table *t = NULL;
	uint32_t src[5], nv = 0, ns = 0;
	float *one = NULL;

	RXT_OK(ctx, make(ctx, RX_SHAPE_SPHERE_CAP, 1, &sm));
	for (int j = 0; j < 5; j++)
		src[j] = (uint32_t)((uint64_t)sm.mesh.n_vertices * (j + 1) / 6);
	RXT_OK(ctx, rx_geodesic_table_create(g, &sm.mesh, src, 5, &t));
	one = calloc(sm.mesh.n_vertices + 1, sizeof(*one));
	if (t && one) {
		const float *f = rx_geodesic_table_field(t, &nv, &ns);
		const float *c = rx_geodesic_table_sources(t);
		int same = 1, sym = 1;
		RXT_CHECK(nv == sm.mesh.n_vertices && ns == 5, "table size %u × %u", nv, ns);
		RXT_OK(ctx, rx_geodesic_fields(g, &sm.mesh, &src[3], 1, one));
		for (uint32_t v = 0; v < nv; v++)
			same &= f[(size_t)v * 5 + 3] == one[v];
		RXT_CHECK(same, "column 3 is the field of source 3");
		for (int i = 0; i < 5; i++)
			for (int j = 0; j < 5; j++) {
				sym &= c[i * 5 + j] == c[j * 5 + i];
				sym &= i == j ? c[i * 5 + j] == 0 : c[i * 5 + j] > 0;
				sym &= fabsf(c[i * 5 + j] - f[(size_t)src[i] * 5 + j]) <=
				       0.01f * c[i * 5 + j];
			}
		RXT_CHECK(sym, "n × n: symmetric, zero diagonal, close to the fields");
		RXT_CHECK(rx_geodesic_table_matches(t, &sm.mesh, src, 5), "matches its mesh");
		src[0]++;
		RXT_CHECK(!rx_geodesic_table_matches(t, &sm.mesh, src, 5), "other sources");
		src[0]--;
		sm.mesh.xyz[7] += 1e-3f;
		RXT_CHECK(!rx_geodesic_table_matches(t, &sm.mesh, src, 5), "a moved vertex");
	}
	free(one);
	rx_geodesic_table_destroy(t);
	rx_mesh_free(&sm.mesh);
}

static void args(struct rx_ctx *ctx, struct rx_geodesic *g)
{
	struct shape_mesh sm;
	float d[4];
	uint32_t src = 0;

	RXT_OK(ctx, make(ctx, RX_SHAPE_PLANE, 1, &sm));
	RXT_CHECK(rx_geodesic_fields(g, &sm.mesh, &src, 0, d) == RX_ERR_INVALID_ARG, "0 sources");
	RXT_CHECK(rx_geodesic_fields(g, &sm.mesh, NULL, 1, d) == RX_ERR_INVALID_ARG,
	          "NULL sources");
	RXT_CHECK(rx_geodesic_fields(g, &sm.mesh, &src, 1, NULL) == RX_ERR_INVALID_ARG, "NULL out");
	src = sm.mesh.n_vertices;
	RXT_CHECK(rx_geodesic_fields(g, &sm.mesh, &src, 1, d) == RX_ERR_INVALID_ARG, "bad source");
	RXT_CHECK(rx_geodesic_dijkstra(ctx, &sm.mesh, src, d) == RX_ERR_INVALID_ARG, "bad source");
	RXT_CHECK(rx_geodesic_set_tolerance(g, 0, 10) == RX_ERR_INVALID_ARG, "tolerance 0");
	RXT_CHECK(rx_geodesic_set_tolerance(g, NAN, 10) == RX_ERR_INVALID_ARG, "tolerance NaN");
	RXT_CHECK(rx_geodesic_set_tolerance(g, 1e-5, -1) == RX_ERR_INVALID_ARG, "cap -1");
	rx_mesh_free(&sm.mesh);
}

int main(void)
{
	struct rx_ctx *ctx = NULL;
	struct rx_geodesic *g = NULL;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	RXT_REQUIRE(rx_geodesic_create(ctx, RX_IMPL_CPU, &g) == RX_OK, "cpu: %s",
	            rx_ctx_errmsg(ctx));
	accuracy(ctx, g, RX_SHAPE_PLANE, 0.005);
	accuracy(ctx, g, RX_SHAPE_SPHERE_CAP, 0.012);
	accuracy(ctx, g, RX_SHAPE_CYLINDER, 0.012);
	table(ctx, g);
	args(ctx, g);
	rx_geodesic_destroy(g);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
