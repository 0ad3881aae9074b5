/* Optimal-step non-rigid ICP in 2D: closest points and the banded solves (see
 * nricp.h; the template and the distance transform are in nricp_mesh.c). */
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "register/nricp.h"

void rx_nricp_defaults(struct rx_nricp_opts *o)
{
	o->nodes = 400;
	o->alpha_max = 50;
	o->alpha_min = 0.5;
	o->n_alpha = 10;
	o->max_inner = 15;
	o->eps_px = 0.1;
	o->gamma = 1;
}

/* The target: its mask, for every pixel the nearest outline pixel, and the
 * normalisation (mean and root-mean-square radius of the mask's pixels). */
struct target {
	const struct rx_image *mask;
	int32_t *near;
	double mean[2], scale;
};

static enum rx_status target_make(struct rx_ctx *ctx, const struct rx_image *mask,
                                  struct target *tg)
{
	int w = mask->width, h = mask->height;
	struct rx_image line = {0};
	double n = 0, ss = 0;
	enum rx_status st;

	tg->mask = mask;
	tg->mean[0] = tg->mean[1] = 0;
	if (mask->channels != 1 || mask->type != RX_PIX_U8 || !mask->data)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "nricp: the target must be a U8 mask");
	if ((st = rx_image_alloc(ctx, &line, w, h, 1, RX_PIX_U8)) != RX_OK)
		return st;
	for (int y = 0; y < h; y++)
		for (int x = 0; x < w; x++) {
			if (!*rx_image_u8(mask, x, y))
				continue;
			*rx_image_u8(&line, x, y) =
			        x == 0 || y == 0 || x == w - 1 || y == h - 1 ||
			        !*rx_image_u8(mask, x - 1, y) || !*rx_image_u8(mask, x + 1, y) ||
			        !*rx_image_u8(mask, x, y - 1) || !*rx_image_u8(mask, x, y + 1);
			tg->mean[0] += x;
			tg->mean[1] += y;
			n++;
		}
	if (n < 16) {
		st = rx_error(ctx, RX_ERR_INVALID_ARG,
		              "nricp: the target mask has %.0f pixels (empty?)", n);
		goto out;
	}
	tg->mean[0] /= n;
	tg->mean[1] /= n;
	for (int y = 0; y < h; y++)
		for (int x = 0; x < w; x++)
			if (*rx_image_u8(mask, x, y))
				ss += (x - tg->mean[0]) * (x - tg->mean[0]) +
				      (y - tg->mean[1]) * (y - tg->mean[1]);
	tg->scale = sqrt(ss / n);
	tg->near = rx_alloc_array((size_t)w * (size_t)h, sizeof(*tg->near));
	if (!tg->near) {
		st = rx_error(ctx, RX_ERR_NOMEM, "nricp: out of memory");
		goto out;
	}
	if ((st = rx_image_nearest_set(ctx, &line, tg->near)) != RX_OK)
		rx_ctx_prefix_error(ctx, "nricp: target outline: ");
out:
	rx_image_free(&line);
	return st;
}

/* The nearest target outline pixel of p (target pixels) and whether p lies
 * in the mask; p outside the frame is clamped into it first. */
static void closest(const struct target *tg, const double p[2], double q[2], int *inside)
{
	int w = tg->mask->width, h = tg->mask->height;
	long x = lround(p[0]), y = lround(p[1]);
	int32_t k;

	x = x < 0 ? 0 : x >= w ? w - 1 : x;
	y = y < 0 ? 0 : y >= h ? h - 1 : y;
	k = tg->near[(size_t)y * (size_t)w + (size_t)x];
	q[0] = k % w;
	q[1] = k / w;
	*inside = lround(p[0]) == x && lround(p[1]) == y && *rx_image_u8(tg->mask, (int)x, (int)y);
}

struct solver {
	size_t n, nn, kd; /* nodes, unknown rows (3n), half band */
	double *ab, *b;   /* band of the normal matrix (upper, column-major), right sides */
	double (*v)[2];   /* template nodes, normalised */
};

static void band_add(struct solver *s, size_t r, size_t c, double val)
{
	s->ab[(s->kd + r - c) + c * (s->kd + 1)] += val; /* r <= c <= r + kd */
}

/* Normal equations of E(X) for stiffness alpha, targets u, weights wt:
 * (alpha^2 (M^T M kron G^2) + D^T W^2 D) X = D^T W^2 U; solved in place (b
 * gets X). */
static enum rx_status solve(struct rx_ctx *ctx, struct solver *s, const struct rx_nricp_template *t,
                            double alpha, double gamma, const double (*u)[2],
                            const unsigned char *wt)
{
	const double g2[3] = {1, 1, gamma * gamma};
	lapack_int info;

	memset(s->ab, 0, (s->kd + 1) * s->nn * sizeof(double));
	memset(s->b, 0, 2 * s->nn * sizeof(double));
	for (uint32_t e = 0; e < t->n_edges; e++) {
		size_t a = t->edge[e][0], c = t->edge[e][1];
		for (size_t k = 0; k < 3; k++) {
			double val = alpha * alpha * g2[k];
			band_add(s, 3 * a + k, 3 * a + k, val);
			band_add(s, 3 * c + k, 3 * c + k, val);
			band_add(s, 3 * a + k, 3 * c + k, -val);
		}
	}
	for (size_t i = 0; i < s->n; i++) {
		const double vb[3] = {s->v[i][0], s->v[i][1], 1};
		if (!wt[i])
			continue;
		for (size_t k = 0; k < 3; k++) {
			for (size_t l = k; l < 3; l++)
				band_add(s, 3 * i + k, 3 * i + l, vb[k] * vb[l]);
			s->b[3 * i + k] += vb[k] * u[i][0];
			s->b[3 * i + k + s->nn] += vb[k] * u[i][1];
		}
	}
	info = LAPACKE_dpbsv(LAPACK_COL_MAJOR, 'U', (lapack_int)s->nn, (lapack_int)s->kd, 2, s->ab,
	                     (lapack_int)s->kd + 1, s->b, (lapack_int)s->nn);
	if (info != 0)
		return rx_error(ctx, RX_ERR_SINGULAR,
		                "nricp: the system at alpha %g is not positive definite (%d)",
		                alpha, (int)info);
	return RX_OK;
}

static enum rx_status check(struct rx_ctx *ctx, const struct rx_nricp_template *t,
                            const struct rx_nricp_opts *o)
{
	if (!t->n_nodes || t->n_nodes > RX_NRICP_MAX_NODES || !t->n_edges)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "nricp: empty template");
	if (!(o->alpha_max > 0) || !(o->alpha_min > 0) || !(o->alpha_min <= o->alpha_max) ||
	    o->n_alpha < 1 || o->n_alpha > 100 || o->max_inner < 1 || !(o->eps_px > 0) ||
	    !(o->gamma > 0) || !isfinite(o->alpha_max) || !isfinite(o->gamma))
		return rx_error(
		        ctx, RX_ERR_INVALID_ARG,
		        "nricp: options out of range (alpha %g to %g in %d steps, %d solves, "
		        "eps %g px, gamma %g)",
		        o->alpha_max, o->alpha_min, o->n_alpha, o->max_inner, o->eps_px, o->gamma);
	return RX_OK;
}

enum rx_status rx_nricp_run(struct rx_ctx *ctx, const struct rx_nricp_template *t,
                            const struct rx_image *target, const struct rx_nricp_opts *o,
                            double (*moved)[2], struct rx_nricp_stats *stats)
{
	struct rx_nricp_stats sd = {0};
	struct target tg = {0};
	struct solver s = {0};
	double(*cur)[2] = NULL, (*u)[2] = NULL, mt[2] = {0, 0}, st_ = 0, t0 = rx_now_ms();
	unsigned char *wt = NULL;
	size_t n = t->n_nodes, no = 0;
	enum rx_status st;

	if (!stats)
		stats = &sd;
	memset(stats, 0, sizeof(*stats));
	if ((st = check(ctx, t, o)) != RX_OK || (st = target_make(ctx, target, &tg)) != RX_OK)
		goto out;
	s.n = n;
	s.nn = 3 * n;
	s.kd = 3 * (size_t)t->band + 2;
	s.ab = rx_alloc_array((s.kd + 1) * s.nn, sizeof(double));
	s.b = rx_alloc_array(2 * s.nn, sizeof(double));
	s.v = rx_alloc_array(n, sizeof(*s.v));
	cur = rx_alloc_array(n, sizeof(*cur));
	u = rx_alloc_array(n, sizeof(*u));
	wt = rx_alloc_array(n, 1);
	if (!s.ab || !s.b || !s.v || !cur || !u || !wt) {
		st = rx_error(ctx, RX_ERR_NOMEM, "nricp: out of memory (%zu nodes)", n);
		goto out;
	}
	for (size_t i = 0; i < n; i++) {
		mt[0] += t->node[i][0] / (double)n;
		mt[1] += t->node[i][1] / (double)n;
	}
	for (size_t i = 0; i < n; i++)
		st_ += (pow(t->node[i][0] - mt[0], 2) + pow(t->node[i][1] - mt[1], 2)) / (double)n;
	st_ = sqrt(st_);
	for (size_t i = 0; i < n; i++) {
		s.v[i][0] = (t->node[i][0] - mt[0]) / st_;
		s.v[i][1] = (t->node[i][1] - mt[1]) / st_;
		/* X_i = identity: the template at the target's centroid and scale. */
		cur[i][0] = s.v[i][0] * tg.scale + tg.mean[0];
		cur[i][1] = s.v[i][1] * tg.scale + tg.mean[1];
	}
	for (int step = 0; step < o->n_alpha; step++) {
		double alpha = o->n_alpha == 1
		                       ? o->alpha_max
		                       : o->alpha_max * pow(o->alpha_min / o->alpha_max,
		                                            (double)step / (o->n_alpha - 1));
		for (int it = 0; it < o->max_inner; it++) {
			double delta = 0;
			for (size_t i = 0; i < n; i++) {
				double q[2];
				int in;
				closest(&tg, cur[i], q, &in);
				wt[i] = t->outline[i] || !in;
				u[i][0] = (q[0] - tg.mean[0]) / tg.scale;
				u[i][1] = (q[1] - tg.mean[1]) / tg.scale;
			}
			if ((st = solve(ctx, &s, t, alpha, o->gamma, (const double(*)[2])u, wt)) !=
			    RX_OK)
				goto out;
			stats->solves++;
			for (size_t i = 0; i < n; i++) {
				const double *x0 = s.b + 3 * i, *x1 = s.b + s.nn + 3 * i;
				double p0 =
				        (s.v[i][0] * x0[0] + s.v[i][1] * x0[1] + x0[2]) * tg.scale +
				        tg.mean[0];
				double p1 =
				        (s.v[i][0] * x1[0] + s.v[i][1] * x1[1] + x1[2]) * tg.scale +
				        tg.mean[1];
				double d = hypot(p0 - cur[i][0], p1 - cur[i][1]);
				if (!isfinite(d)) {
					st = rx_error(ctx, RX_ERR_SINGULAR,
					              "nricp: node %zu not finite at alpha %g", i,
					              alpha);
					goto out;
				}
				delta = d > delta ? d : delta;
				cur[i][0] = p0;
				cur[i][1] = p1;
			}
			if (delta < o->eps_px)
				break;
			stats->capped += it == o->max_inner - 1;
		}
	}
	for (size_t i = 0; i < n; i++) {
		double q[2];
		int in;
		moved[i][0] = cur[i][0];
		moved[i][1] = cur[i][1];
		if (!t->outline[i])
			continue;
		closest(&tg, cur[i], q, &in);
		stats->outline_px += hypot(q[0] - cur[i][0], q[1] - cur[i][1]);
		no++;
	}
	stats->outline_px /= no ? (double)no : 1;
out:
	stats->ms = rx_now_ms() - t0;
	free(tg.near);
	free(s.ab);
	free(s.b);
	free(s.v);
	free(cur);
	free(u);
	free(wt);
	return st;
}
