/* Tiles for the OpenCL block Gauss–Seidel (rx_geo_tiles, geodesic_impl.h):
 * a Morton order over the mesh's image plane cut into runs, each run's halo
 * and corner entries in local indices, the tile graph and a greedy colouring.
 * Everything is in a fixed order, so the same mesh gives the same tiles. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geodesic/geodesic_impl.h"

/* qsort's order, where the radix sort has no scratch. */
static int by_code(const void *x, const void *y)
{
	uint64_t p = *(const uint64_t *)x, q = *(const uint64_t *)y;
	return p < q ? -1 : p > q;
}

void rx_geo_radix(uint64_t *key, uint32_t *val, uint64_t *tk, uint32_t *tv, uint32_t n)
{
	uint64_t *k0 = key, *k1 = tk;
	uint32_t *v0 = val, *v1 = tv;

	for (int sh = 0; sh < 64 && n; sh += 8) {
		uint32_t cnt[256] = {0}, sum = 0;
		for (uint32_t i = 0; i < n; i++)
			cnt[k0[i] >> sh & 255]++;
		if (cnt[k0[0] >> sh & 255] == n)
			continue;
		for (int d = 0; d < 256; d++) {
			uint32_t c = cnt[d];
			cnt[d] = sum;
			sum += c;
		}
		for (uint32_t i = 0; i < n; i++) {
			uint32_t at = cnt[k0[i] >> sh & 255]++;
			k1[at] = k0[i];
			if (val)
				v1[at] = v0[i];
		}
		uint64_t *kt = k0;
		uint32_t *vt = v0;
		k0 = k1, k1 = kt, v0 = v1, v1 = vt;
	}
	if (k0 != key)
		memcpy(key, k0, (size_t)n * sizeof(*key));
	if (val && v0 != val)
		memcpy(val, v0, (size_t)n * sizeof(*val));
}

/* Spreads the low 16 bits of x to the even bits. */
static uint32_t spread(uint32_t x)
{
	x &= 0xffff;
	x = (x | x << 8) & 0x00ff00ff;
	x = (x | x << 4) & 0x0f0f0f0f;
	x = (x | x << 2) & 0x33333333;
	return (x | x << 1) & 0x55555555;
}

void rx_geo_tiles_free(struct rx_geo_tiles *t)
{
	free(t->loc_off);
	free(t->own);
	free(t->loc);
	free(t->ent_off);
	free(t->ent);
	free(t->adj_off);
	free(t->adj);
	free(t->by_colour);
	free(t->colour_off);
	memset(t, 0, sizeof(*t));
}

void rx_geo_morton(const struct rx_mesh *m, uint64_t *key)
{
	float lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
	int ax[2];

	rx_geo_plane_axes(m, &ax[0], &ax[1]);
	for (uint32_t v = 0; v < m->n_vertices; v++)
		for (int k = 0; k < 2; k++) {
			lo[k] = fminf(lo[k], m->xyz[3 * (size_t)v + ax[k]]);
			hi[k] = fmaxf(hi[k], m->xyz[3 * (size_t)v + ax[k]]);
		}
	for (uint32_t v = 0; v < m->n_vertices; v++) {
		uint32_t q[2];
		for (int k = 0; k < 2; k++) {
			double f = hi[k] > lo[k] ? (m->xyz[3 * (size_t)v + ax[k]] - lo[k]) /
			                                   ((double)hi[k] - lo[k])
			                         : 0;
			q[k] = (uint32_t)(f * 65535.0 + 0.5);
		}
		key[v] = (uint64_t)(spread(q[0]) | spread(q[1]) << 1) << 32 | v;
	}
	/* The keys are distinct (the vertex in the low half), so both
	 * sorts give the one order; the radix sort without its scratch is
	 * qsort's. */
	uint64_t *tk = rx_alloc_array((size_t)m->n_vertices + 1, sizeof(*tk));
	if (tk)
		rx_geo_radix(key, NULL, tk, NULL, m->n_vertices);
	else
		qsort(key, m->n_vertices, sizeof(*key), by_code);
	free(tk);
}

enum rx_status rx_geo_tiles_build(struct rx_ctx *ctx, const struct rx_mesh *m,
                                  const struct rx_geo_topo *t, uint32_t tile_size,
                                  struct rx_geo_tiles *out)
{
	uint32_t nv = m->n_vertices, ne = t->off[nv], nt = (nv + tile_size - 1) / tile_size;
	size_t cap_loc = (size_t)nv + 2 * (size_t)ne;
	uint64_t *key = rx_alloc_array((size_t)nv + 1, sizeof(*key));
	uint32_t *tile = rx_alloc_array((size_t)nv + 1, sizeof(*tile));
	uint32_t *slot = rx_alloc_array((size_t)nv + 1, sizeof(*slot));
	uint32_t *stamp = rx_alloc_array((size_t)nv + nt + 1, sizeof(*stamp));
	uint32_t *colour = rx_alloc_array((size_t)nt + 1, sizeof(*colour));
	uint8_t *used = rx_alloc_array((size_t)nt + 1, 1);
	struct rx_geo_tiles *o = out;
	enum rx_status st = RX_OK;

	memset(o, 0, sizeof(*o));
	o->n_tiles = nt;
	o->loc_off = rx_alloc_array((size_t)nt + 1, sizeof(uint32_t));
	o->own = rx_alloc_array((size_t)nt + 1, sizeof(uint32_t));
	o->loc = rx_alloc_array(cap_loc + 1, sizeof(uint32_t));
	o->ent_off = rx_alloc_array(cap_loc + 1, sizeof(uint32_t));
	o->ent = rx_alloc_array(12 * (size_t)ne + 1, sizeof(float));
	o->adj_off = rx_alloc_array((size_t)nt + 1, sizeof(uint32_t));
	o->adj = rx_alloc_array(cap_loc + 1, sizeof(uint32_t));
	o->by_colour = rx_alloc_array((size_t)nt + 1, sizeof(uint32_t));
	o->colour_off = rx_alloc_array((size_t)nt + 2, sizeof(uint32_t));
	if (!key || !tile || !slot || !stamp || !colour || !used || !o->loc_off || !o->own ||
	    !o->loc || !o->ent_off || !o->ent || !o->adj_off || !o->adj || !o->by_colour ||
	    !o->colour_off || cap_loc > UINT32_MAX) {
		st = rx_error(ctx, RX_ERR_NOMEM, "geodesic tiles: out of memory");
		rx_geo_tiles_free(o);
		goto done;
	}
	rx_geo_morton(m, key);
	for (uint32_t r = 0; r < nv; r++)
		tile[(uint32_t)key[r]] = r / tile_size;
	for (size_t i = 0; i < (size_t)nv + nt; i++)
		stamp[i] = UINT32_MAX;
	/* Per tile: own vertices, halo met in entry order, entries; the
	 * neighbouring tiles. slot[v] is valid while stamp[v] == this tile. */
	o->loc_off[0] = 0;
	o->adj_off[0] = 0;
	for (uint32_t k = 0; k < nt; k++) {
		uint32_t base = o->loc_off[k], r0 = k * tile_size;
		uint32_t n_own = nv - r0 < tile_size ? nv - r0 : tile_size, n_loc = n_own;
		uint32_t n_adj = o->adj_off[k];
		for (uint32_t i = 0; i < n_own; i++) {
			uint32_t v = (uint32_t)key[r0 + i];
			o->loc[base + i] = v;
			slot[v] = i;
			stamp[v] = k;
		}
		for (uint32_t i = 0; i < n_own; i++) {
			uint32_t v = o->loc[base + i];
			o->ent_off[base + i] = o->n_ent;
			for (uint32_t e = t->off[v]; e < t->off[v + 1]; e++) {
				float *x = o->ent + 12 * (size_t)o->n_ent++;
				uint32_t ab[2];
				for (int s = 0; s < 2; s++) {
					uint32_t w = t->opp[2 * e + s];
					if (stamp[w] != k) { /* a new halo vertex */
						stamp[w] = k;
						slot[w] = n_loc;
						o->loc[base + n_loc++] = w;
						if (stamp[nv + tile[w]] != k) {
							stamp[nv + tile[w]] = k;
							o->adj[n_adj++] = tile[w];
						}
					}
					ab[s] = slot[w];
				}
				memcpy(x, ab, sizeof(ab));
				rx_geo_corner(x + 2, m->xyz + 3 * (size_t)v,
				              m->xyz + 3 * (size_t)t->opp[2 * e],
				              m->xyz + 3 * (size_t)t->opp[2 * e + 1]);
			}
		}
		for (uint32_t i = n_own; i < n_loc; i++)
			o->ent_off[base + i] = o->n_ent;
		o->own[k] = n_own;
		o->loc_off[k + 1] = base + n_loc;
		o->adj_off[k + 1] = n_adj;
		if (n_loc > o->max_loc)
			o->max_loc = n_loc;
	}
	o->n_loc = o->loc_off[nt];
	o->ent_off[o->n_loc] = o->n_ent;
	/* Greedy colouring in tile order. */
	for (uint32_t k = 0; k < nt; k++) {
		uint32_t c = 0;
		for (uint32_t a = o->adj_off[k]; a < o->adj_off[k + 1]; a++)
			if (o->adj[a] < k)
				used[colour[o->adj[a]]] = 1;
		while (used[c])
			c++;
		colour[k] = c;
		if (c + 1 > o->n_colours)
			o->n_colours = c + 1;
		for (uint32_t a = o->adj_off[k]; a < o->adj_off[k + 1]; a++)
			if (o->adj[a] < k)
				used[colour[o->adj[a]]] = 0;
	}
	memset(o->colour_off, 0, ((size_t)o->n_colours + 1) * sizeof(uint32_t));
	for (uint32_t k = 0; k < nt; k++)
		o->colour_off[colour[k] + 1]++;
	for (uint32_t c = 0; c < o->n_colours; c++)
		o->colour_off[c + 1] += o->colour_off[c];
	memcpy(slot, o->colour_off, (size_t)o->n_colours * sizeof(uint32_t));
	for (uint32_t k = 0; k < nt; k++)
		o->by_colour[slot[colour[k]]++] = k;
done:
	free(key);
	free(tile);
	free(slot);
	free(stamp);
	free(colour);
	free(used);
	return st;
}
