/*
 * Batched geodesic fields (host/geodesic/geodesic_cl.c): block Gauss–Seidel
 * of the fast-marching triangle update for n sources at once.
 *
 * The vertices are cut into tiles (about 64 vertices, consecutive in a Morton
 * order, so compact patches), and the tiles are coloured so that no two tiles
 * of one colour touch. One launch of geo_tile relaxes every tile of one colour
 * that is marked dirty: a work-group takes one tile and one chunk of LW
 * sources, copies the tile's values and those of its halo (the neighbours in
 * other tiles) into local memory, runs Gauss–Seidel passes over the tile
 * (forward, backward, ...) until no value drops by more than rel_tol times
 * itself or PASSES passes are done, writes the tile back, and marks its
 * neighbour tiles (and itself, when it stopped short) dirty for that chunk.
 * Tiles of one colour share no vertex and read no value another one writes,
 * so the result does not depend on scheduling: two runs give the same bits.
 * A round is one launch per colour; the host enqueues several rounds and then
 * reads their counts of changed tiles, the fields are done after a round that
 * changed nothing.
 *
 * Lanes: a work-item holds VW consecutive sources (VW = 16 on a CPU device,
 * where PoCL turns float16 into AVX-512 or AVX2 code; VW = 1 on a GPU, where
 * the LW = 32 work-items of a group read consecutive floats: coalesced). The
 * fields are u[v · n_pad + j], n_pad a multiple of LW.
 *
 * Buffers:
 *	u        n_vertices · n_pad floats, read and written in place
 *	tiles    tile ids, grouped by colour; this launch takes
 *	         tiles[tile0 .. tile0 + get_num_groups(1))
 *	loc_off  per tile, its slice of loc: the tile's own vertices first
 *	         (own[t] of them), then its halo
 *	loc      global vertex ids
 *	ent_off  per slot of loc, its slice of ent (halo slots: empty)
 *	ent      12 words an entry, one triangle corner of an own vertex: the
 *	         local indices (slots within the tile's slice) of the other two
 *	         corners as uints, then l1, l2, g11, g12, g22, det, p, q, qa,
 *	         inv_qa (rx_geo_update's quadratic times det; inv_qa NaN for a
 *	         degenerate triangle: edge updates only)
 *	fixed    per (vertex, chunk) a bit per lane: the start balls, kept
 *	dirty    per (tile, chunk): 1 when the tile needs a visit
 *	adj_off, adj   the tiles next to each tile
 *	counts   per round of a batch: tiles that changed (atomic)
 *	lu       local: (slots of the largest tile) × LW floats
 * NDRange: (n_chunks · LW / VW, tiles of this colour), local (LW / VW, 1).
 */
#ifndef VW
#define VW 16
#endif
#ifndef LW
#define LW 16
#endif
#define PASSES 2

#if VW == 1
typedef float vf;
typedef int vi;
#define VLOAD(p)     (*(p))
#define VSTORE(x, p) (*(p) = (x))
#define LANE_BITS    1
#define ANY(c)       (c)
#else
#define VF_(w)       float##w
#define VI_(w)       int##w
#define VL_(w)       vload##w
#define VS_(w)       vstore##w
#define VF(w)        VF_(w)
#define VI(w)        VI_(w)
#define VLD(w)       VL_(w)
#define VST(w)       VS_(w)
typedef VF(VW) vf;
typedef VI(VW) vi;
#define VLOAD(p)     VLD(VW)(0, (p))
#define VSTORE(x, p) VST(VW)((x), 0, (p))
#if VW == 16
#define LANE_BITS                                                                                  \
	(int16)(1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096, 8192, 16384, 32768)
#elif VW == 8
#define LANE_BITS (int8)(1, 2, 4, 8, 16, 32, 64, 128)
#else
#error "VW: 1, 8 or 16"
#endif
#define ANY(c) any(c)
#endif

/* rx_geo_update (host/geodesic/geodesic_fmm.c) in float over VW lanes; an
 * infinite value or a degenerate triangle makes NaNs that fail every test,
 * leaving the edge update. */
vf geo_tri(vf a, vf b, __global const float *x)
{
	float l1 = x[2], l2 = x[3], g11 = x[4], g12 = x[5], g22 = x[6], det = x[7];
	float p = x[8], q = x[9], qa = x[10], inv_qa = x[11];
	vf edge = fmin(a + l1, b + l2), m = fmin(a, b);
	vf w1 = a - m, w2 = b - m;
	vf bb = p * w1 + q * w2;
	vf cc = g22 * w1 * w1 - 2.0f * g12 * w1 * w2 + g11 * w2 * w2 - det;
	vf disc = bb * bb - qa * cc;
	vf u = (bb + sqrt(fmax(disc, 0.0f))) * inv_qa;
	vf v1 = w1 - u, v2 = w2 - u, tri = m + u;
	vi ok = isgreaterequal(disc, 0.0f) & islessequal(g22 * v1 - g12 * v2, 0.0f) &
	        islessequal(g11 * v2 - g12 * v1, 0.0f) & isless(tri, edge);
	return select(edge, tri, ok);
}

__kernel void geo_tile(__global float *u, __global const uint *tiles, uint tile0,
                       __global const uint *loc_off, __global const uint *own,
                       __global const uint *loc, __global const uint *ent_off,
                       __global const float *ent, __global const uint *fixed, __global uint *dirty,
                       __global const uint *adj_off, __global const uint *adj,
                       __global uint *counts, uint round, uint n_pad, uint n_chunks, float rel_tol,
                       __local float *lu)
{
	uint t = tiles[tile0 + get_group_id(1)], c = get_group_id(0), lid = get_local_id(0);
	uint j0 = c * LW + lid * VW, base = loc_off[t], n_loc = loc_off[t + 1] - base,
	     n_own = own[t];
	vi bits = LANE_BITS << (int)(lid * VW);
	__local uint any_change;
	uint changed = 0, pass;

	if (!dirty[t * n_chunks + c])
		return;
	if (lid == 0) {
		any_change = 0;
		dirty[t * n_chunks + c] = 0;
	}
	barrier(CLK_LOCAL_MEM_FENCE);
	for (uint k = 0; k < n_loc; k++)
		VSTORE(VLOAD(u + (size_t)loc[base + k] * n_pad + j0), lu + k * LW + lid * VW);
	for (pass = 0; pass < PASSES; pass++) {
		uint moved = 0;
		for (uint i0 = 0; i0 < n_own; i0++) {
			uint i = pass & 1 ? n_own - 1 - i0 : i0, v = loc[base + i];
			__local float *ui = lu + i * LW + lid * VW;
			vf old = VLOAD(ui), best = old;
			for (uint e = ent_off[base + i]; e < ent_off[base + i + 1]; e++) {
				__global const float *x = ent + 12 * (size_t)e;
				uint a = as_uint(x[0]), b = as_uint(x[1]);
				best = fmin(best, geo_tri(VLOAD(lu + a * LW + lid * VW),
				                          VLOAD(lu + b * LW + lid * VW), x));
			}
			best = select(best, old, ((vi)(int)fixed[v * n_chunks + c] & bits) != 0);
			VSTORE(best, ui);
			moved |= ANY(isless(best, old - rel_tol * best)) ? 1u : 0u;
		}
		/* The passes stop together: the work-group's lanes vote. */
		if (moved)
			any_change = pass + 1;
		barrier(CLK_LOCAL_MEM_FENCE);
		moved = any_change == pass + 1;
		barrier(CLK_LOCAL_MEM_FENCE);
		if (!moved)
			break;
		changed = 1;
	}
	if (!changed)
		return;
	for (uint k = 0; k < n_own; k++)
		VSTORE(VLOAD(lu + k * LW + lid * VW), u + (size_t)loc[base + k] * n_pad + j0);
	if (lid != 0)
		return;
	atomic_inc(&counts[round]);
	if (pass == PASSES)
		dirty[t * n_chunks + c] = 1;
	for (uint k = adj_off[t]; k < adj_off[t + 1]; k++)
		dirty[adj[k] * n_chunks + c] = 1;
}

/*
 * The CPU devices' solver (PoCL): cpu-sweep's algorithm (geodesic_sweep.c) in
 * one launch, no host round trip. A work-item takes one chunk of VW sources
 * and sweeps all vertices in four alternating orders (order 0 and 1, forward
 * then backward) while any value drops by more than rel_tol times itself,
 * visiting only vertices a neighbour's change marked dirty. Chunks are
 * independent, so the result does not depend on scheduling.
 *
 *	u        n_vertices · n_pad floats, rows in the internal vertex order
 *	vert*, off*, ent*   the two orders: vertex ids, entry slices, entries
 *	         (12 words as geo_tile's, a and b internal vertex ids)
 *	fixed    per (vertex, chunk) a bit per lane: the start balls
 *	dirty    per chunk n_vertices bytes, all 1 at the start
 *	sweeps   per chunk: sweeps needed, or −1 when max_sweeps did not do
 * NDRange: (n_chunks), any local size.
 */
__kernel void geo_sweep(__global float *u, __global const uint *vert0, __global const uint *off0,
                        __global const float *ent0, __global const uint *vert1,
                        __global const uint *off1, __global const float *ent1,
                        __global const uint *fixed, __global uchar *dirty, uint nv, uint n_pad,
                        uint n_chunks, float rel_tol, uint max_sweeps, __global int *sweeps)
{
	uint c = get_global_id(0), changed = 1, done = 0;
	__global uchar *d = dirty + (size_t)c * nv;
	vi bits = LANE_BITS;

	if (c >= n_chunks)
		return;
	while (changed) {
		uint back = done >> 1 & 1;
		__global const uint *vert = done & 1 ? vert1 : vert0, *off = done & 1 ? off1 : off0;
		__global const float *ent = done & 1 ? ent1 : ent0;
		if (done == max_sweeps) {
			sweeps[c] = -1;
			return;
		}
		changed = 0;
		for (uint i0 = 0; i0 < nv; i0++) {
			uint i = back ? nv - 1 - i0 : i0, k = vert[i];
			__global float *uk = u + (size_t)k * n_pad + c * VW;
			vf old, best;
			if (!d[k])
				continue;
			d[k] = 0;
			best = old = VLOAD(uk);
			for (uint e = off[i]; e < off[i + 1]; e++) {
				__global const float *x = ent + 12 * (size_t)e;
				best = fmin(
				        best,
				        geo_tri(VLOAD(u + (size_t)as_uint(x[0]) * n_pad + c * VW),
				                VLOAD(u + (size_t)as_uint(x[1]) * n_pad + c * VW),
				                x));
			}
			best = select(best, old, ((vi)(int)fixed[k * n_chunks + c] & bits) != 0);
			VSTORE(best, uk);
			if (ANY(isless(best, old - rel_tol * best))) {
				changed++;
				for (uint e = off[i]; e < off[i + 1]; e++) {
					d[as_uint(ent[12 * (size_t)e])] = 1;
					d[as_uint(ent[12 * (size_t)e + 1])] = 1;
				}
			}
		}
		done++;
	}
	sweeps[c] = (int)done;
}
