/* The mapping pipeline: scene part, garment part, pair (see map.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geodesic/geodesic.h"
#include "segment/contour.h"
#include "segment/segment.h"
#include "tps/map_baseline.h"
#include "tps/map_impl.h"

struct rx_map_scene {
	struct rx_ctx *ctx;
	struct rx_image mask;
	struct rx_segment_contour reg;   /* reg_points, scene pixels */
	struct rx_mesh mesh;             /* the component the contour lies on */
	size_t n_src;                    /* inner contour points kept (distinct vertices) */
	double (*src_px)[2];             /* their pixel positions, contour order */
	uint32_t *src;                   /* their vertices */
	double *x;                       /* mesh positions as doubles, n_vertices × 3 */
	double *c_r;                     /* n_src × 3 */
	struct rx_geodesic_table *table; /* geodesic fields from the sources */
	float *euclid_nn, *euclid_nx;    /* straight distances, made on first use */
	double times[3];
};

struct rx_map_garment {
	struct rx_image mask;
	struct rx_segment_contour full; /* every boundary pixel: the partners' polyline */
	struct rx_segment_contour reg;  /* reg_points */
	int32_t *nearest;               /* nearest mask pixel of each pixel (projection) */
};

static const char *const method_names[RX_MAP_N_METHODS] = {
        [RX_MAP_GEODESIC] = "geodesic",
        [RX_MAP_EUCLIDEAN] = "euclidean",
        [RX_MAP_CPD] = "cpd",
        [RX_MAP_NRICP] = "nricp",
};

const char *rx_map_method_name(enum rx_map_method m)
{
	return (unsigned)m < RX_MAP_N_METHODS ? method_names[m] : "unknown";
}

int rx_map_method_parse(const char *name, enum rx_map_method *m)
{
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
static enum rx_status scene_mesh(struct rx_map_scene *ms, const struct rx_segment_contour *inner,
                                 const struct rx_mesh *all, int radius)
{
	struct rx_ctx *ctx = ms->ctx;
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

enum rx_status rx_map_scene_create(struct rx_ctx *ctx, const struct rx_scene *s,
                                   const struct rx_map_opts *o, struct rx_map_scene **out)
{
	struct rx_map_scene *ms = NULL;
	struct rx_segment_opts so;
	struct rx_segment_contour full = {0}, inner = {0};
	struct rx_smooth *sm = NULL;
	struct rx_geodesic *g = NULL;
	struct rx_mesh all = {0};
	enum rx_status st;
	double t0 = rx_now_ms();

	*out = NULL;
	if ((st = check_opts(ctx, o)) != RX_OK)
		return st;
	ms = rx_alloc_array(1, sizeof(*ms));
	if (!ms)
		return rx_error(ctx, RX_ERR_NOMEM, "map: out of memory");
	ms->ctx = ctx;
	rx_segment_defaults(&so);
	so.use_given_mask = o->use_given_mask;
	if ((st = rx_segment_scene(ctx, s, &so, &ms->mask, NULL)) != RX_OK ||
	    (st = rx_segment_contour(ctx, &ms->mask, &full)) != RX_OK ||
	    (st = rx_segment_resample(ctx, &full, (size_t)o->reg_points, &ms->reg)) != RX_OK ||
	    (st = rx_segment_resample(ctx, &full, (size_t)o->inner_points, &inner)) != RX_OK)
		goto fail;
	ms->times[0] = rx_now_ms() - t0;
	t0 = rx_now_ms();
	if ((st = rx_smooth_create(ctx, RX_IMPL_CPU, &sm)) != RX_OK ||
	    (st = rx_mesh_from_depth(ctx, sm, s, &ms->mask, &o->mesh, &all)) != RX_OK ||
	    (st = scene_mesh(ms, &inner, &all, o->snap_radius)) != RX_OK)
		goto fail;
	ms->x = rx_alloc_array((size_t)ms->mesh.n_vertices * 3, sizeof(double));
	ms->c_r = rx_alloc_array(ms->n_src * 3, sizeof(double));
	if (!ms->x || !ms->c_r) {
		st = rx_error(ctx, RX_ERR_NOMEM, "map: out of memory");
		goto fail;
	}
	for (size_t i = 0; i < (size_t)ms->mesh.n_vertices * 3; i++)
		ms->x[i] = ms->mesh.xyz[i];
	for (size_t j = 0; j < ms->n_src; j++)
		memcpy(&ms->c_r[3 * j], &ms->x[3 * (size_t)ms->src[j]], 3 * sizeof(double));
	ms->times[1] = rx_now_ms() - t0;
	t0 = rx_now_ms();
	if ((st = rx_geodesic_create_named(ctx, geodesic_name(o), &g)) != RX_OK ||
	    (st = rx_geodesic_table_create(g, &ms->mesh, ms->src, ms->n_src, &ms->table)) != RX_OK)
		goto fail;
	ms->times[2] = rx_now_ms() - t0;
	*out = ms;
	goto done;
fail:
	rx_map_scene_destroy(ms);
done:
	rx_geodesic_destroy(g);
	rx_smooth_destroy(sm);
	rx_mesh_free(&all);
	rx_segment_contour_free(&full);
	rx_segment_contour_free(&inner);
	return st;
}

void rx_map_scene_destroy(struct rx_map_scene *ms)
{
	if (!ms)
		return;
	rx_image_free(&ms->mask);
	rx_segment_contour_free(&ms->reg);
	rx_mesh_free(&ms->mesh);
	rx_geodesic_table_destroy(ms->table);
	free(ms->src_px);
	free(ms->src);
	free(ms->x);
	free(ms->c_r);
	free(ms->euclid_nn);
	free(ms->euclid_nx);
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

enum rx_status rx_map_scene_field(const struct rx_map_scene *ms, size_t j, float *dist)
{
	const float *f = rx_geodesic_table_field(ms->table, NULL, NULL);

	if (j >= ms->n_src)
		return rx_error(ms->ctx, RX_ERR_INVALID_ARG, "map: source %zu of %zu", j,
		                ms->n_src);
	for (size_t v = 0; v < ms->mesh.n_vertices; v++)
		dist[v] = f[v * ms->n_src + j];
	return RX_OK;
}

const double *rx_map_scene_times(const struct rx_map_scene *ms)
{
	return ms->times;
}

enum rx_status rx_map_garment_create(struct rx_ctx *ctx, const struct rx_garment *g,
                                     const struct rx_map_opts *o, struct rx_map_garment **out)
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
	    (st = rx_map_nearest_inside(ctx, &mg->mask, &mg->nearest)) != RX_OK) {
		rx_map_garment_destroy(mg);
		return st;
	}
	*out = mg;
	return RX_OK;
}

void rx_map_garment_destroy(struct rx_map_garment *mg)
{
	if (!mg)
		return;
	rx_image_free(&mg->mask);
	rx_segment_contour_free(&mg->full);
	rx_segment_contour_free(&mg->reg);
	free(mg->nearest);
	free(mg);
}

const struct rx_image *rx_map_garment_mask(const struct rx_map_garment *mg)
{
	return &mg->mask;
}

/* The kernel's distance tables for method: borrowed from the geodesic table
 * or the straight distances, made once per scene. */
static enum rx_status tables(struct rx_map_scene *ms, enum rx_map_method method, const float **nn,
                             const float **nx)
{
	size_t n = ms->n_src, nv = ms->mesh.n_vertices;
	enum rx_status st;

	if (method == RX_MAP_GEODESIC) {
		*nn = rx_geodesic_table_sources(ms->table);
		*nx = rx_geodesic_table_field(ms->table, NULL, NULL);
		return RX_OK;
	}
	if (!ms->euclid_nn) {
		float *a = rx_alloc_array(n * n, sizeof(float));
		float *b = rx_alloc_array(nv * n, sizeof(float));
		if (!a || !b) {
			free(a);
			free(b);
			return rx_error(ms->ctx, RX_ERR_NOMEM, "map: out of memory");
		}
		if ((st = rx_tps_dist_table(ms->ctx, n, ms->c_r, n, ms->c_r, a)) != RX_OK ||
		    (st = rx_tps_dist_table(ms->ctx, nv, ms->x, n, ms->c_r, b)) != RX_OK) {
			free(a);
			free(b);
			return st;
		}
		ms->euclid_nn = a;
		ms->euclid_nx = b;
	}
	*nn = ms->euclid_nn;
	*nx = ms->euclid_nx;
	return RX_OK;
}

enum rx_status rx_map_scene_prepare(struct rx_map_scene *ms, enum rx_map_method method)
{
	const float *nn, *nx;

	if (!ms)
		return RX_ERR_INVALID_ARG;
	if (method != RX_MAP_GEODESIC && method != RX_MAP_EUCLIDEAN)
		return RX_OK; /* the baselines build nothing on the scene */
	return tables(ms, method, &nn, &nx);
}

/* Allocates out's arrays for ms and copies the scene points. */
static enum rx_status result_alloc(struct rx_ctx *ctx, const struct rx_map_scene *ms,
                                   struct rx_map_result *out)
{
	const struct rx_mesh *m = &ms->mesh;

	memset(out, 0, sizeof(*out));
	out->n_corr = ms->n_src;
	out->n_vertices = m->n_vertices;
	out->scene_pts = rx_alloc_array(ms->n_src, sizeof(*out->scene_pts));
	out->garment_pts = rx_alloc_array(ms->n_src, sizeof(*out->garment_pts));
	out->uv = rx_alloc_array((size_t)m->n_vertices * 2, sizeof(double));
	if (!out->scene_pts || !out->garment_pts || !out->uv) {
		rx_map_result_free(out);
		return rx_error(ctx, RX_ERR_NOMEM, "map: out of memory");
	}
	memcpy(out->scene_pts, ms->src_px, ms->n_src * sizeof(*out->scene_pts));
	return RX_OK;
}

/* The spline through out->garment_pts, evaluated into out->uv, the share
 * inside the flat mask measured, the optional projection, the mapping image. */
static enum rx_status spline(struct rx_ctx *ctx, struct rx_map_scene *ms,
                             const struct rx_map_garment *mg, enum rx_map_method method,
                             const struct rx_map_opts *o, struct rx_map_result *out)
{
	struct rx_tps *tps = NULL;
	const float *nn = NULL, *nx = NULL;
	const struct rx_mesh *m = &ms->mesh;
	enum rx_status st;
	double t0 = rx_now_ms();

	if ((st = tables(ms, method, &nn, &nx)) != RX_OK ||
	    (st = rx_tps_create(ctx, o->impl, &tps)) != RX_OK ||
	    (st = rx_tps_solve(tps, (int)ms->n_src, ms->c_r, &out->garment_pts[0][0], nn,
	                       o->lambda_rel, &out->tps)) != RX_OK ||
	    (st = rx_tps_eval(tps, m->n_vertices, ms->x, nx, out->uv)) != RX_OK)
		goto done;
	rx_map_project_inside(&mg->mask, mg->nearest, m->n_vertices, out->uv, o->project_inside,
	                      &out->n_outside);
	out->inside_raw =
	        1.0 - (double)out->n_outside / (double)(m->n_vertices ? m->n_vertices : 1);
	if ((st = rx_map_result_image(ctx, m, out)) != RX_OK)
		goto done;
	out->tps_ms = rx_now_ms() - t0;
done:
	rx_tps_destroy(tps);
	return st;
}

/* The splines only: the baselines have their own path (map_baseline.c). */
static enum rx_status check_method(struct rx_ctx *ctx, enum rx_map_method method)
{
	if (method != RX_MAP_GEODESIC && method != RX_MAP_EUCLIDEAN)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "map: %s is not a spline method",
		                rx_map_method_name(method));
	return RX_OK;
}

enum rx_status rx_map_pair(struct rx_ctx *ctx, struct rx_map_scene *ms,
                           const struct rx_map_garment *mg, enum rx_map_method method,
                           const struct rx_map_opts *o, struct rx_map_result *out)
{
	struct rx_register *reg = NULL;
	enum rx_status st;
	double t0 = rx_now_ms();

	memset(out, 0, sizeof(*out));
	if (method == RX_MAP_CPD || method == RX_MAP_NRICP)
		return rx_map_baseline(ctx, ms, mg, method, out);
	if ((st = check_method(ctx, method)) != RX_OK || (st = result_alloc(ctx, ms, out)) != RX_OK)
		return st;
	/* The scene contour (model) is warped onto the flat one (target). */
	if ((st = rx_register_create(ctx, o->reg_impl, &reg)) != RX_OK ||
	    (st = rx_register_run(reg, (const double(*)[2])ms->reg.pts, ms->reg.n,
	                          (const double(*)[2])mg->reg.pts, mg->reg.n, &o->reg,
	                          &out->reg)) != RX_OK ||
	    (st = rx_register_correspond(reg, (const double(*)[2])ms->src_px, ms->n_src,
	                                 (const double(*)[2])mg->full.pts, mg->full.n,
	                                 out->garment_pts, NULL)) != RX_OK)
		goto fail;
	out->register_ms = rx_now_ms() - t0;
	if ((st = spline(ctx, ms, mg, method, o, out)) != RX_OK)
		goto fail;
	goto done;
fail:
	rx_map_result_free(out);
done:
	rx_register_destroy(reg);
	return st;
}

enum rx_status rx_map_spline(struct rx_ctx *ctx, struct rx_map_scene *ms,
                             const struct rx_map_garment *mg, enum rx_map_method method,
                             const struct rx_map_opts *o, const double (*garment_pts)[2],
                             struct rx_map_result *out)
{
	enum rx_status st;

	memset(out, 0, sizeof(*out));
	if (!garment_pts)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "map spline: NULL partners");
	if ((st = check_method(ctx, method)) != RX_OK || (st = result_alloc(ctx, ms, out)) != RX_OK)
		return st;
	memcpy(out->garment_pts, garment_pts, ms->n_src * sizeof(*out->garment_pts));
	if ((st = spline(ctx, ms, mg, method, o, out)) != RX_OK)
		rx_map_result_free(out);
	return st;
}

void rx_map_result_free(struct rx_map_result *r)
{
	if (!r)
		return;
	free(r->scene_pts);
	free(r->garment_pts);
	free(r->uv);
	rx_image_free(&r->mapping);
	memset(r, 0, sizeof(*r));
}

enum rx_status rx_map_preview(struct rx_ctx *ctx, const struct rx_scene *s,
                              const struct rx_image *photo, const struct rx_image *mapping,
                              struct rx_image *out)
{
	enum rx_status st;

	if (mapping->width != s->width || mapping->height != s->height || mapping->channels != 3 ||
	    mapping->type != RX_PIX_F32 || photo->channels != 3 || photo->type != RX_PIX_U8)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "map preview: mapping or photo of wrong shape");
	if ((st = rx_image_alloc(ctx, out, s->width, s->height, 3, RX_PIX_U8)) != RX_OK)
		return st;
	memcpy(out->data, s->color.data, rx_image_bytes(out));
	for (int y = 0; y < s->height; y++)
		for (int x = 0; x < s->width; x++) {
			const float *m = rx_image_f32(mapping, x, y);
			double u = m[0], v = m[1], fx, fy;
			int x0, y0;
			uint8_t *o = rx_image_u8(out, x, y);
			if (m[2] != 1.0f || !isfinite(u) || !isfinite(v))
				continue;
			u = u < 0 ? 0 : u > photo->width - 1.001 ? photo->width - 1.001 : u;
			v = v < 0 ? 0 : v > photo->height - 1.001 ? photo->height - 1.001 : v;
			x0 = (int)u;
			y0 = (int)v;
			fx = u - x0;
			fy = v - y0;
			for (int c = 0; c < 3; c++)
				o[c] = (uint8_t)lround(
				        (1 - fx) * (1 - fy) * rx_image_u8(photo, x0, y0)[c] +
				        fx * (1 - fy) * rx_image_u8(photo, x0 + 1, y0)[c] +
				        (1 - fx) * fy * rx_image_u8(photo, x0, y0 + 1)[c] +
				        fx * fy * rx_image_u8(photo, x0 + 1, y0 + 1)[c]);
		}
	return RX_OK;
}
