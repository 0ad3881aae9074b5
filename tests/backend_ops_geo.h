/* Test 013's geodesic ops: the fields of 20 sources on the analytic shapes'
 * depth meshes (fast marching the reference), the sweep's bits at each
 * SIMD level, the OpenCL solvers. */
#include "backend_ops.h"
#include "geodesic/geodesic.h"
#include "geodesic/shapes.h"

/* More than one chunk of the CPU sweep (16 lanes), the second one partial. */
#define BG_NSRC   20
#define BG_NSHAPE (RX_SHAPE_CYLINDER + 1)

struct bg_state {
	struct rx_mesh mesh[BG_NSHAPE];
	uint32_t src[BG_NSHAPE][BG_NSRC];
	size_t cells; /* Σ vertices × sources */
	const char *ref_name, *simd_name, *cl_name;
};

static enum rx_status bg_mesh(struct rx_ctx *ctx, enum rx_geodesic_shape s, struct rx_mesh *m)
{
	struct rx_scene sc;
	struct rx_smooth *sm = NULL;
	struct rx_mesh_params p;
	enum rx_status st;

	if ((st = rx_geodesic_shape_scene(ctx, s, 1, 0.001, &sc)) != RX_OK)
		return st;
	rx_mesh_params_default(&p);
	if ((st = rx_smooth_create(ctx, RX_IMPL_CPU, &sm)) == RX_OK)
		st = rx_mesh_from_depth(ctx, sm, &sc, NULL, &p, m);
	rx_smooth_destroy(sm);
	rx_scene_free(&sc);
	return st;
}

static void bg_teardown(void *sv)
{
	struct bg_state *s = sv;

	for (int k = 0; s && k < BG_NSHAPE; k++)
		rx_mesh_free(&s->mesh[k]);
	free(s);
}

static enum rx_status bg_setup_names(struct rx_ctx *ctx, void **out, const char *ref,
                                     const char *simd, const char *cl)
{
	struct bg_state *s = calloc(1, sizeof(*s));
	enum rx_status st = s ? RX_OK : RX_ERR_NOMEM;

	for (int k = 0; st == RX_OK && k < BG_NSHAPE; k++) {
		struct rx_mesh *m = &s->mesh[k];
		if ((st = bg_mesh(ctx, (enum rx_geodesic_shape)k, m)) != RX_OK)
			break;
		/* Spread over the mesh, a boundary vertex included. */
		for (int j = 0; j < BG_NSRC; j++)
			s->src[k][j] =
			        (uint32_t)(((uint64_t)m->n_vertices * (2 * j + 1)) / (2 * BG_NSRC));
		s->src[k][BG_NSRC - 1] = 0;
		s->cells += (size_t)m->n_vertices * BG_NSRC;
	}
	if (st != RX_OK) {
		bg_teardown(s);
		return st;
	}
	s->ref_name = ref;
	s->simd_name = simd;
	s->cl_name = cl;
	*out = s;
	return RX_OK;
}

/* geodesic-fields: fast marching against cpu-sweep and "opencl". */
static enum rx_status bg_fields_setup(struct rx_ctx *ctx, void **out)
{
	return bg_setup_names(ctx, out, "cpu", "cpu-sweep", "opencl");
}

/* geodesic-tiles: the GPU's tile solver on whatever OpenCL device. */
static enum rx_status bg_tiles_setup(struct rx_ctx *ctx, void **out)
{
	return bg_setup_names(ctx, out, "cpu", NULL, "opencl-tiles");
}

/* sweep-bits: the sweep's one-lane instantiation is its own reference. */
static enum rx_status bg_bits_setup(struct rx_ctx *ctx, void **out)
{
	return bg_setup_names(ctx, out, "cpu-sweep", "cpu-sweep", NULL);
}

static enum rx_status bg_run(struct rx_ctx *ctx, void *sv, const struct bo_col *col,
                             struct bo_out *out)
{
	struct bg_state *s = sv;
	const char *name = !col                          ? s->ref_name
	                   : col->impl == RX_IMPL_OPENCL ? s->cl_name
	                                                 : s->simd_name;
	struct rx_geodesic *g = NULL;
	float *f = malloc(s->cells * sizeof(float));
	enum rx_status st = f ? rx_geodesic_create_named(ctx, name, &g) : RX_ERR_NOMEM;
	size_t at = 0;

	if (st == RX_OK)
		st = bo_alloc(out, s->cells);
	for (int k = 0; st == RX_OK && k < BG_NSHAPE; k++) {
		const size_t c = (size_t)s->mesh[k].n_vertices * BG_NSRC;
		st = rx_geodesic_fields(g, &s->mesh[k], s->src[k], BG_NSRC, f);
		for (size_t i = 0; st == RX_OK && i < c; i++)
			out->v[at + i] = f[i];
		at += c;
	}
	rx_geodesic_destroy(g);
	free(f);
	return st;
}

/* Mean relative difference <= 0.1% over reference values above 1 mm, those
 * below within 0.1 mm, the same reachability (infinity) everywhere: the
 * solvers share the local update but not the order (fast marching in
 * double, the sweeps in float), docs/geodesic.md. */
static int bg_fields_cmp(void *sv, const struct bo_col *col, const struct bo_out *ref,
                         const struct bo_out *got, char *msg, size_t n)
{
	double sum = 0;
	long k = 0, bad = 0;

	(void)sv, (void)col;
	for (size_t i = 0; i < ref->n; i++) {
		const double r = ref->v[i], g = got->v[i];
		if (isinf(r) || isinf(g)) {
			bad += isinf(r) != isinf(g);
			continue;
		}
		if (!(r > 1e-3)) {
			bad += !(fabs(g - r) <= 1e-4);
			continue;
		}
		sum += fabs(g - r) / r;
		k++;
	}
	sum = k ? sum / (double)k : INFINITY;
	snprintf(msg, n, "%.2g%s", sum, bad ? " +bad" : "");
	return sum <= 1e-3 && bad == 0;
}

/* The same bits: every level is one source (geodesic_sweep_pass.h) with
 * correctly rounded square roots and no fused or reordered operation. */
static int bg_bits_cmp(void *sv, const struct bo_col *col, const struct bo_out *ref,
                       const struct bo_out *got, char *msg, size_t n)
{
	size_t differ = 0;

	(void)sv, (void)col;
	for (size_t i = 0; i < ref->n; i++)
		differ += memcmp(&ref->v[i], &got->v[i], sizeof(double)) != 0;
	snprintf(msg, n, "%zu differ", differ);
	return differ == 0;
}
