/* The mapping pipeline: options, the scene part and the garment part (see
 * map.h; the pair part is map_pair.c). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geodesic/geodesic.h"
#include "segment/contour.h"
#include "segment/segment.h"
#include "pipeline/map_baseline.h"
#include "pipeline/map_impl.h"

static const char *const method_names[RX_MAP_N_METHODS] = {
        [RX_MAP_GEODESIC] = "geodesic", [RX_MAP_EUCLIDEAN] = "euclidean",
        [RX_MAP_CPD] = "cpd",           [RX_MAP_NRICP] = "nricp",
        [RX_MAP_REGION] = "region",     [RX_MAP_ISOMETRIC] = "isometric",
};

const char *rx_map_method_name(enum rx_map_method m)
{
	return (unsigned)m < RX_MAP_N_METHODS ? method_names[m] : "unknown";
}

int rx_map_method_parse(const char *name, enum rx_map_method *m)
{
	if (name && !strcmp(name, "default")) {
		*m = RX_MAP_DEFAULT;
		return 0;
	}
	for (int i = 0; i < RX_MAP_N_METHODS; i++)
		if (name && !strcmp(name, method_names[i])) {
			*m = (enum rx_map_method)i;
			return 0;
		}
	return -1;
}

static const char *geodesic_name(const struct rx_map_opts *o)
{
	if (o->geodesic)
		return o->geodesic;
	return o->impl == RX_IMPL_OPENCL ? "opencl" : "cpu-sweep";
}

void rx_map_defaults(struct rx_map_opts *o)
{
	memset(o, 0, sizeof(*o));
	o->impl = RX_IMPL_CPU;
	o->reg_impl = RX_IMPL_CPU;
	o->reg_points = RX_SEGMENT_POINTS_REGISTER;
	o->inner_points = RX_SEGMENT_POINTS_INNER;
	o->lambda_rel = 2.0; /* measured on synth scenes: docs/tps.md */
	o->use_given_mask = 1;
	o->snap_radius = 8;
	o->project_inside = 1;
	o->geodesic_fields = 1;
	rx_mesh_params_default(&o->mesh);
	rx_register_defaults(&o->reg);
}

static enum rx_status check_opts(struct rx_ctx *ctx, const struct rx_map_opts *o)
{
	if (o->reg_points < RX_REGISTER_MIN_POINTS || o->reg_points > RX_REGISTER_MAX_POINTS ||
	    o->inner_points < 8 || o->inner_points > RX_TPS_MAX_POINTS ||
	    !isfinite(o->lambda_rel) || o->snap_radius < 0 || o->snap_radius > 64)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "map: points %d/%d, lambda %g or snap radius %d out of range",
		                o->reg_points, o->inner_points, o->lambda_rel, o->snap_radius);
	return RX_OK;
}

/* The mesh component most inner contour points snap to, kept; then each
 * contour point's vertex on it, dropping points whose vertex an earlier
 * point took (a spline needs distinct control points). */
static enum rx_status scene_mesh(struct rx_map_scene *ms, struct rx_ctx *ctx,
                                 const struct rx_segment_contour *inner, const struct rx_mesh *all,
                                 int radius)
{
	uint32_t *label = NULL, *votes = NULL, nc = 0, best = 0, v;
	unsigned char *used = NULL;
	enum rx_status st;

	label = rx_alloc_array(all->n_vertices, sizeof(*label));
	if (!label) {
		st = rx_error(ctx, RX_ERR_NOMEM, "map: out of memory");
		goto out;
	}
	if ((st = rx_mesh_components(ctx, all, label, &nc)) != RX_OK)
		goto out;
	votes = rx_alloc_array(nc, sizeof(*votes));
	if (!votes) {
		st = rx_error(ctx, RX_ERR_NOMEM, "map: out of memory");
		goto out;
	}
	for (size_t i = 0; i < inner->n; i++)
		if (rx_mesh_pixel_to_vertex(ctx, all, inner->pts[i][0], inner->pts[i][1], radius,
		                            &v) == RX_OK)
			votes[label[v]]++;
	for (uint32_t c = 1; c < nc; c++)
		if (votes[c] > votes[best])
			best = c;
	if (!votes[best]) {
		st = rx_error(
		        ctx, RX_ERR_FORMAT,
		        "map: no mesh vertex within %d px of the garment contour (no depth there?)",
		        radius);
		goto out;
	}
	for (v = 0; label[v] != best; v++)
		;
	if ((st = rx_mesh_keep_component(ctx, all, v, &ms->mesh)) != RX_OK)
		goto out;
	used = rx_alloc_array(ms->mesh.n_vertices, 1);
	ms->src = rx_alloc_array(inner->n, sizeof(*ms->src));
	ms->src_px = rx_alloc_array(inner->n, sizeof(*ms->src_px));
	if (!used || !ms->src || !ms->src_px) {
		st = rx_error(ctx, RX_ERR_NOMEM, "map: out of memory");
		goto out;
	}
	rx_ctx_clear_error(ctx);
	for (size_t i = 0; i < inner->n; i++) {
		if (rx_mesh_pixel_to_vertex(ctx, &ms->mesh, inner->pts[i][0], inner->pts[i][1],
		                            radius, &v) != RX_OK ||
		    used[v])
			continue;
		used[v] = 1;
		ms->src[ms->n_src] = v;
		memcpy(ms->src_px[ms->n_src], inner->pts[i], sizeof(ms->src_px[0]));
		ms->n_src++;
	}
	rx_ctx_clear_error(ctx);
	if (ms->n_src < 16)
		st = rx_error(ctx, RX_ERR_FORMAT,
		              "map: only %zu contour points reach the garment mesh (16 needed)",
		              ms->n_src);
out:
	free(label);
	free(votes);
	free(used);
	return st;
}

enum rx_status rx_map_scene_begin(struct rx_ctx *ctx, const struct rx_scene *s,
                                  const struct rx_map_opts *o, struct rx_map_scene **out)
{
	struct rx_map_scene *ms = NULL;
	struct rx_segment_opts so;
	struct rx_segment_contour full = {0};
	enum rx_status st;
	double t0 = rx_now_ms();

	*out = NULL;
	if ((st = check_opts(ctx, o)) != RX_OK)
		return st;
	ms = rx_alloc_array(1, sizeof(*ms));
	if (!ms)
		return rx_error(ctx, RX_ERR_NOMEM, "map: out of memory");
	ms->ctx = ctx;
	ms->lambda_rel = o->lambda_rel;
	rx_segment_defaults(&so);
	so.use_given_mask = o->use_given_mask;
	if ((st = rx_segment_scene(ctx, s, &so, &ms->mask, NULL)) != RX_OK ||
	    (st = rx_segment_contour(ctx, &ms->mask, &full)) != RX_OK ||
	    (st = rx_segment_resample(ctx, &full, (size_t)o->reg_points, &ms->reg)) != RX_OK ||
	    (st = rx_segment_resample(ctx, &full, (size_t)o->inner_points, &ms->inner)) != RX_OK) {
		rx_map_scene_destroy(ms);
		ms = NULL;
	}
	rx_segment_contour_free(&full);
	if (ms)
		ms->times[0] = rx_now_ms() - t0;
	*out = ms;
	return st;
}

enum rx_status rx_map_scene_finish(struct rx_ctx *ctx, struct rx_map_scene *ms,
                                   const struct rx_scene *s, const struct rx_map_opts *o)
{
	struct rx_smooth *sm = NULL;
	struct rx_mesh all = {0};
	enum rx_status st;
	double t0 = rx_now_ms();

	if (!ms || ms->finished)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "map: scene finished twice or not begun");
	if ((st = rx_smooth_create(ctx, RX_IMPL_CPU, &sm)) != RX_OK ||
	    (st = rx_mesh_from_depth(ctx, sm, s, &ms->mask, &o->mesh, &all)) != RX_OK ||
	    (st = scene_mesh(ms, ctx, &ms->inner, &all, o->snap_radius)) != RX_OK)
		goto done;
	ms->x = rx_alloc_array((size_t)ms->mesh.n_vertices * 3, sizeof(double));
	ms->c_r = rx_alloc_array(ms->n_src * 3, sizeof(double));
	if (!ms->x || !ms->c_r) {
		st = rx_error(ctx, RX_ERR_NOMEM, "map: out of memory");
		goto done;
	}
	for (size_t i = 0; i < (size_t)ms->mesh.n_vertices * 3; i++)
		ms->x[i] = ms->mesh.xyz[i];
	for (size_t j = 0; j < ms->n_src; j++)
		memcpy(&ms->c_r[3 * j], &ms->x[3 * (size_t)ms->src[j]], 3 * sizeof(double));
	if ((st = rx_map_rim(ctx, ms, s)) != RX_OK)
		goto done;
	ms->times[1] = rx_now_ms() - t0;
	snprintf(ms->geodesic, sizeof(ms->geodesic), "%s", geodesic_name(o));
	ms->finished = 1;
	if (o->geodesic_fields && (st = rx_map_scene_fields(ms)) != RX_OK)
		goto done;
	t0 = rx_now_ms();
	/* the spline's system too: a frame's scene side ends 10-17 ms before
	 * the registration (2 cores), and a catalogue factorises once */
	if (o->geodesic_fields && (st = rx_map_scene_prepare(ms, RX_MAP_GEODESIC)) != RX_OK)
		goto done;
	if (o->isometric && (st = rx_map_scene_isometric(ms)) != RX_OK)
		goto done;
	/* the scene's side of a frame ended ~5 ms before the registration's
	 * (bench pipeline's stages): room for the ~3 ms of these tables */
	if (o->straight_tables && (st = rx_map_scene_prepare(ms, RX_MAP_EUCLIDEAN)) != RX_OK)
		goto done;
	/* the refinement's matrix and the tables: part of the mesh's time */
	ms->times[1] += rx_now_ms() - t0;
	rx_segment_contour_free(&ms->inner);
done:
	rx_smooth_destroy(sm);
	rx_mesh_free(&all);
	return st;
}

enum rx_status rx_map_scene_fields(struct rx_map_scene *ms)
{
	struct rx_geodesic *g = NULL;
	enum rx_status st;
	double t0 = rx_now_ms();

	if (ms->table)
		return RX_OK;
	if (!ms->finished)
		return rx_error(ms->ctx, RX_ERR_INVALID_ARG,
		                "map: geodesic fields before the mesh");
	if ((st = rx_geodesic_create_named(ms->ctx, ms->geodesic, &g)) == RX_OK &&
	    (st = rx_geodesic_table_create(g, &ms->mesh, ms->src, ms->n_src, &ms->table)) == RX_OK)
		ms->times[2] = rx_now_ms() - t0;
	rx_geodesic_destroy(g);
	return st;
}

enum rx_status rx_map_scene_create(struct rx_ctx *ctx, const struct rx_scene *s,
                                   const struct rx_map_opts *o, struct rx_map_scene **out)
{
	enum rx_status st = rx_map_scene_begin(ctx, s, o, out);

	if (st == RX_OK && (st = rx_map_scene_finish(ctx, *out, s, o)) != RX_OK) {
		rx_map_scene_destroy(*out);
		*out = NULL;
	}
	return st;
}

void rx_map_scene_destroy(struct rx_map_scene *ms)
{
	if (!ms)
		return;
	rx_image_free(&ms->mask);
	rx_segment_contour_free(&ms->reg);
	rx_segment_contour_free(&ms->inner);
	rx_mesh_free(&ms->mesh);
	rx_geodesic_table_destroy(ms->table);
	free(ms->src_px);
	free(ms->src);
	free(ms->x);
	free(ms->c_r);
	free(ms->euclid_nn);
	free(ms->euclid_nx);
	free(ms->rim);
	rx_map_iso_free(ms->iso);
	rx_tps_system_destroy(ms->sys[0]);
	rx_tps_system_destroy(ms->sys[1]);
	free(ms);
}

const struct rx_image *rx_map_scene_mask(const struct rx_map_scene *ms)
{
	return &ms->mask;
}

const struct rx_mesh *rx_map_scene_mesh(const struct rx_map_scene *ms)
{
	return &ms->mesh;
}

const double (*rx_map_scene_contour(const struct rx_map_scene *ms, size_t *n))[2]
{
	*n = ms->reg.n;
	return (const double(*)[2])ms->reg.pts;
}

const double (*rx_map_scene_sources(const struct rx_map_scene *ms, size_t *n))[2]
{
	*n = ms->n_src;
	return (const double(*)[2])ms->src_px;
}

const double (*rx_map_garment_contour(const struct rx_map_garment *mg, size_t *n))[2]
{
	*n = mg->reg.n;
	return (const double(*)[2])mg->reg.pts;
}

enum rx_status rx_map_scene_field(struct rx_map_scene *ms, size_t j, float *dist)
{
	const float *f;
	enum rx_status st;

	if (j >= ms->n_src)
		return rx_error(ms->ctx, RX_ERR_INVALID_ARG, "map: source %zu of %zu", j,
		                ms->n_src);
	if ((st = rx_map_scene_fields(ms)) != RX_OK)
		return st;
	f = rx_geodesic_table_field(ms->table, NULL, NULL);
	for (size_t v = 0; v < ms->mesh.n_vertices; v++)
		dist[v] = f[v * ms->n_src + j];
	return RX_OK;
}

const double *rx_map_scene_times(const struct rx_map_scene *ms)
{
	return ms->times;
}

enum rx_status rx_map_garment_derive(struct rx_ctx *ctx, struct rx_map_garment *mg)
{
	size_t n = (size_t)mg->mask.width * (size_t)mg->mask.height;
	const uint8_t *m = mg->mask.data;
	uint64_t *b = rx_alloc_array(n / 64 + 1, sizeof(*b));

	if (!b)
		return rx_error(ctx, RX_ERR_NOMEM, "map: out of memory");
	for (size_t i = 0; i < n; i++)
		b[i >> 6] |= (uint64_t)(m[i] != 0) << (i & 63);
	free(mg->inside);
	mg->inside = b;
	return RX_OK;
}

enum rx_status rx_map_garment_nearest(struct rx_ctx *ctx, struct rx_map_garment *mg)
{
	return mg->nearest ? RX_OK : rx_map_nearest_inside(ctx, &mg->mask, &mg->nearest);
}

static enum rx_status garment_make(struct rx_ctx *ctx, const struct rx_garment *g,
                                   const struct rx_map_opts *o, int nearest,
                                   struct rx_map_garment **out)
{
	struct rx_map_garment *mg;
	struct rx_segment_opts so;
	enum rx_status st;

	*out = NULL;
	if ((st = check_opts(ctx, o)) != RX_OK)
		return st;
	mg = rx_alloc_array(1, sizeof(*mg));
	if (!mg)
		return rx_error(ctx, RX_ERR_NOMEM, "map: out of memory");
	rx_segment_defaults(&so);
	so.use_given_mask = o->use_given_mask;
	if ((st = rx_segment_garment(ctx, g, &so, &mg->mask, NULL)) != RX_OK ||
	    (st = rx_segment_contour(ctx, &mg->mask, &mg->full)) != RX_OK ||
	    (st = rx_segment_resample(ctx, &mg->full, (size_t)o->reg_points, &mg->reg)) != RX_OK ||
	    (nearest && (st = rx_map_garment_nearest(ctx, mg)) != RX_OK) ||
	    (st = rx_map_garment_derive(ctx, mg)) != RX_OK) {
		rx_map_garment_destroy(mg);
		return st;
	}
	*out = mg;
	return RX_OK;
}

enum rx_status rx_map_garment_create(struct rx_ctx *ctx, const struct rx_garment *g,
                                     const struct rx_map_opts *o, struct rx_map_garment **out)
{
	return garment_make(ctx, g, o, 1, out);
}

enum rx_status rx_map_garment_create_deferred(struct rx_ctx *ctx, const struct rx_garment *g,
                                              const struct rx_map_opts *o,
                                              struct rx_map_garment **out)
{
	return garment_make(ctx, g, o, 0, out);
}

void rx_map_garment_destroy(struct rx_map_garment *mg)
{
	if (!mg)
		return;
	rx_image_free(&mg->mask);
	rx_segment_contour_free(&mg->full);
	rx_segment_contour_free(&mg->reg);
	free(mg->nearest);
	free(mg->inside);
	free(mg->outline);
	free(mg);
}

const struct rx_image *rx_map_garment_mask(const struct rx_map_garment *mg)
{
	return &mg->mask;
}
