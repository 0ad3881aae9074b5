/*
 * Batched geodesic fields (host/geodesic/geodesic_cl.c): an active-list
 * Jacobi relaxation of the fast-marching triangle update, for n sources at
 * once. An item is one (vertex v, source j) pair, index vj = v · n + j, the
 * layout of the output table.
 *
 * Buffers (mirroring struct rx_geo_topo and struct rx_mesh):
 *	xyz      3 floats a vertex                     (mesh.xyz)
 *	off      n_vertices + 1 uints                  (topo.off)
 *	opp      2 uints a corner: the other two vertices of a triangle (topo.opp)
 *	u        n_vertices · n floats, the fields; read by geo_update, written
 *	         by geo_commit (so an update never sees a value of its own sweep)
 *	u_new    n_vertices · n floats, geo_update's results
 *	flag     n_vertices · n uints: 1 while vj is on the next active list,
 *	         2 for the fixed start ball (never activated), else 0
 *	active   list of vj to update this sweep; n_active entries
 *	changed  list of vj whose value dropped by more than rel_tol (geo_update
 *	         appends, count in counts[0])
 *	next     the next sweep's active list (geo_commit appends the neighbours
 *	         of changed items; counts[1])
 *	wait     items beyond the band (geo_update appends; counts[2]); the host
 *	         appends them to the next list when the band moves
 *	counts   3 uints; the host zeroes [0] and [1] before each sweep, [2]
 *	         after moving the waiting items
 *	band     only values up to band are taken; an item whose new value lies
 *	         beyond it goes to the wait list (counts[2]) until the host
 *	         raises band, by a mean edge length, once a sweep changes nothing
 *	         inside it. Without the band every vertex took a first,
 *	         hop-count-shaped value and kept improving (46 changes a vertex
 *	         on a 631K torus); with it the relaxation moves in distance
 *	         order like bucketed fast marching (about 1.5 changes a vertex),
 *	         while all items of a sweep still run in parallel.
 *	n        sources in the batch (uint); n_active (uint): active's length
 *	rel_tol  float: a value counts as changed when it drops by more than
 *	         rel_tol times itself
 * NDRange: 1D, global >= the list length (geo_commit: >= counts[0]), any
 * local size (the host uses 64).
 *
 * The lists' order depends on scheduling, their contents do not: an update
 * reads only u, which changes between kernels, so the fields are the same
 * bits on every run.
 */

/* rx_geo_update (host/geodesic/geodesic_fmm.c) in float. */
float geo_tri(float3 C, float3 A, float3 B, float ua, float ub)
{
	float3 e1 = A - C, e2 = B - C;
	float edge = fmin(ua + length(e1), ub + length(e2));
	float g11 = dot(e1, e1), g12 = dot(e1, e2), g22 = dot(e2, e2);
	float det = g11 * g22 - g12 * g12;
	float m, w1, w2, a, b, c, disc, u;

	if (isinf(ua) || isinf(ub) || !(det > 1e-6f * g11 * g22))
		return edge;
	m = fmin(ua, ub);
	w1 = ua - m;
	w2 = ub - m;
	a = (g11 + g22 - 2.0f * g12) / det;
	b = ((g22 - g12) * w1 + (g11 - g12) * w2) / det;
	c = (g22 * w1 * w1 - 2.0f * g12 * w1 * w2 + g11 * w2 * w2) / det - 1.0f;
	disc = b * b - a * c;
	if (!(a > 0.0f) || disc < 0.0f)
		return edge;
	u = (b + sqrt(disc)) / a;
	w1 -= u;
	w2 -= u;
	if (-(g22 * w1 - g12 * w2) < 0.0f || -(g11 * w2 - g12 * w1) < 0.0f)
		return edge;
	return fmin(edge, m + u);
}

float3 geo_vertex(__global const float *xyz, uint v)
{
	return (float3)(xyz[3 * v], xyz[3 * v + 1], xyz[3 * v + 2]);
}

__kernel void geo_update(__global const float *xyz, __global const uint *off,
                         __global const uint *opp, __global const float *u, __global float *u_new,
                         __global uint *flag, __global const uint *active, uint n_active,
                         __global uint *changed, __global uint *counts, uint n, float rel_tol,
                         float band, __global uint *wait)
{
	uint i = get_global_id(0), vj, v, j;
	float old, best;
	float3 C;

	if (i >= n_active)
		return;
	vj = active[i];
	flag[vj] = 0;
	v = vj / n;
	j = vj - v * n;
	old = u[vj];
	best = old;
	C = geo_vertex(xyz, v);
	for (uint e = off[v]; e < off[v + 1]; e++) {
		uint a = opp[2 * e], b = opp[2 * e + 1];
		float ua = u[a * n + j], ub = u[b * n + j];
		if (isinf(ua) && isinf(ub))
			continue;
		best = fmin(best, geo_tri(C, geo_vertex(xyz, a), geo_vertex(xyz, b), ua, ub));
	}
	if (!(best < old - rel_tol * best))
		return;
	if (best > band) { /* ahead of the band: waits, unchanged, still flagged */
		flag[vj] = 1;
		wait[atomic_inc(&counts[2])] = vj;
		return;
	}
	u_new[vj] = best;
	changed[atomic_inc(&counts[0])] = vj;
}

__kernel void geo_commit(__global const uint *off, __global const uint *opp, __global float *u,
                         __global const float *u_new, __global uint *flag,
                         __global const uint *changed, __global uint *counts, __global uint *next,
                         uint n)
{
	uint i = get_global_id(0), vj, v, j;

	if (i >= counts[0])
		return;
	vj = changed[i];
	v = vj / n;
	j = vj - v * n;
	u[vj] = u_new[vj];
	for (uint e = off[v]; e < off[v + 1]; e++)
		for (uint k = 0; k < 2; k++) {
			uint w = opp[2 * e + k] * n + j;
			if (atomic_cmpxchg(&flag[w], 0u, 1u) == 0u)
				next[atomic_inc(&counts[1])] = w;
		}
}
