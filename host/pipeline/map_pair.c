/* The mapping pipeline's pair part (map.h): the distance tables, the
 * registration and its warp, the correspondences and the spline; the
 * preview. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pipeline/map_baseline.h"
#include "pipeline/map_impl.h"

/* The kernel's distance tables for method: borrowed from the geodesic table
 * or the straight distances, made once per scene. */
static enum rx_status tables(struct rx_map_scene *ms, enum rx_map_method method, const float **nn,
                             const float **nx)
{
	size_t n = ms->n_src, nv = ms->mesh.n_vertices;
	enum rx_status st;

	if (method == RX_MAP_GEODESIC) {
		if ((st = rx_map_scene_fields(ms)) != RX_OK)
			return st;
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

/* The spline's scene half for method's tables nn (made once: see
 * map_impl.h); NULL where it could not be made, the error cleared: each
 * solve then makes its own and says why, as one without it would. */
static const struct rx_tps_system *scene_system(struct rx_map_scene *ms, enum rx_map_method method,
                                                const float *nn)
{
	const int k = method == RX_MAP_GEODESIC ? 0 : 1;

	if (!ms->sys_tried[k]) {
		ms->sys_tried[k] = 1;
		if (rx_tps_system_create(ms->ctx, (int)ms->n_src, ms->c_r, nn, ms->lambda_rel,
		                         &ms->sys[k]) != RX_OK)
			rx_ctx_clear_error(ms->ctx);
	}
	return ms->sys[k];
}

enum rx_status rx_map_scene_prepare(struct rx_map_scene *ms, enum rx_map_method method)
{
	const float *nn, *nx;
	enum rx_status st;

	if (!ms)
		return RX_ERR_INVALID_ARG;
	if (method == RX_MAP_ISOMETRIC) {
		enum rx_status s2 = rx_map_scene_isometric(ms);
		if (s2 != RX_OK)
			return s2;
	}
	if (method == RX_MAP_REGION || method == RX_MAP_ISOMETRIC) /* the straight spline */
		method = RX_MAP_EUCLIDEAN;
	if (method != RX_MAP_GEODESIC && method != RX_MAP_EUCLIDEAN)
		return RX_OK; /* the baselines build nothing on the scene */
	if ((st = tables(ms, method, &nn, &nx)) == RX_OK)
		scene_system(ms, method, nn);
	return st;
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
	const struct rx_tps_system *sys = NULL;
	const float *nn = NULL, *nx = NULL;
	const struct rx_mesh *m = &ms->mesh;
	const double *c_f = &out->garment_pts[0][0];
	enum rx_status st;
	double t0 = rx_now_ms();

	if ((st = tables(ms, method, &nn, &nx)) != RX_OK ||
	    (st = rx_tps_create(ctx, o->impl, &tps)) != RX_OK)
		goto done;
	if (o->lambda_rel == ms->lambda_rel)
		sys = scene_system(ms, method, nn);
	if ((st = sys ? rx_tps_solve_system(tps, sys, c_f, &out->tps)
	              : rx_tps_solve(tps, (int)ms->n_src, ms->c_r, c_f, nn, o->lambda_rel,
	                             &out->tps)) != RX_OK ||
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

struct rx_map_warp {
	struct rx_register *reg; /* reports on the context it was made on */
	struct rx_map_cpd cpd;   /* region, isometric: CPD's registration instead */
	int is_cpd;
	struct rx_ctx *ctx;
	struct rx_register_stats stats;
	double ms;
};

enum rx_status rx_map_register(struct rx_ctx *ctx, const struct rx_map_scene *ms,
                               const struct rx_map_garment *mg, enum rx_map_method method,
                               const struct rx_map_opts *o, struct rx_map_warp **out)
{
	struct rx_map_warp *w;
	enum rx_status st;
	double t0 = rx_now_ms();

	*out = NULL;
	if (!(w = rx_alloc_array(1, sizeof(*w))))
		return rx_error(ctx, RX_ERR_NOMEM, "map: out of memory");
	w->ctx = ctx;
	if (method == RX_MAP_REGION || method == RX_MAP_ISOMETRIC) {
		w->is_cpd = 1;
		if ((st = rx_map_cpd_register(ctx, ms, mg, rx_map_cpd_iterations(method),
		                              &w->cpd)) != RX_OK) {
			rx_map_warp_destroy(w);
			return st;
		}
		*out = w;
		return RX_OK;
	}
	if ((st = check_method(ctx, method)) != RX_OK) {
		rx_map_warp_destroy(w);
		return st;
	}
	/* The scene contour (model) is warped onto the flat one (target). */
	if ((st = rx_register_create(ctx, o->reg_impl, &w->reg)) != RX_OK ||
	    (st = rx_register_run(w->reg, (const double(*)[2])ms->reg.pts, ms->reg.n,
	                          (const double(*)[2])mg->reg.pts, mg->reg.n, &o->reg,
	                          &w->stats)) != RX_OK) {
		rx_map_warp_destroy(w);
		return st;
	}
	w->ms = rx_now_ms() - t0;
	*out = w;
	return RX_OK;
}

void rx_map_warp_destroy(struct rx_map_warp *w)
{
	if (!w)
		return;
	rx_register_destroy(w->reg);
	rx_map_cpd_free(&w->cpd);
	free(w);
}

enum rx_status rx_map_pair_warped(struct rx_ctx *ctx, struct rx_map_scene *ms,
                                  const struct rx_map_garment *mg, enum rx_map_method method,
                                  const struct rx_map_opts *o, const struct rx_map_warp *w,
                                  struct rx_map_result *out)
{
	enum rx_status st;
	double t0 = rx_now_ms();

	memset(out, 0, sizeof(*out));
	if ((method == RX_MAP_REGION || method == RX_MAP_ISOMETRIC) != w->is_cpd)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "map: a warp of another method than %s",
		                rx_map_method_name(method));
	if (w->is_cpd)
		return rx_map_region_warped(ctx, ms, mg, method, o, &w->cpd, out);
	if ((st = check_method(ctx, method)) != RX_OK || (st = result_alloc(ctx, ms, out)) != RX_OK)
		return st;
	out->reg = w->stats;
	if ((st = rx_register_correspond(w->reg, (const double(*)[2])ms->src_px, ms->n_src,
	                                 (const double(*)[2])mg->full.pts, mg->full.n,
	                                 out->garment_pts, NULL)) != RX_OK) {
		if (w->ctx != ctx)
			rx_error(ctx, st, "%s", rx_ctx_errmsg(w->ctx));
		goto fail;
	}
	out->register_ms = w->ms + (rx_now_ms() - t0);
	if ((st = spline(ctx, ms, mg, method, o, out)) == RX_OK)
		return RX_OK;
fail:
	rx_map_result_free(out);
	return st;
}

enum rx_status rx_map_pair(struct rx_ctx *ctx, struct rx_map_scene *ms,
                           const struct rx_map_garment *mg, enum rx_map_method method,
                           const struct rx_map_opts *o, struct rx_map_result *out)
{
	struct rx_map_warp *w = NULL;
	enum rx_status st;

	memset(out, 0, sizeof(*out));
	if (method == RX_MAP_CPD || method == RX_MAP_NRICP)
		return rx_map_baseline(ctx, ms, mg, method, out);
	if (method == RX_MAP_REGION || method == RX_MAP_ISOMETRIC)
		return rx_map_region(ctx, ms, mg, method, o, out);
	if ((st = check_method(ctx, method)) != RX_OK ||
	    (st = rx_map_register(ctx, ms, mg, method, o, &w)) != RX_OK)
		return st;
	st = rx_map_pair_warped(ctx, ms, mg, method, o, w, out);
	rx_map_warp_destroy(w);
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
