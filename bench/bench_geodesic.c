/* retex bench geodesic: accuracy on the analytic shapes (mean relative error
 * against the exact geodesic, beyond 4 edge lengths of the source), the 120
 * contour sources of a synth tshirt scene (CPU fast marching one source after
 * another, the sources split over the online CPUs; the batched CPU sweeping
 * solver; the batched OpenCL solver), and one source on a 631K-vertex torus. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench/bench.h"
#include "geodesic/geodesic.h"
#include "geodesic/shapes.h"
#include "synth/synth.h"

/* cpu-fmm (the reference), cpu-sweep (the batched CPU solver), opencl. */
enum { N_IMPLS = 3 };

struct geo_case {
	struct rx_geodesic *g;
	const struct rx_mesh *m;
	const uint32_t *src;
	size_t n;
	float *dist;
	double cpu_ms; /* least process CPU time of a call, every thread's */
};

/* Also the least process CPU time of a call (all threads, PoCL's included):
 * on a loaded machine wall time mostly measures the other jobs, CPU time much
 * less so. */
static enum rx_status run_fields(void *arg)
{
	struct geo_case *c = arg;
	double t0 = rx_bench_cpu_ms();
	enum rx_status st = rx_geodesic_fields(c->g, c->m, c->src, c->n, c->dist);
	double t = rx_bench_cpu_ms() - t0;
	if (!(c->cpu_ms <= t))
		c->cpu_ms = t;
	return st;
}

/* Times the fields of src on m with every implementation; metrics common to
 * all, and the accuracy when shape >= 0. */
static enum rx_status time_impls(struct rx_bench *b, struct rx_geodesic **impls, const char *name,
                                 const struct rx_mesh *m, const uint32_t *src, size_t n, int shape)
{
	static const char *impl_names[N_IMPLS] = {"cpu-fmm", "cpu-sweep", "opencl"};
	struct rx_ctx *ctx = rx_bench_ctx(b);
	double edge = shape >= 0 ? rx_mesh_mean_edge(m) : 0;
	float *dist = rx_alloc_array((size_t)m->n_vertices * n, sizeof(*dist));
	enum rx_status st = RX_OK;

	if (!dist)
		return rx_error(ctx, RX_ERR_NOMEM, "bench geodesic: out of memory");
	for (int k = 0; k < N_IMPLS && st == RX_OK; k++) {
		struct geo_case c = {impls[k], m, src, n, dist, NAN};
		struct rx_bench_result r;
		if (!impls[k])
			continue;
		memset(&r, 0, sizeof(r));
		snprintf(r.case_name, sizeof(r.case_name), "%s", name);
		snprintf(r.impl, sizeof(r.impl), "%s", impl_names[k]);
		if ((st = rx_bench_time(b, run_fields, &c, &r)) != RX_OK)
			break;
		if (!r.runs) /* not asked for (--impl) */
			continue;
		rx_bench_metric(&r, "vertices", m->n_vertices);
		rx_bench_metric(&r, "triangles", m->n_triangles);
		rx_bench_metric(&r, "sources", (double)n);
		rx_bench_metric(&r, "cpu_ms_min", c.cpu_ms);
		rx_bench_metric(&r, "vertex_updates_per_s",
		                (double)m->n_vertices * (double)n / (r.median_ms * 1e-3));
		if (k > 0)
			rx_bench_metric(&r, "sweeps", rx_geodesic_iterations(impls[k]));
		if (shape >= 0) {
			const float *q = m->xyz + 3 * (size_t)src[0];
			double sum = 0;
			long cnt = 0;
			for (uint32_t v = 0; v < m->n_vertices; v++) {
				double ex = rx_geodesic_shape_exact((enum rx_geodesic_shape)shape,
				                                    m->xyz + 3 * (size_t)v, q);
				if (ex <= 4 * edge)
					continue;
				sum += fabs(dist[(size_t)v * n] - ex) / ex;
				cnt++;
			}
			rx_bench_metric(&r, "mean_rel_err", cnt ? sum / cnt : NAN);
			rx_bench_metric(&r, "edge_mm", 1e3 * edge);
		}
		st = rx_bench_add(b, &r);
	}
	free(dist);
	return st;
}

/* The depth mesh of a scene, its largest component. */
static enum rx_status scene_mesh(struct rx_ctx *ctx, const struct rx_scene *s, struct rx_mesh *out)
{
	struct rx_smooth *sm = NULL;
	struct rx_mesh_params p;
	struct rx_mesh all = {0};
	uint32_t *label = NULL, nc, keep = 0;
	enum rx_status st;

	rx_mesh_params_default(&p);
	if ((st = rx_smooth_create(ctx, RX_IMPL_CPU, &sm)) != RX_OK ||
	    (st = rx_mesh_from_depth(ctx, sm, s, NULL, &p, &all)) != RX_OK)
		goto done;
	if (!(label = rx_alloc_array(all.n_vertices, sizeof(*label)))) {
		st = rx_error(ctx, RX_ERR_NOMEM, "bench geodesic: out of memory");
		goto done;
	}
	if ((st = rx_mesh_components(ctx, &all, label, &nc)) != RX_OK)
		goto done;
	while (label[keep] != 0)
		keep++;
	st = rx_mesh_keep_component(ctx, &all, keep, out);
done:
	free(label);
	rx_mesh_free(&all);
	rx_smooth_destroy(sm);
	return st;
}

struct angle_vertex {
	double a;
	uint32_t v;
};

static int by_angle(const void *x, const void *y)
{
	const struct angle_vertex *p = x, *q = y;
	return p->a < q->a ? -1 : p->a > q->a;
}

/* Stand-in for the contour (issue 4): n boundary vertices of the depth mesh
 * evenly spaced in angle around the mask's centroid. A boundary vertex is one
 * whose pixel has a 4-neighbour without a vertex. */
static enum rx_status contour_sources(struct rx_ctx *ctx, const struct rx_mesh *m, uint32_t *src,
                                      size_t n)
{
	struct angle_vertex *b = rx_alloc_array(m->n_vertices, sizeof(*b));
	double cx = 0, cy = 0;
	size_t nb = 0;

	if (!b)
		return rx_error(ctx, RX_ERR_NOMEM, "bench geodesic: out of memory");
	for (uint32_t v = 0; v < m->n_vertices; v++) {
		cx += m->vertex_pixel[v] % (uint32_t)m->width;
		cy += m->vertex_pixel[v] / (uint32_t)m->width;
	}
	cx /= m->n_vertices;
	cy /= m->n_vertices;
	for (uint32_t v = 0; v < m->n_vertices; v++) {
		int x = (int)(m->vertex_pixel[v] % (uint32_t)m->width);
		int y = (int)(m->vertex_pixel[v] / (uint32_t)m->width), edge = 0;
		static const int d[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
		for (int k = 0; k < 4; k++) {
			int xx = x + d[k][0], yy = y + d[k][1];
			edge |= xx < 0 || yy < 0 || xx >= m->width || yy >= m->height ||
			        m->pixel_vertex[yy * m->width + xx] < 0;
		}
		if (edge)
			b[nb++] = (struct angle_vertex){atan2(y - cy, x - cx), v};
	}
	if (nb < n) {
		free(b);
		return rx_error(ctx, RX_ERR_INTERNAL, "bench geodesic: %zu boundary vertices", nb);
	}
	qsort(b, nb, sizeof(*b), by_angle);
	for (size_t j = 0; j < n; j++)
		src[j] = b[j * nb / n].v;
	free(b);
	return RX_OK;
}

enum rx_status rx_bench_torus(struct rx_ctx *ctx, uint32_t nu, uint32_t nv, struct rx_mesh *m)
{
	enum rx_status st;

	if ((st = rx_mesh_alloc(ctx, m, nu * nv, 2 * nu * nv)) != RX_OK)
		return st;
	for (uint32_t i = 0; i < nu; i++)
		for (uint32_t j = 0; j < nv; j++) {
			double a = 2 * M_PI * i / nu, c = 2 * M_PI * j / nv;
			float *p = m->xyz + 3 * ((size_t)i * nv + j);
			uint32_t *t = m->tri + 6 * ((size_t)i * nv + j);
			uint32_t v00 = i * nv + j, v01 = i * nv + (j + 1) % nv;
			uint32_t v10 = ((i + 1) % nu) * nv + j,
			         v11 = ((i + 1) % nu) * nv + (j + 1) % nv;
			p[0] = (float)((0.3 + 0.1 * cos(c)) * cos(a));
			p[1] = (float)((0.3 + 0.1 * cos(c)) * sin(a));
			p[2] = (float)(0.1 * sin(c));
			t[0] = v00, t[1] = v10, t[2] = v11, t[3] = v00, t[4] = v11, t[5] = v01;
		}
	return RX_OK;
}

enum rx_status rx_bench_geodesic(struct rx_bench *b)
{
	struct rx_ctx *ctx = rx_bench_ctx(b);
	struct rx_geodesic *impls[N_IMPLS] = {NULL, NULL, NULL};
	struct rx_synth_params sp;
	struct rx_synth_out so;
	struct rx_mesh m = {0};
	uint32_t src[120];
	enum rx_status st;

	memset(&so, 0, sizeof(so));
	if ((st = rx_geodesic_create(ctx, RX_IMPL_CPU, &impls[0])) != RX_OK)
		return st;
	if ((st = rx_geodesic_create_named(ctx, "cpu-sweep", &impls[1])) != RX_OK)
		goto done;
	if ((st = rx_geodesic_create(ctx, RX_IMPL_OPENCL, &impls[2])) != RX_OK) {
		fprintf(stderr, "bench geodesic: no opencl: %s\n", rx_ctx_errmsg(ctx));
		impls[2] = NULL;
	}
	for (int s = 0; s < 3; s++) {
		static const enum rx_geodesic_shape order[3] = {RX_SHAPE_SPHERE_CAP,
		                                                RX_SHAPE_CYLINDER, RX_SHAPE_PLANE};
		enum rx_geodesic_shape shape = order[s];
		struct rx_scene sc;
		double sx = 0, sy = 0, cnt = 0;
		if ((st = rx_geodesic_shape_scene(ctx, shape, 1, 0.001, &sc)) != RX_OK)
			goto done;
		for (int y = 0; y < sc.height; y++)
			for (int x = 0; x < sc.width; x++)
				if (*rx_image_u8(&sc.mask, x, y)) {
					sx += x;
					sy += y;
					cnt++;
				}
		st = scene_mesh(ctx, &sc, &m);
		rx_scene_free(&sc);
		if (st == RX_OK)
			st = rx_mesh_pixel_to_vertex(ctx, &m, sx / cnt, sy / cnt, 4, &src[0]);
		if (st == RX_OK)
			st = time_impls(b, impls, rx_geodesic_shape_name(shape), &m, src, 1,
			                (int)shape);
		rx_mesh_free(&m);
		if (st != RX_OK)
			goto done;
	}
	rx_synth_defaults(&sp, RX_GARMENT_TSHIRT, 1);
	if ((st = rx_synth_generate(ctx, &sp, &so)) != RX_OK ||
	    (st = scene_mesh(ctx, &so.scene, &m)) != RX_OK ||
	    (st = contour_sources(ctx, &m, src, 120)) != RX_OK ||
	    (st = time_impls(b, impls, "tshirt-120", &m, src, 120, -1)) != RX_OK)
		goto done;
	rx_mesh_free(&m);
	src[0] = 0;
	if ((st = rx_bench_torus(ctx, 1123, 562, &m)) != RX_OK ||
	    (st = time_impls(b, impls, "mesh631k-1", &m, src, 1, -1)) != RX_OK)
		goto done;
done:
	rx_mesh_free(&m);
	rx_synth_free(&so);
	for (int k = 0; k < N_IMPLS; k++)
		rx_geodesic_destroy(impls[k]);
	return st;
}
