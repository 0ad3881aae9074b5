/* The geodesic interface: argument checks, the choice of implementation, the
 * CPU implementation over fast marching, and the per-scene table. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/par.h"
#include "core/registry.h"
#include "geodesic/geodesic_impl.h"

static enum rx_status cpu_init(struct rx_geodesic *g)
{
	(void)g;
	return RX_OK;
}

/* One thread's share of the sources: sources[j0..j1) one after another, each
 * into a double field scattered into the vertex-major table. */
struct cpu_job {
	const struct rx_mesh *m;
	const struct rx_geo_topo *t;
	const uint32_t *sources;
	size_t n, j0, j1;
	float *dist;
	enum rx_status st;
};

/* Fields are kept as floats for CPU_BLOCK sources and then written a row
 * (vertex) at a time: written one source at a time, each float of the
 * vertex-major table touched its own cache line, one line per vertex per
 * source, over a table larger than the caches. */
enum { CPU_BLOCK = 16 };

static void cpu_range(void *arg)
{
	struct cpu_job *job = arg;
	const struct rx_mesh *m = job->m;
	uint32_t nv = m->n_vertices;
	size_t nb = job->j1 - job->j0 < CPU_BLOCK ? job->j1 - job->j0 : CPU_BLOCK;
	struct rx_geo_fmm *f = NULL;
	double *u = rx_alloc_array((size_t)nv + 1, sizeof(*u));
	float *blk = rx_alloc_array(nb * nv + 1, sizeof(*blk));

	/* No rx_error here: the context is not the thread's; the caller reports. */
	if (!u || !blk)
		job->st = RX_ERR_NOMEM;
	else if ((job->st = rx_geo_fmm_create(NULL, nv, &f)) == RX_OK)
		for (size_t j0 = job->j0; j0 < job->j1; j0 += nb) {
			size_t jn = job->j1 - j0 < nb ? job->j1 - j0 : nb;
			for (size_t j = 0; j < jn; j++) {
				rx_geo_fmm_run(f, m, job->t, job->sources[j0 + j], 0,
				               RX_GEODESIC_INIT_RINGS, u);
				for (uint32_t v = 0; v < nv; v++)
					blk[j * nv + v] = (float)u[v];
			}
			for (uint32_t v = 0; v < nv; v++) {
				float *row = job->dist + (size_t)v * job->n + j0;
				for (size_t j = 0; j < jn; j++)
					row[j] = blk[j * nv + v];
			}
		}
	rx_geo_fmm_destroy(f);
	free(blk);
	free(u);
}

/* Sources are independent, so contiguous ranges of them run on up to
 * RX_PAR_MAX_THREADS threads (the online CPUs); each field is computed
 * by the same code whatever the thread count, so the table does not depend
 * on it. The corner table pays for itself from a few sources on; it gives the
 * same bits as the per-update path, which matters: a batch's column must
 * equal the single-source field (test 301), and one source builds no table. */
static enum rx_status cpu_fields(struct rx_geodesic *g, const struct rx_mesh *m,
                                 const struct rx_geo_topo *t, const uint32_t *sources, size_t n,
                                 float *dist)
{
	struct cpu_job jobs[RX_PAR_MAX_THREADS];
	size_t nt = rx_par_threads(g->ctx, n);
	struct rx_geo_topo tg = *t; /* t's lists, with this call's corner table */
	enum rx_status st = RX_OK;

	tg.geo = NULL;
	tg.corner = NULL;
	if (n >= 4 && (st = rx_geo_topo_geometry(g->ctx, m, &tg)) != RX_OK)
		return st;
	for (size_t k = 0; k < nt; k++)
		jobs[k] = (struct cpu_job){m,    &tg,  sources, n, n * k / nt, n * (k + 1) / nt,
		                           dist, RX_OK};
	rx_par_run(nt, cpu_range, jobs, sizeof(jobs[0]));
	free(tg.geo);
	free(tg.corner);
	for (size_t k = 0; k < nt; k++)
		if (jobs[k].st != RX_OK)
			return rx_error(g->ctx, jobs[k].st,
			                "geodesic: out of memory for fast marching");
	return RX_OK;
}

static void cpu_fini(struct rx_geodesic *g)
{
	(void)g;
}

static const struct rx_geodesic_ops cpu_ops = {"cpu", cpu_init, cpu_fields, cpu_fini};

/* The batched solvers are chosen by name only (rx_geodesic_create_named). */
static const struct rx_impl_entry impls[] = {
        {"cpu", RX_IMPL_CPU, NULL, &cpu_ops},
        {"cpu-sweep", RX_REGISTRY_NAMED, NULL, &rx_geodesic_sweep_ops},
        {"opencl", RX_IMPL_OPENCL, rx_registry_opencl, &rx_geodesic_cl_ops},
        {"opencl-tiles", RX_REGISTRY_NAMED, rx_registry_opencl, &rx_geodesic_cl_tiles_ops},
};
const struct rx_registry rx_geodesic_registry = {"geodesic", impls,
                                                 sizeof(impls) / sizeof(impls[0])};

static enum rx_status create_ops(struct rx_ctx *ctx, const struct rx_geodesic_ops *ops,
                                 struct rx_geodesic **out)
{
	struct rx_geodesic *g;
	enum rx_status st;

	if (!ctx || !out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_geodesic_create: NULL argument");
	*out = NULL;
	if (!(g = rx_alloc_array(1, sizeof(*g))))
		return rx_error(ctx, RX_ERR_NOMEM, "geodesic: out of memory");
	g->ctx = ctx;
	g->rel_tol = 1e-5;
	g->ops = ops;
	if ((st = g->ops->init(g)) != RX_OK) {
		rx_geodesic_destroy(g);
		return st;
	}
	*out = g;
	return RX_OK;
}

enum rx_status rx_geodesic_create(struct rx_ctx *ctx, enum rx_impl impl, struct rx_geodesic **out)
{
	const struct rx_impl_entry *e;
	enum rx_status st;

	if (!ctx || !out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_geodesic_create: NULL argument");
	*out = NULL;
	if ((st = rx_registry_find_impl(ctx, &rx_geodesic_registry, impl, &e)) != RX_OK)
		return st;
	return create_ops(ctx, e->ops, out);
}

enum rx_status rx_geodesic_create_named(struct rx_ctx *ctx, const char *name,
                                        struct rx_geodesic **out)
{
	const struct rx_impl_entry *e;
	enum rx_status st;

	if (!ctx || !out || !name)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_geodesic_create_named: NULL argument");
	*out = NULL;
	if ((st = rx_registry_find(ctx, &rx_geodesic_registry, name, &e)) != RX_OK)
		return st;
	return create_ops(ctx, e->ops, out);
}

void rx_geodesic_destroy(struct rx_geodesic *g)
{
	if (!g)
		return;
	g->ops->fini(g);
	free(g);
}

const char *rx_geodesic_name(const struct rx_geodesic *g)
{
	return g ? g->ops->name : "none";
}

enum rx_status rx_geodesic_set_tolerance(struct rx_geodesic *g, double rel_tol, int max_iter)
{
	if (!g)
		return RX_ERR_INVALID_ARG;
	if (!(rel_tol > 0 && rel_tol < 0.1) || max_iter < 0)
		return rx_error(
		        g->ctx, RX_ERR_INVALID_ARG,
		        "geodesic: tolerance %g must be in (0, 0.1), cap %d >= 0 (0: default)",
		        rel_tol, max_iter);
	g->rel_tol = rel_tol;
	g->max_iter = max_iter;
	return RX_OK;
}

int rx_geodesic_iterations(const struct rx_geodesic *g)
{
	return g ? g->iterations : 0;
}

static enum rx_status check_sources(struct rx_ctx *ctx, const struct rx_mesh *m,
                                    const uint32_t *sources, size_t n)
{
	enum rx_status st;

	if ((st = rx_mesh_validate(ctx, m)) != RX_OK)
		return st;
	if (!sources || n == 0 || n > RX_GEODESIC_MAX_SOURCES)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "geodesic: %zu sources: 1..%d", n,
		                RX_GEODESIC_MAX_SOURCES);
	for (size_t j = 0; j < n; j++)
		if (sources[j] >= m->n_vertices)
			return rx_error(ctx, RX_ERR_INVALID_ARG,
			                "geodesic: source %zu is vertex %u of %u", j, sources[j],
			                m->n_vertices);
	return RX_OK;
}

enum rx_status rx_geodesic_fields(struct rx_geodesic *g, const struct rx_mesh *m,
                                  const uint32_t *sources, size_t n, float *dist)
{
	struct rx_geo_topo t;
	enum rx_status st;

	if (!g)
		return RX_ERR_INVALID_ARG;
	g->iterations = 0;
	if (!dist)
		return rx_error(g->ctx, RX_ERR_INVALID_ARG, "geodesic: NULL output");
	if ((st = check_sources(g->ctx, m, sources, n)) != RX_OK)
		return st;
	if ((st = rx_geo_topo_build(g->ctx, m, &t)) != RX_OK)
		return st;
	st = g->ops->fields(g, m, &t, sources, n, dist);
	rx_geo_topo_free(&t);
	return st;
}

enum rx_status rx_geodesic_dijkstra(struct rx_ctx *ctx, const struct rx_mesh *m, uint32_t source,
                                    float *dist)
{
	struct rx_geo_topo t = {0};
	struct rx_geo_fmm *f = NULL;
	double *u = NULL;
	enum rx_status st;

	if (!dist)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "dijkstra: NULL output");
	if ((st = check_sources(ctx, m, &source, 1)) != RX_OK)
		return st;
	if ((st = rx_geo_topo_build(ctx, m, &t)) != RX_OK ||
	    (st = rx_geo_fmm_create(ctx, m->n_vertices, &f)) != RX_OK)
		goto done;
	if (!(u = rx_alloc_array((size_t)m->n_vertices + 1, sizeof(*u)))) {
		st = rx_error(ctx, RX_ERR_NOMEM, "dijkstra: out of memory");
		goto done;
	}
	rx_geo_fmm_run(f, m, &t, source, 1, 0, u);
	for (uint32_t v = 0; v < m->n_vertices; v++)
		dist[v] = (float)u[v];
done:
	free(u);
	rx_geo_fmm_destroy(f);
	rx_geo_topo_free(&t);
	return st;
}

struct rx_geodesic_table {
	uint32_t n_vertices, n_triangles, n;
	uint64_t hash;
	uint32_t *sources; /* n */
	float *field;      /* n_vertices × n */
	float *between;    /* n × n */
};

/* FNV-1a over the mesh arrays: cheap next to the fields, and enough to catch
 * a table handed a different mesh. */
static uint64_t mesh_hash(const struct rx_mesh *m)
{
	const unsigned char *p[2] = {(const void *)m->xyz, (const void *)m->tri};
	size_t len[2] = {12 * (size_t)m->n_vertices, 12 * (size_t)m->n_triangles};
	uint64_t h = 1469598103934665603ull;

	for (int k = 0; k < 2; k++)
		for (size_t i = 0; i < len[k]; i++)
			h = (h ^ p[k][i]) * 1099511628211ull;
	return h;
}

enum rx_status rx_geodesic_table_create(struct rx_geodesic *g, const struct rx_mesh *m,
                                        const uint32_t *sources, size_t n,
                                        struct rx_geodesic_table **out)
{
	struct rx_geodesic_table *t;
	enum rx_status st;

	if (!g || !out)
		return g ? rx_error(g->ctx, RX_ERR_INVALID_ARG, "geodesic table: NULL output")
		         : RX_ERR_INVALID_ARG;
	*out = NULL;
	if ((st = check_sources(g->ctx, m, sources, n)) != RX_OK)
		return st;
	if (!(t = rx_alloc_array(1, sizeof(*t))))
		return rx_error(g->ctx, RX_ERR_NOMEM, "geodesic table: out of memory");
	t->n_vertices = m->n_vertices;
	t->n_triangles = m->n_triangles;
	t->n = (uint32_t)n;
	t->sources = rx_alloc_array(n, sizeof(*t->sources));
	t->field = rx_alloc_array((size_t)m->n_vertices * n, sizeof(*t->field));
	t->between = rx_alloc_array(n * n, sizeof(*t->between));
	if (!t->sources || !t->field || !t->between) {
		st = rx_error(g->ctx, RX_ERR_NOMEM, "geodesic table %u × %zu: out of memory",
		              m->n_vertices, n);
		goto fail;
	}
	memcpy(t->sources, sources, n * sizeof(*sources));
	if ((st = rx_geodesic_fields(g, m, sources, n, t->field)) != RX_OK)
		goto fail;
	for (size_t i = 0; i < n; i++)
		for (size_t j = 0; j < n; j++) {
			/* field[s_i][j]: from source j to vertex s_i */
			float a = t->field[(size_t)sources[i] * n + j];
			float b = t->field[(size_t)sources[j] * n + i];
			t->between[i * n + j] = i == j ? 0.0f : 0.5f * (a + b);
		}
	t->hash = mesh_hash(m);
	*out = t;
	return RX_OK;
fail:
	rx_geodesic_table_destroy(t);
	return st;
}

void rx_geodesic_table_destroy(struct rx_geodesic_table *t)
{
	if (!t)
		return;
	free(t->sources);
	free(t->field);
	free(t->between);
	free(t);
}

const float *rx_geodesic_table_field(const struct rx_geodesic_table *t, uint32_t *n_vertices,
                                     uint32_t *n_sources)
{
	if (n_vertices)
		*n_vertices = t ? t->n_vertices : 0;
	if (n_sources)
		*n_sources = t ? t->n : 0;
	return t ? t->field : NULL;
}

const float *rx_geodesic_table_sources(const struct rx_geodesic_table *t)
{
	return t ? t->between : NULL;
}

int rx_geodesic_table_matches(const struct rx_geodesic_table *t, const struct rx_mesh *m,
                              const uint32_t *sources, size_t n)
{
	if (!t || !m || !sources || n != t->n || m->n_vertices != t->n_vertices ||
	    m->n_triangles != t->n_triangles)
		return 0;
	if (memcmp(sources, t->sources, n * sizeof(*sources)))
		return 0;
	return mesh_hash(m) == t->hash;
}
