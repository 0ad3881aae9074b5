/* The CPU reference: corner lists, the triangle update, fast marching and
 * Dijkstra over one indexed binary heap. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geodesic/geodesic_impl.h"

enum rx_status rx_geo_topo_build(struct rx_ctx *ctx, const struct rx_mesh *m, struct rx_geo_topo *t)
{
	uint32_t *fill = NULL;
	enum rx_status st = RX_OK;

	memset(t, 0, sizeof(*t));
	t->n_vertices = m->n_vertices;
	t->off = rx_alloc_array((size_t)m->n_vertices + 1, sizeof(*t->off));
	t->opp = rx_alloc_array(6 * (size_t)m->n_triangles + 2, sizeof(*t->opp));
	fill = rx_alloc_array((size_t)m->n_vertices + 1, sizeof(*fill));
	if (!t->off || !t->opp || !fill) {
		st = rx_error(ctx, RX_ERR_NOMEM, "geodesic: out of memory for the mesh topology");
		rx_geo_topo_free(t);
		goto done;
	}
	for (size_t k = 0; k < m->n_triangles; k++) {
		const uint32_t *v = m->tri + 3 * k;
		if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2])
			continue;
		for (int c = 0; c < 3; c++)
			t->off[v[c] + 1]++;
	}
	for (uint32_t v = 0; v < m->n_vertices; v++)
		t->off[v + 1] += t->off[v];
	memcpy(fill, t->off, (size_t)m->n_vertices * sizeof(*fill));
	for (size_t k = 0; k < m->n_triangles; k++) {
		const uint32_t *v = m->tri + 3 * k;
		if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2])
			continue;
		for (int c = 0; c < 3; c++) {
			uint32_t e = fill[v[c]]++;
			t->opp[2 * e] = v[(c + 1) % 3];
			t->opp[2 * e + 1] = v[(c + 2) % 3];
		}
	}
done:
	free(fill);
	return st;
}

void rx_geo_topo_free(struct rx_geo_topo *t)
{
	free(t->off);
	free(t->opp);
	free(t->geo);
	free(t->corner);
	memset(t, 0, sizeof(*t));
}

static double dist3(const float *a, const float *b)
{
	double x = (double)a[0] - b[0], y = (double)a[1] - b[1], z = (double)a[2] - b[2];
	return sqrt(x * x + y * y + z * z);
}

/* With e1 = A − C, e2 = B − C, G = EᵀE and t = (ua, ub), a planar front
 * u(C + x) = u + g·x with |g| = 1 through A and B needs
 * (t − u)ᵀ G⁻¹ (t − u) = 1; its larger root is the arrival time. The front
 * comes through the triangle when −g = λ1 e1 + λ2 e2 with λ ≥ 0, i.e.
 * −G⁻¹(t − u) ≥ 0. Values are shifted by min(ua, ub) so large distances do
 * not cancel. */
/* The solve from the corner's Gram matrix (g11 = |e1|², g12 = e1·e2,
 * g22 = |e2|²) and its edge lengths l1 = |e1|, l2 = |e2|: shared by the update
 * from positions and the one from rx_geo_topo_geometry's table, so both give
 * the same bits. */
static double update_gram(double g11, double g12, double g22, double l1, double l2, double ua,
                          double ub)
{
	double det, m, w1, w2, a, b, c, disc, u;
	double edge = fmin(ua + l1, ub + l2);

	if (!isfinite(ua) || !isfinite(ub))
		return edge;
	det = g11 * g22 - g12 * g12;
	if (!(det > 1e-12 * g11 * g22)) /* degenerate (or zero-length edges) */
		return edge;
	m = fmin(ua, ub);
	w1 = ua - m;
	w2 = ub - m;
	/* The quadratic a u² − 2 b u + c = 0 times det (> 0): the same root with
	 * one division instead of three, which were most of the update's time. */
	a = g11 + g22 - 2 * g12;
	b = (g22 - g12) * w1 + (g11 - g12) * w2;
	c = g22 * w1 * w1 - 2 * g12 * w1 * w2 + g11 * w2 * w2 - det;
	disc = b * b - a * c;
	if (!(a > 0) || disc < 0)
		return edge;
	u = (b + sqrt(disc)) / a;
	w1 -= u;
	w2 -= u;
	/* λ = −G⁻¹w */
	if (-(g22 * w1 - g12 * w2) < 0 || -(g11 * w2 - g12 * w1) < 0)
		return edge;
	return fmin(edge, m + u);
}

/* With e1 = A − C, e2 = B − C, G = EᵀE and t = (ua, ub), a planar front
 * u(C + x) = u + g·x with |g| = 1 through A and B needs
 * (t − u)ᵀ G⁻¹ (t − u) = 1; its larger root is the arrival time. The front
 * comes through the triangle when −g = λ1 e1 + λ2 e2 with λ ≥ 0, i.e.
 * −G⁻¹(t − u) ≥ 0. Values are shifted by min(ua, ub) so large distances do
 * not cancel. */
double rx_geo_update(const float *C, const float *A, const float *B, double ua, double ub)
{
	double e1[3], e2[3], g11 = 0, g12 = 0, g22 = 0;

	for (int k = 0; k < 3; k++) {
		e1[k] = (double)A[k] - C[k];
		e2[k] = (double)B[k] - C[k];
		g11 += e1[k] * e1[k];
		g12 += e1[k] * e2[k];
		g22 += e2[k] * e2[k];
	}
	return update_gram(g11, g12, g22, sqrt(g11), sqrt(g22), ua, ub);
}

/* Per triangle k with corners P0, P1, P2, 9 doubles from geo + 9k: the
 * squared length of the edge opposite each corner i, Σ(P[i+1] − P[i+2])²,
 * the lengths, and the product at each corner, (P[i+2] − P[i])·(P[i+1] − P[i]),
 * summed in the order rx_geo_update sums them so a run over the table is
 * bit-identical to one over positions. Per triangle rather than per corner
 * entry: a third of the bytes, which is what fast marching waits on. */
enum { GEO_E2 = 0, GEO_E = 3, GEO_D = 6, GEO_N = 9 };

static double dot3(const float *p, const float *c, const float *q, const float *d)
{
	double s = 0;
	for (int k = 0; k < 3; k++)
		s += ((double)p[k] - c[k]) * ((double)q[k] - d[k]);
	return s;
}

enum rx_status rx_geo_topo_geometry(struct rx_ctx *ctx, const struct rx_mesh *m,
                                    struct rx_geo_topo *t)
{
	const float *P = m->xyz;
	uint32_t n_e = t->off[t->n_vertices], *fill;

	if (t->geo)
		return RX_OK;
	t->geo = rx_alloc_array(m->n_triangles * (size_t)GEO_N + 1, sizeof(*t->geo));
	t->corner = rx_alloc_array((size_t)n_e + 1, sizeof(*t->corner));
	fill = rx_alloc_array((size_t)t->n_vertices + 1, sizeof(*fill));
	if (!t->geo || !t->corner || !fill || m->n_triangles > UINT32_MAX / 4) {
		free(fill);
		free(t->geo);
		free(t->corner);
		t->geo = NULL;
		t->corner = NULL;
		return rx_error(ctx, RX_ERR_NOMEM, "geodesic: out of memory for the corner table");
	}
	for (size_t k = 0; k < m->n_triangles; k++) {
		const uint32_t *v = m->tri + 3 * k;
		double *g = t->geo + GEO_N * k;
		for (int i = 0; i < 3; i++) {
			const float *p0 = P + 3 * (size_t)v[i],
			            *p1 = P + 3 * (size_t)v[(i + 1) % 3],
			            *p2 = P + 3 * (size_t)v[(i + 2) % 3];
			g[GEO_E2 + i] = dot3(p1, p2, p1, p2);
			g[GEO_E + i] = sqrt(g[GEO_E2 + i]);
			g[GEO_D + i] = dot3(p2, p0, p1, p0);
		}
	}
	/* The entries in rx_geo_topo_build's order. */
	memcpy(fill, t->off, (size_t)t->n_vertices * sizeof(*fill));
	for (size_t k = 0; k < m->n_triangles; k++) {
		const uint32_t *v = m->tri + 3 * k;
		if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2])
			continue;
		for (uint32_t c = 0; c < 3; c++)
			t->corner[fill[v[c]]++] = 4 * (uint32_t)k + c;
	}
	free(fill);
	return RX_OK;
}

enum { ACCEPTED = 1, FIXED = 2 }; /* rx_geo_fmm.done bits */

struct heap_slot {
	double k; /* u[v] */
	uint32_t v;
};

struct rx_geo_fmm {
	uint32_t n;
	uint32_t *ball; /* rx_geo_ball's list */
	int32_t *ring;  /* ring number, -1: not reached; all -1 between calls */
	struct heap_slot *heap;
	uint32_t *pos; /* heap slot of a vertex; UINT32_MAX: not in the heap */
	uint8_t *done; /* accepted */
	double *key;   /* borrowed from the run: u */
	uint32_t size;
};

enum rx_status rx_geo_fmm_create(struct rx_ctx *ctx, uint32_t n_vertices, struct rx_geo_fmm **out)
{
	struct rx_geo_fmm *f = rx_alloc_array(1, sizeof(*f));

	*out = NULL;
	if (f) {
		f->n = n_vertices;
		f->heap = rx_alloc_array((size_t)n_vertices + 1, sizeof(*f->heap));
		f->pos = rx_alloc_array((size_t)n_vertices + 1, sizeof(*f->pos));
		f->done = rx_alloc_array((size_t)n_vertices + 1, 1);
		f->ball = rx_alloc_array((size_t)n_vertices + 1, sizeof(*f->ball));
		f->ring = rx_alloc_array((size_t)n_vertices + 1, sizeof(*f->ring));
		if (f->ring)
			for (uint32_t v = 0; v < n_vertices; v++)
				f->ring[v] = -1;
	}
	if (!f || !f->heap || !f->pos || !f->done || !f->ball || !f->ring) {
		rx_geo_fmm_destroy(f);
		return rx_error(ctx, RX_ERR_NOMEM, "geodesic: out of memory for fast marching");
	}
	*out = f;
	return RX_OK;
}

void rx_geo_fmm_destroy(struct rx_geo_fmm *f)
{
	if (!f)
		return;
	free(f->heap);
	free(f->pos);
	free(f->done);
	free(f->ball);
	free(f->ring);
	free(f);
}

uint32_t rx_geo_ball(struct rx_geo_fmm *f, const struct rx_geo_topo *t, uint32_t source, int rings)
{
	uint32_t head = 0, n = 0;

	f->ball[n++] = source;
	f->ring[source] = 0;
	while (head < n) {
		uint32_t v = f->ball[head++];
		if (f->ring[v] >= rings)
			continue;
		for (uint32_t e = t->off[v]; e < t->off[v + 1]; e++)
			for (int k = 0; k < 2; k++) {
				uint32_t c = t->opp[2 * e + k];
				if (f->ring[c] < 0) {
					f->ring[c] = f->ring[v] + 1;
					f->ball[n++] = c;
				}
			}
	}
	for (uint32_t i = 0; i < n; i++)
		f->ring[f->ball[i]] = -1;
	return n;
}

const uint32_t *rx_geo_ball_list(const struct rx_geo_fmm *f)
{
	return f->ball;
}

/* The heap holds each vertex's key beside its id, so comparisons read the
 * heap's own contiguous slots instead of u at scattered vertices; the
 * comparisons are the same as over u, and so is the order of acceptance. */
static void sift_up(struct rx_geo_fmm *f, uint32_t i, struct heap_slot s)
{
	struct heap_slot *h = f->heap;

	while (i > 0) {
		uint32_t p = (i - 1) / 2;
		if (h[p].k <= s.k)
			break;
		h[i] = h[p];
		f->pos[h[i].v] = i;
		i = p;
	}
	h[i] = s;
	f->pos[s.v] = i;
}

static uint32_t pop(struct rx_geo_fmm *f)
{
	struct heap_slot *h = f->heap, s;
	uint32_t top = h[0].v, i = 0, n;

	f->pos[top] = UINT32_MAX;
	if (--f->size == 0)
		return top;
	n = f->size;
	s = h[n];
	for (;;) {
		uint32_t c = 2 * i + 1;
		if (c >= n)
			break;
		if (c + 1 < n && h[c + 1].k < h[c].k)
			c++;
		if (h[c].k >= s.k)
			break;
		h[i] = h[c];
		f->pos[h[i].v] = i;
		i = c;
	}
	h[i] = s;
	f->pos[s.v] = i;
	return top;
}

static inline void relax(struct rx_geo_fmm *f, uint32_t v, double value)
{
	uint32_t i;

	if (!(value < f->key[v]))
		return;
	f->key[v] = value;
	if ((i = f->pos[v]) == UINT32_MAX)
		i = f->size++;
	sift_up(f, i, (struct heap_slot){value, v});
}

void rx_geo_fmm_run(struct rx_geo_fmm *f, const struct rx_mesh *m, const struct rx_geo_topo *t,
                    uint32_t source, int dijkstra, int rings, double *u)
{
	const float *P = m->xyz;

	for (uint32_t v = 0; v < f->n; v++) {
		u[v] = INFINITY;
		f->pos[v] = UINT32_MAX;
	}
	memset(f->done, 0, f->n);
	f->key = u;
	f->size = 0;
	relax(f, source, 0.0);
	if (rings > 0) {
		uint32_t nb = rx_geo_ball(f, t, source, rings);
		for (uint32_t i = 1; i < nb; i++) {
			uint32_t c = f->ball[i];
			relax(f, c, dist3(P + 3 * (size_t)c, P + 3 * (size_t)source));
			f->done[c] = FIXED;
		}
	}
	while (f->size) {
		uint32_t v = pop(f);
		f->done[v] |= ACCEPTED;
		for (uint32_t e = t->off[v]; e < t->off[v + 1]; e++) {
			uint32_t a = t->opp[2 * e], b = t->opp[2 * e + 1];
			static const uint8_t next[5] = {1, 2, 0, 1, 2};
			const double *g = NULL;
			uint32_t c0 = 0;
			if (t->geo) {
				g = t->geo + (size_t)GEO_N * (t->corner[e] >> 2);
				c0 = t->corner[e] & 3;
			}
			for (int side = 0; side < 2; side++) {
				uint32_t c = side ? b : a, o = side ? a : b;
				const float *Pc = P + 3 * (size_t)c;
				double val;
				if (f->done[c])
					continue;
				/* c at corner c0 + 1 + side; its edge to v is
				 * opposite the third corner, o's edge opposite v's. */
				uint32_t cc = next[c0 + side], co = next[c0 + 1 - side];
				if (g && !dijkstra && (f->done[o] & ACCEPTED))
					val = update_gram(g[GEO_E2 + co], g[GEO_D + cc],
					                  g[GEO_E2 + c0], g[GEO_E + co],
					                  g[GEO_E + c0], u[v], u[o]);
				else if (g)
					val = u[v] + g[GEO_E + co];
				else if (!dijkstra && (f->done[o] & ACCEPTED))
					val = rx_geo_update(Pc, P + 3 * (size_t)v,
					                    P + 3 * (size_t)o, u[v], u[o]);
				else
					val = u[v] + dist3(P + 3 * (size_t)v, Pc);
				relax(f, c, val);
			}
		}
	}
}
