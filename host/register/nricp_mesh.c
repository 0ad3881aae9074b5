/* NRICP's template mesh over a mask (see nricp.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "register/nricp.h"

void rx_nricp_template_free(struct rx_nricp_template *t)
{
	if (!t)
		return;
	free(t->node);
	free(t->tri);
	free(t->edge);
	free(t->outline);
	memset(t, 0, sizeof(*t));
}

static uint32_t find(uint32_t *up, uint32_t a)
{
	while (up[a] != a)
		a = up[a] = up[up[a]];
	return a;
}

/* Grid of gx × gy nodes; cell (i, j) splits into (a, b, c) and (b, d, c) with
 * a = (i, j), b = (i+1, j), c = (i, j+1), d = (i+1, j+1). Edge counts per
 * kind: h[a] = a-b, v[a] = a-c, g[a] = b-c (the cell's diagonal). */
struct grid {
	int gx, gy;
	double x0, y0, h;
	unsigned char *keep; /* 2 per cell */
	uint32_t *id;        /* node number or UINT32_MAX */
	unsigned char *eh, *ev, *eg;
};

static int cell_in(const struct rx_image *mask, const struct grid *g, int i, int j, int second)
{
	double cx = g->x0 + (i + (second ? 2 : 1) / 3.0) * g->h;
	double cy = g->y0 + (j + (second ? 2 : 1) / 3.0) * g->h;
	long x = lround(cx), y = lround(cy);
	return x >= 0 && y >= 0 && x < mask->width && y < mask->height &&
	       *rx_image_u8(mask, (int)x, (int)y);
}

/* Keeps the triangles of the connected piece with the most triangles. */
static enum rx_status largest_piece(struct rx_ctx *ctx, struct grid *g)
{
	size_t nn = (size_t)g->gx * (size_t)g->gy, nc = (size_t)(g->gx - 1) * (size_t)(g->gy - 1);
	uint32_t *up = rx_alloc_array(nn, sizeof(*up)), *cnt = rx_alloc_array(nn, sizeof(*cnt));
	uint32_t best = 0;

	if (!up || !cnt) {
		free(up);
		free(cnt);
		return rx_error(ctx, RX_ERR_NOMEM, "nricp: out of memory");
	}
	for (size_t k = 0; k < nn; k++)
		up[k] = (uint32_t)k;
	for (size_t c = 0; c < nc; c++) {
		uint32_t i = (uint32_t)(c % (size_t)(g->gx - 1)),
		         j = (uint32_t)(c / (size_t)(g->gx - 1));
		uint32_t a = j * (uint32_t)g->gx + i, b = a + 1, cc = a + (uint32_t)g->gx,
		         d = cc + 1;
		if (g->keep[2 * c]) {
			up[find(up, b)] = find(up, a);
			up[find(up, cc)] = find(up, a);
		}
		if (g->keep[2 * c + 1]) {
			up[find(up, d)] = find(up, b);
			up[find(up, cc)] = find(up, b);
		}
	}
	for (size_t c = 0; c < nc; c++) {
		uint32_t a = (uint32_t)((c / (size_t)(g->gx - 1)) * (size_t)g->gx +
		                        c % (size_t)(g->gx - 1));
		uint32_t r = find(up, a + 1); /* b is in both triangles */
		cnt[r] += g->keep[2 * c] + g->keep[2 * c + 1];
		if (cnt[r] > cnt[best])
			best = r;
	}
	for (size_t c = 0; c < nc; c++) {
		uint32_t a = (uint32_t)((c / (size_t)(g->gx - 1)) * (size_t)g->gx +
		                        c % (size_t)(g->gx - 1));
		if (find(up, a + 1) != best)
			g->keep[2 * c] = g->keep[2 * c + 1] = 0;
	}
	free(up);
	free(cnt);
	return RX_OK;
}

/* Numbers the used nodes along the shorter side first (small band), lists
 * triangles, edges and outline nodes. */
static enum rx_status number(struct rx_ctx *ctx, struct grid *g, struct rx_nricp_template *t)
{
	size_t nn = (size_t)g->gx * (size_t)g->gy, nc = (size_t)(g->gx - 1) * (size_t)(g->gy - 1);
	int cols_first = g->gx >= g->gy; /* column by column when the grid is wide */
	uint32_t n = 0, nt = 0, ne = 0;

	for (size_t c = 0; c < nc; c++) {
		size_t i = c % (size_t)(g->gx - 1), j = c / (size_t)(g->gx - 1),
		       a = j * (size_t)g->gx + i;
		size_t b = a + 1, cc = a + (size_t)g->gx, d = cc + 1;
		if (g->keep[2 * c]) {
			g->eh[a]++, g->ev[a]++, g->eg[a]++;
			g->id[a] = g->id[b] = g->id[cc] = 0;
			nt++;
		}
		if (g->keep[2 * c + 1]) {
			g->ev[b]++, g->eh[cc]++, g->eg[a]++;
			g->id[b] = g->id[d] = g->id[cc] = 0;
			nt++;
		}
	}
	for (int u = 0; u < (cols_first ? g->gx : g->gy); u++)
		for (int w = 0; w < (cols_first ? g->gy : g->gx); w++) {
			size_t k = cols_first ? (size_t)w * (size_t)g->gx + (size_t)u
			                      : (size_t)u * (size_t)g->gx + (size_t)w;
			if (g->id[k] == 0)
				g->id[k] = ++n; /* 1-based while numbering */
		}
	for (size_t k = 0; k < nn; k++)
		g->id[k] = g->id[k] == UINT32_MAX ? UINT32_MAX : g->id[k] - 1;
	for (size_t k = 0; k < nn; k++)
		ne += (g->eh[k] > 0) + (g->ev[k] > 0) + (g->eg[k] > 0);
	if (n < RX_NRICP_MIN_NODES || n > RX_NRICP_MAX_NODES)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "nricp: the template has %u nodes (%d to %d): mask too small?", n,
		                RX_NRICP_MIN_NODES, RX_NRICP_MAX_NODES);
	t->node = rx_alloc_array(n, sizeof(*t->node));
	t->tri = rx_alloc_array(nt, sizeof(*t->tri));
	t->edge = rx_alloc_array(ne, sizeof(*t->edge));
	t->outline = rx_alloc_array(n, 1);
	if (!t->node || !t->tri || !t->edge || !t->outline)
		return rx_error(ctx, RX_ERR_NOMEM, "nricp: out of memory");
	for (size_t k = 0; k < nn; k++) {
		uint32_t id = g->id[k];
		size_t i = k % (size_t)g->gx, j = k / (size_t)g->gx;
		/* Each kind of edge from k: right (h), down (v), the diagonal of the
		 * cell k is the top-left corner of: from k + 1 to k + gx (g). */
		const size_t to[3] = {k + 1, k + (size_t)g->gx, k + (size_t)g->gx};
		const size_t from[3] = {k, k, k + 1};
		const unsigned char cnt[3] = {g->eh[k], g->ev[k], g->eg[k]};
		if (id != UINT32_MAX) {
			t->node[id][0] = g->x0 + (double)i * g->h;
			t->node[id][1] = g->y0 + (double)j * g->h;
		}
		for (int e = 0; e < 3; e++) {
			uint32_t a, b;
			if (!cnt[e])
				continue;
			a = g->id[from[e]];
			b = g->id[to[e]];
			t->edge[t->n_edges][0] = a < b ? a : b;
			t->edge[t->n_edges][1] = a < b ? b : a;
			if (t->edge[t->n_edges][1] - t->edge[t->n_edges][0] > t->band)
				t->band = t->edge[t->n_edges][1] - t->edge[t->n_edges][0];
			t->n_edges++;
			if (cnt[e] == 1)
				t->outline[a] = t->outline[b] = 1;
		}
	}
	for (size_t c = 0; c < nc; c++) {
		size_t i = c % (size_t)(g->gx - 1), j = c / (size_t)(g->gx - 1),
		       a = j * (size_t)g->gx + i;
		size_t b = a + 1, cc = a + (size_t)g->gx, d = cc + 1;
		if (g->keep[2 * c]) {
			t->tri[t->n_tri][0] = g->id[a];
			t->tri[t->n_tri][1] = g->id[b];
			t->tri[t->n_tri++][2] = g->id[cc];
		}
		if (g->keep[2 * c + 1]) {
			t->tri[t->n_tri][0] = g->id[b];
			t->tri[t->n_tri][1] = g->id[d];
			t->tri[t->n_tri++][2] = g->id[cc];
		}
	}
	t->n_nodes = n;
	return RX_OK;
}

enum rx_status rx_nricp_template(struct rx_ctx *ctx, const struct rx_image *mask, int nodes,
                                 struct rx_nricp_template *out)
{
	struct grid g = {0};
	int x0 = mask->width, y0 = mask->height, x1 = -1, y1 = -1;
	size_t area = 0, nn, nc;
	enum rx_status st;

	memset(out, 0, sizeof(*out));
	if (mask->channels != 1 || mask->type != RX_PIX_U8 || !mask->data ||
	    nodes < RX_NRICP_MIN_NODES || nodes > RX_NRICP_MAX_NODES)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "nricp: template needs a U8 mask and %d to %d nodes (%d)",
		                RX_NRICP_MIN_NODES, RX_NRICP_MAX_NODES, nodes);
	for (int y = 0; y < mask->height; y++)
		for (int x = 0; x < mask->width; x++)
			if (*rx_image_u8(mask, x, y)) {
				area++;
				x0 = x < x0 ? x : x0;
				x1 = x > x1 ? x : x1;
				y0 = y < y0 ? y : y0;
				y1 = y > y1 ? y : y1;
			}
	if (area < 4 * RX_NRICP_MIN_NODES)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "nricp: the template mask has %zu pixels (empty?)", area);
	g.h = sqrt((double)area / nodes);
	g.h = g.h < 2 ? 2 : g.h;
	g.gx = (int)floor((x1 - x0) / g.h) + 2;
	g.gy = (int)floor((y1 - y0) / g.h) + 2;
	g.x0 = (x0 + x1 - (g.gx - 1) * g.h) / 2; /* the grid centred on the box */
	g.y0 = (y0 + y1 - (g.gy - 1) * g.h) / 2;
	nn = (size_t)g.gx * (size_t)g.gy;
	nc = (size_t)(g.gx - 1) * (size_t)(g.gy - 1);
	g.keep = rx_alloc_array(2 * nc, 1);
	g.id = rx_alloc_array(nn, sizeof(*g.id));
	g.eh = rx_alloc_array(nn, 1);
	g.ev = rx_alloc_array(nn, 1);
	g.eg = rx_alloc_array(nn, 1);
	if (!g.keep || !g.id || !g.eh || !g.ev || !g.eg) {
		st = rx_error(ctx, RX_ERR_NOMEM, "nricp: out of memory");
		goto out;
	}
	for (size_t c = 0; c < nc; c++) {
		int i = (int)(c % (size_t)(g.gx - 1)), j = (int)(c / (size_t)(g.gx - 1));
		g.keep[2 * c] = (unsigned char)cell_in(mask, &g, i, j, 0);
		g.keep[2 * c + 1] = (unsigned char)cell_in(mask, &g, i, j, 1);
	}
	for (size_t k = 0; k < nn; k++)
		g.id[k] = UINT32_MAX;
	if ((st = largest_piece(ctx, &g)) != RX_OK || (st = number(ctx, &g, out)) != RX_OK)
		goto out;
	out->spacing = g.h;
out:
	if (st != RX_OK)
		rx_nricp_template_free(out);
	free(g.keep);
	free(g.id);
	free(g.eh);
	free(g.ev);
	free(g.eg);
	return st;
}
