/* The baselines as mapping methods (docs/baselines.md):
 *  - cpd: points of the flat garment (outline and a grid inside) registered
 *    onto points of the worn one by non-rigid CPD; a scene pixel takes the
 *    inverse-distance blend of the photo positions of the K_NEAR moved flat
 *    points nearest to it;
 *  - nricp: the template mesh of the flat mask deformed onto the scene mask;
 *    a scene pixel inside a deformed triangle takes the barycentric blend of
 *    its corners' photo positions, one outside every triangle the value of
 *    the nearest covered pixel. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "register/cpd.h"
#include "register/nricp.h"
#include "segment/contour.h"
#include "pipeline/map_baseline.h"
#include "pipeline/map_impl.h"

/* Points per set for CPD: a quarter on the outline (the mask's own share is
 * far smaller, but the outline is what a mapping must get right). 400 a set
 * measured as accurate as 600 on synth scenes at half the time (about 0.3 s
 * a pair; docs/baselines.md). */
#define CPD_OUTLINE 100
#define CPD_INNER   300
#define K_NEAR      4

/* n_out outline points resampled from contour, then about n_in on a square
 * grid over the mask (cell centres inside it). *pts malloc'd. */
static enum rx_status sample(struct rx_ctx *ctx, const struct rx_image *mask,
                             const double (*contour)[2], size_t nc, size_t n_out, size_t n_in,
                             double (**pts)[2], size_t *n)
{
	size_t area = 0, cap;
	double h;
	enum rx_status st;

	*pts = NULL;
	*n = 0;
	for (size_t i = 0; i < (size_t)mask->width * (size_t)mask->height; i++)
		area += ((const uint8_t *)mask->data)[i] != 0;
	if (area < 16 || nc < 3)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "map: empty garment mask (%zu pixels)",
		                area);
	h = sqrt((double)area / (double)n_in);
	cap = n_out + (size_t)((mask->width / h + 2) * (mask->height / h + 2));
	*pts = rx_alloc_array(cap, sizeof(**pts));
	if (!*pts)
		return rx_error(ctx, RX_ERR_NOMEM, "map: out of memory");
	if ((st = rx_segment_resample_points(ctx, contour, nc, n_out, *pts)) != RX_OK)
		return st;
	*n = n_out;
	for (double y = h / 2; y < mask->height; y += h)
		for (double x = h / 2; x < mask->width; x += h) {
			long px = lround(x), py = lround(y);
			if (px < mask->width && py < mask->height && *n < cap &&
			    *rx_image_u8(mask, (int)px, (int)py)) {
				(*pts)[*n][0] = x;
				(*pts)[*n][1] = y;
				(*n)++;
			}
		}
	return RX_OK;
}

/* Mesh vertex v's photo pixel from the K_NEAR moved points nearest to its
 * scene pixel (weights 1 / (d^2 + 1/4)). */
static void blend(const double (*t)[2], const double (*y)[2], size_t m, double px, double py,
                  double uv[2])
{
	double best[K_NEAR];
	size_t idx[K_NEAR], k = 0;
	double sw = 0;

	for (size_t j = 0; j < m; j++) {
		double d = (t[j][0] - px) * (t[j][0] - px) + (t[j][1] - py) * (t[j][1] - py);
		size_t i;
		if (k == K_NEAR && d >= best[K_NEAR - 1])
			continue;
		i = k < K_NEAR ? k++ : K_NEAR - 1;
		for (; i > 0 && best[i - 1] > d; i--) {
			best[i] = best[i - 1];
			idx[i] = idx[i - 1];
		}
		best[i] = d;
		idx[i] = j;
	}
	uv[0] = uv[1] = 0;
	for (size_t i = 0; i < k; i++) {
		double w = 1 / (best[i] + 0.25);
		uv[0] += w * y[idx[i]][0];
		uv[1] += w * y[idx[i]][1];
		sw += w;
	}
	uv[0] /= sw;
	uv[1] /= sw;
}

enum rx_status rx_map_cpd_register(struct rx_ctx *ctx, const struct rx_map_scene *ms,
                                   const struct rx_map_garment *mg, int max_iter,
                                   struct rx_map_cpd *out)
{
	const double(*sc)[2], (*gc)[2];
	double(*x)[2] = NULL, t0 = rx_now_ms();
	size_t n, nsc, ngc;
	struct rx_cpd_opts o;
	enum rx_status st;

	memset(out, 0, sizeof(*out));
	sc = rx_map_scene_contour(ms, &nsc);
	gc = rx_map_garment_contour(mg, &ngc);
	rx_cpd_defaults(&o);
	if (max_iter > 0)
		o.max_iter = max_iter;
	if ((st = sample(ctx, rx_map_scene_mask(ms), sc, nsc, CPD_OUTLINE, CPD_INNER, &x, &n)) !=
	            RX_OK ||
	    (st = sample(ctx, rx_map_garment_mask(mg), gc, ngc, CPD_OUTLINE, CPD_INNER, &out->y,
	                 &out->m)) != RX_OK)
		goto out;
	if (!(out->t = rx_alloc_array(out->m, sizeof(*out->t)))) {
		st = rx_error(ctx, RX_ERR_NOMEM, "map: out of memory");
		goto out;
	}
	st = rx_cpd_run(ctx, (const double(*)[2])x, n, (const double(*)[2])out->y, out->m, &o,
	                out->t, NULL);
	out->ms = rx_now_ms() - t0;
out:
	free(x);
	if (st != RX_OK)
		rx_map_cpd_free(out);
	return st;
}

void rx_map_cpd_blend(const struct rx_map_scene *ms, const struct rx_map_cpd *c, double *uv)
{
	const struct rx_mesh *mesh = rx_map_scene_mesh(ms);

	for (uint32_t v = 0; v < mesh->n_vertices; v++) {
		uint32_t p = mesh->vertex_pixel[v];
		blend((const double(*)[2])c->t, (const double(*)[2])c->y, c->m,
		      p % (uint32_t)mesh->width, p / (uint32_t)mesh->width, &uv[2 * (size_t)v]);
	}
}

void rx_map_cpd_at(const struct rx_map_cpd *c, double px, double py, double uv[2])
{
	blend((const double(*)[2])c->t, (const double(*)[2])c->y, c->m, px, py, uv);
}

void rx_map_cpd_free(struct rx_map_cpd *c)
{
	free(c->y);
	free(c->t);
	memset(c, 0, sizeof(*c));
}

static enum rx_status map_cpd(struct rx_ctx *ctx, const struct rx_map_scene *ms,
                              const struct rx_map_garment *mg, struct rx_map_result *out)
{
	struct rx_map_cpd c;
	enum rx_status st;
	double t0;

	if ((st = rx_map_cpd_register(ctx, ms, mg, 0, &c)) != RX_OK)
		return st;
	out->register_ms = c.ms;
	t0 = rx_now_ms();
	rx_map_cpd_blend(ms, &c, out->uv);
	out->tps_ms = rx_now_ms() - t0;
	rx_map_cpd_free(&c);
	return RX_OK;
}

/* Triangle (a, b, c) of the deformed template rasterised at pixel centres:
 * photo positions by barycentric weights into uv (F32 × 2), covered set. */
static void raster(double p[3][2], double q[3][2], struct rx_image *uv, uint8_t *covered)
{
	const double *a = p[0], *b = p[1], *c = p[2];
	double det = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]);
	long x0 = lround(floor(fmin(a[0], fmin(b[0], c[0])))),
	     x1 = lround(ceil(fmax(a[0], fmax(b[0], c[0]))));
	long y0 = lround(floor(fmin(a[1], fmin(b[1], c[1])))),
	     y1 = lround(ceil(fmax(a[1], fmax(b[1], c[1]))));

	if (fabs(det) < 1e-12)
		return; /* collapsed */
	x0 = x0 < 0 ? 0 : x0;
	y0 = y0 < 0 ? 0 : y0;
	x1 = x1 >= uv->width ? uv->width - 1 : x1;
	y1 = y1 >= uv->height ? uv->height - 1 : y1;
	for (long y = y0; y <= y1; y++)
		for (long x = x0; x <= x1; x++) {
			double l1 = ((x - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (y - a[1])) / det;
			double l2 = ((b[0] - a[0]) * (y - a[1]) - (x - a[0]) * (b[1] - a[1])) / det;
			double l0 = 1 - l1 - l2;
			float *o;
			if (l0 < -1e-9 || l1 < -1e-9 || l2 < -1e-9)
				continue;
			o = rx_image_f32(uv, (int)x, (int)y);
			o[0] = (float)(l0 * q[0][0] + l1 * q[1][0] + l2 * q[2][0]);
			o[1] = (float)(l0 * q[0][1] + l1 * q[1][1] + l2 * q[2][1]);
			covered[y * uv->width + x] = 1;
		}
}

static enum rx_status map_nricp(struct rx_ctx *ctx, const struct rx_map_scene *ms,
                                const struct rx_map_garment *mg, struct rx_map_result *out)
{
	const struct rx_mesh *mesh = rx_map_scene_mesh(ms);
	const struct rx_image *smask = rx_map_scene_mask(ms);
	struct rx_nricp_template t = {0};
	struct rx_nricp_opts o;
	struct rx_image uv = {0}, cov = {0};
	double(*moved)[2] = NULL, t0 = rx_now_ms();
	int32_t *near = NULL;
	enum rx_status st;

	rx_nricp_defaults(&o);
	if ((st = rx_nricp_template(ctx, rx_map_garment_mask(mg), o.nodes, &t)) != RX_OK)
		goto out;
	moved = rx_alloc_array(t.n_nodes, sizeof(*moved));
	near = rx_alloc_array((size_t)smask->width * (size_t)smask->height, sizeof(*near));
	if (!moved || !near) {
		st = rx_error(ctx, RX_ERR_NOMEM, "map: out of memory");
		goto out;
	}
	if ((st = rx_nricp_run(ctx, &t, smask, &o, moved, NULL)) != RX_OK)
		goto out;
	out->register_ms = rx_now_ms() - t0;
	t0 = rx_now_ms();
	if ((st = rx_image_alloc(ctx, &uv, smask->width, smask->height, 2, RX_PIX_F32)) != RX_OK ||
	    (st = rx_image_alloc(ctx, &cov, smask->width, smask->height, 1, RX_PIX_U8)) != RX_OK)
		goto out;
	for (uint32_t i = 0; i < t.n_tri; i++) {
		double p[3][2], q[3][2];
		for (int k = 0; k < 3; k++) {
			memcpy(p[k], moved[t.tri[i][k]], sizeof(p[k]));
			memcpy(q[k], t.node[t.tri[i][k]], sizeof(q[k]));
		}
		raster(p, q, &uv, cov.data);
	}
	if ((st = rx_image_nearest_set(ctx, &cov, near)) != RX_OK) {
		rx_ctx_prefix_error(ctx, "map: the deformed template covers no pixel: ");
		goto out;
	}
	for (uint32_t v = 0; v < mesh->n_vertices; v++) {
		const float *f = (const float *)uv.data + 2 * (size_t)near[mesh->vertex_pixel[v]];
		out->uv[2 * (size_t)v] = f[0];
		out->uv[2 * (size_t)v + 1] = f[1];
	}
	out->tps_ms = rx_now_ms() - t0;
out:
	rx_nricp_template_free(&t);
	rx_image_free(&uv);
	rx_image_free(&cov);
	free(moved);
	free(near);
	return st;
}

enum rx_status rx_map_baseline(struct rx_ctx *ctx, const struct rx_map_scene *ms,
                               const struct rx_map_garment *mg, enum rx_map_method method,
                               struct rx_map_result *out)
{
	const struct rx_mesh *m = rx_map_scene_mesh(ms);
	enum rx_status st;

	memset(out, 0, sizeof(*out));
	out->n_vertices = m->n_vertices;
	out->uv = rx_alloc_array((size_t)m->n_vertices * 2, sizeof(double));
	if (!out->uv) {
		st = rx_error(ctx, RX_ERR_NOMEM, "map: out of memory");
		goto fail;
	}
	st = method == RX_MAP_CPD     ? map_cpd(ctx, ms, mg, out)
	     : method == RX_MAP_NRICP ? map_nricp(ctx, ms, mg, out)
	                              : rx_error(ctx, RX_ERR_INVALID_ARG, "map: %s is no baseline",
	                                         rx_map_method_name(method));
	if (st != RX_OK || (st = rx_map_result_image(ctx, m, out)) != RX_OK)
		goto fail;
	/* No projection here: the share measured is the share delivered. */
	rx_map_project_inside(rx_map_garment_mask(mg), NULL, m->n_vertices, out->uv, 0,
	                      &out->n_outside);
	out->inside_raw =
	        1.0 - (double)out->n_outside / (double)(m->n_vertices ? m->n_vertices : 1);
	return RX_OK;
fail:
	rx_map_result_free(out);
	return st;
}
