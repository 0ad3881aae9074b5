/* Batched geodesic fields on OpenCL (kernels/geodesic.cl), every source of the
 * batch at once. Two solvers of the same fixed point:
 *  - tiles (GPUs, and "opencl-tiles" anywhere): block Gauss–Seidel over
 *    coloured tiles in local memory, a lane a work-item; the host enqueues
 *    ROUNDS rounds (one launch per colour each) between reads of their counts;
 *  - sweep (CPU devices): cpu-sweep's fast sweeping in one launch, a chunk of
 *    16 sources a work-item as float16. On PoCL the tiles redo much of their
 *    work (a whole tile per visit) where the sweep visits only the vertices a
 *    change reached, and 2 cores have no use for the tiles' parallelism. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/cl.h"
#include "geodesic/geodesic_impl.h"

/* Vertices a tile: an 8 × 8 patch of a depth mesh, whose values and halo
 * (about 100 slots × LW floats) fit a GPU work-group's local memory. */
#define TILE 64
/* Rounds enqueued between two reads of the counts: fewer host round trips
 * against at most ROUNDS − 1 rounds run after convergence (cheap: nothing is
 * dirty then, every work-group returns at once). */
#define ROUNDS 4

struct geo_cl {
	struct rx_cl *cl; /* the context's; borrowed */
	cl_kernel tile, sweep;
	cl_uint vw, lw; /* lanes a work-item, lanes a work-group */
	int tiles;      /* the tile solver (else the sweep) */
	cl_ulong local_mem;
};

enum {
	B_U,
	B_TILES,
	B_LOC_OFF,
	B_OWN,
	B_LOC,
	B_ENT_OFF,
	B_ENT,
	B_FIXED,
	B_DIRTY,
	B_ADJ_OFF,
	B_ADJ,
	B_COUNTS,
	B_N
};

static enum rx_status cl_init_as(struct rx_geodesic *g, int force_tiles)
{
	struct geo_cl *p = rx_alloc_array(1, sizeof(*p));
	cl_program prog;
	char opts[96];
	enum rx_status st;
	cl_int err;

	if (!p)
		return rx_error(g->ctx, RX_ERR_NOMEM, "geodesic opencl: out of memory");
	g->priv = p;
	if ((st = rx_cl_get(g->ctx, &p->cl)) != RX_OK)
		return st;
	/* Tiles (a GPU, or forced: then exactly as on a GPU, so PoCL tests the
	 * GPU's code): a lane a work-item, 32 of them reading consecutive
	 * floats. The sweep on a CPU device (PoCL): 16 lanes a work-item as
	 * float16, vector code. */
	p->tiles = force_tiles || rx_cl_info(p->cl)->is_gpu;
	p->vw = p->tiles ? 1 : 16;
	p->lw = p->tiles ? 32 : 16;
	err = clGetDeviceInfo(rx_cl_device(p->cl), CL_DEVICE_LOCAL_MEM_SIZE, sizeof(p->local_mem),
	                      &p->local_mem, NULL);
	if (err != CL_SUCCESS)
		return rx_cl_error(g->ctx, "clGetDeviceInfo(CL_DEVICE_LOCAL_MEM_SIZE)", err);
	snprintf(opts, sizeof(opts), "-cl-denorms-are-zero -DVW=%u -DLW=%u", p->vw, p->lw);
	if ((st = rx_cl_program(g->ctx, "geodesic", opts, &prog)) != RX_OK)
		return st;
	if ((st = rx_cl_kernel(g->ctx, prog, "geo_tile", &p->tile)) != RX_OK)
		return st;
	return rx_cl_kernel(g->ctx, prog, "geo_sweep", &p->sweep);
}

static enum rx_status cl_init(struct rx_geodesic *g)
{
	return cl_init_as(g, 0);
}

static enum rx_status cl_init_tiles(struct rx_geodesic *g)
{
	return cl_init_as(g, 1);
}

static void cl_fini(struct rx_geodesic *g)
{
	struct geo_cl *p = g->priv;

	if (!p)
		return;
	if (p->tile)
		clReleaseKernel(p->tile);
	if (p->sweep)
		clReleaseKernel(p->sweep);
	free(p);
	g->priv = NULL;
}

static enum rx_status set_arg(struct rx_ctx *ctx, cl_kernel k, cl_uint i, size_t size,
                              const void *v)
{
	cl_int err = clSetKernelArg(k, i, size, v);
	char call[48];

	if (err == CL_SUCCESS)
		return RX_OK;
	snprintf(call, sizeof(call), "clSetKernelArg(%u)", i);
	return rx_cl_error(ctx, call, err);
}

/* The start, as the CPU's: u at +inf but for each source's ball at
 * straight-line distances, fixed (its lane's bit in fixed); rows renumbered
 * by rank when not NULL. */
static enum rx_status start(struct rx_geodesic *g, const struct rx_mesh *m,
                            const struct rx_geo_topo *t, const uint32_t *sources, size_t n,
                            size_t n_pad, cl_uint lw, const uint32_t *rank, float *u,
                            cl_uint *fixed)
{
	size_t n_chunks = n_pad / lw;
	struct rx_geo_fmm *f = NULL;
	enum rx_status st;

	for (size_t i = 0; i < (size_t)m->n_vertices * n_pad; i++)
		u[i] = INFINITY;
	memset(fixed, 0, (size_t)m->n_vertices * n_chunks * sizeof(*fixed));
	if ((st = rx_geo_fmm_create(g->ctx, m->n_vertices, &f)) != RX_OK)
		return st;
	for (size_t j = 0; j < n; j++) {
		uint32_t nb = rx_geo_ball(f, t, sources[j], RX_GEODESIC_INIT_RINGS);
		const uint32_t *ball = rx_geo_ball_list(f);
		const float *s = m->xyz + 3 * (size_t)sources[j];
		for (uint32_t i = 0; i < nb; i++) {
			const float *q = m->xyz + 3 * (size_t)ball[i];
			double dx = (double)q[0] - s[0], dy = (double)q[1] - s[1],
			       dz = (double)q[2] - s[2];
			size_t r = rank ? rank[ball[i]] : ball[i];
			u[r * n_pad + j] = (float)sqrt(dx * dx + dy * dy + dz * dz);
			fixed[r * n_chunks + j / lw] |= 1u << (j % lw);
		}
	}
	rx_geo_fmm_destroy(f);
	return RX_OK;
}

/* Rounds until one changes nothing, ROUNDS between reads of the counts. */
static enum rx_status rounds(struct rx_geodesic *g, struct geo_cl *p, const struct rx_geo_tiles *tl,
                             cl_mem *b, cl_uint n_chunks, size_t max_iter)
{
	static const cl_uint zero[ROUNDS] = {0};
	cl_command_queue q = rx_cl_queue(p->cl);
	size_t local[2] = {p->lw / p->vw, 1};
	cl_uint counts[ROUNDS];
	cl_int err;
	enum rx_status st;

	for (;;) {
		size_t batch = max_iter - (size_t)g->iterations < ROUNDS
		                       ? max_iter - (size_t)g->iterations
		                       : ROUNDS;
		if (batch == 0)
			return rx_error(g->ctx, RX_ERR_NOT_CONVERGED,
			                "geodesic opencl: %d sweeps (rounds over the tiles) and "
			                "tiles still changing (tolerance %g)",
			                g->iterations, g->rel_tol);
		err = clEnqueueWriteBuffer(q, b[B_COUNTS], CL_FALSE, 0, sizeof(zero), zero, 0, NULL,
		                           NULL);
		if (err != CL_SUCCESS)
			return rx_cl_error(g->ctx, "clEnqueueWriteBuffer(counts)", err);
		for (cl_uint r = 0; r < batch; r++)
			for (uint32_t c = 0; c < tl->n_colours; c++) {
				cl_uint tile0 = tl->colour_off[c];
				size_t global[2] = {(size_t)n_chunks * local[0],
				                    tl->colour_off[c + 1] - tile0};
				if ((st = set_arg(g->ctx, p->tile, 2, sizeof(cl_uint), &tile0)) ||
				    (st = set_arg(g->ctx, p->tile, 13, sizeof(cl_uint), &r)))
					return st;
				err = clEnqueueNDRangeKernel(q, p->tile, 2, NULL, global, local, 0,
				                             NULL, NULL);
				if (err != CL_SUCCESS)
					return rx_cl_error(g->ctx,
					                   "clEnqueueNDRangeKernel(geo_tile)", err);
			}
		err = clEnqueueReadBuffer(q, b[B_COUNTS], CL_TRUE, 0, batch * sizeof(cl_uint),
		                          counts, 0, NULL, NULL);
		if (err != CL_SUCCESS)
			return rx_cl_error(g->ctx, "clEnqueueReadBuffer(counts)", err);
		for (size_t r = 0; r < batch; r++) {
			g->iterations++;
			if (counts[r] == 0)
				return RX_OK;
		}
	}
}

/* The end of a solve: on an error, commands may still be reading host
 * memory, so the queue drains before the caller frees it; then the
 * buffers (NULL entries skipped) go. */
static void drain_release(cl_command_queue q, enum rx_status st, cl_mem *b, int n)
{
	if (st != RX_OK)
		clFinish(q);
	for (int k = 0; k < n; k++)
		if (b[k])
			clReleaseMemObject(b[k]);
}
/* Tiles the mesh, uploads it with the start, runs the rounds, reads the
 * table back. */
static enum rx_status tiles_fields(struct rx_geodesic *g, const struct rx_mesh *m,
                                   const struct rx_geo_topo *t, const uint32_t *sources, size_t n,
                                   float *dist)
{
	struct geo_cl *p = g->priv;
	cl_context c = rx_cl_context(p->cl);
	cl_command_queue q = rx_cl_queue(p->cl);
	size_t n_pad = (n + p->lw - 1) / p->lw * p->lw, nv = m->n_vertices;
	cl_uint n_chunks = (cl_uint)(n_pad / p->lw), n_pad_u = (cl_uint)n_pad;
	size_t max_iter = g->max_iter ? (size_t)g->max_iter : 4 * nv + 64;
	size_t local_bytes;
	struct rx_geo_tiles tl;
	float *u = NULL;
	cl_uint *fixed = NULL, *dirty = NULL;
	cl_mem b[B_N] = {0};
	cl_float tol = (cl_float)g->rel_tol;
	enum rx_status st;
	cl_int err = CL_SUCCESS;

	if (nv * n_pad >= UINT32_MAX)
		return rx_error(g->ctx, RX_ERR_LIMIT,
		                "geodesic opencl: %zu vertices × %zu sources: at most 2^32 values",
		                nv, n);
	if ((st = rx_geo_tiles_build(g->ctx, m, t, TILE, &tl)) != RX_OK)
		return st;
	local_bytes = (size_t)tl.max_loc * p->lw * sizeof(float);
	if (local_bytes + 64 > p->local_mem) {
		st = rx_error(g->ctx, RX_ERR_LIMIT,
		              "geodesic opencl: a tile with %u vertices and halo needs %zu bytes "
		              "of local memory, the device has %llu",
		              tl.max_loc, local_bytes, (unsigned long long)p->local_mem);
		goto done;
	}
	u = rx_alloc_array(nv * n_pad + 1, sizeof(*u));
	fixed = rx_alloc_array(nv * n_chunks + 1, sizeof(*fixed));
	dirty = rx_alloc_array((size_t)tl.n_tiles * n_chunks + 1, sizeof(*dirty));
	if (!u || !fixed || !dirty) {
		st = rx_error(g->ctx, RX_ERR_NOMEM, "geodesic opencl: out of memory");
		goto done;
	}
	if ((st = start(g, m, t, sources, n, n_pad, p->lw, NULL, u, fixed)) != RX_OK)
		goto done;
	for (size_t i = 0; i < (size_t)tl.n_tiles * n_chunks; i++)
		dirty[i] = 1;
	{
		const void *host[B_N] = {u,      tl.by_colour, tl.loc_off, tl.own,
		                         tl.loc, tl.ent_off,   tl.ent,     fixed,
		                         dirty,  tl.adj_off,   tl.adj,     NULL};
		size_t sizes[B_N] = {4 * nv * n_pad,
		                     4 * (size_t)tl.n_tiles,
		                     4 * ((size_t)tl.n_tiles + 1),
		                     4 * (size_t)tl.n_tiles,
		                     4 * (size_t)tl.n_loc,
		                     4 * ((size_t)tl.n_loc + 1),
		                     48 * (size_t)tl.n_ent,
		                     4 * nv * n_chunks,
		                     4 * (size_t)tl.n_tiles * n_chunks,
		                     4 * ((size_t)tl.n_tiles + 1),
		                     4 * (size_t)tl.adj_off[tl.n_tiles],
		                     4 * ROUNDS};
		/* argument index of each buffer */
		static const cl_uint arg[B_N] = {0, 1, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
		for (int k = 0; k < B_N && err == CL_SUCCESS; k++) {
			size_t sz = sizes[k] ? sizes[k] : 4;
			b[k] = clCreateBuffer(
			        c,
			        CL_MEM_READ_WRITE |
			                (host[k] && sizes[k] ? CL_MEM_COPY_HOST_PTR : 0),
			        sz, host[k] && sizes[k] ? (void *)host[k] : NULL, &err);
		}
		if (err != CL_SUCCESS) {
			st = rx_cl_error(g->ctx, "clCreateBuffer", err);
			goto done;
		}
		for (int k = 0; k < B_N; k++)
			if ((st = set_arg(g->ctx, p->tile, arg[k], sizeof(cl_mem), &b[k])) != RX_OK)
				goto done;
	}
	if ((st = set_arg(g->ctx, p->tile, 14, sizeof(cl_uint), &n_pad_u)) ||
	    (st = set_arg(g->ctx, p->tile, 15, sizeof(cl_uint), &n_chunks)) ||
	    (st = set_arg(g->ctx, p->tile, 16, sizeof(cl_float), &tol)) ||
	    (st = set_arg(g->ctx, p->tile, 17, local_bytes, NULL)))
		goto done;
	if ((st = rounds(g, p, &tl, b, n_chunks, max_iter)) != RX_OK)
		goto done;
	err = clEnqueueReadBuffer(q, b[B_U], CL_TRUE, 0, 4 * nv * n_pad, u, 0, NULL, NULL);
	if (err != CL_SUCCESS) {
		st = rx_cl_error(g->ctx, "clEnqueueReadBuffer(fields)", err);
		goto done;
	}
	for (size_t v = 0; v < nv; v++)
		memcpy(dist + v * n, u + v * n_pad, n * sizeof(float));
done:
	drain_release(q, st, b, B_N);
	free(u);
	free(fixed);
	free(dirty);
	rx_geo_tiles_free(&tl);
	return st;
}

/* The sweep: the orders and the start uploaded, one launch, the sweeps each
 * chunk needed and the table read back. */
static enum rx_status sweep_fields(struct rx_geodesic *g, const struct rx_mesh *m,
                                   const struct rx_geo_topo *t, const uint32_t *sources, size_t n,
                                   float *dist)
{
	enum { S_U, S_V0, S_O0, S_E0, S_V1, S_O1, S_E1, S_FIXED, S_DIRTY, S_SWEEPS, S_N };
	struct geo_cl *p = g->priv;
	cl_context c = rx_cl_context(p->cl);
	cl_command_queue q = rx_cl_queue(p->cl);
	size_t n_pad = (n + p->vw - 1) / p->vw * p->vw, nv = m->n_vertices;
	cl_uint n_chunks = (cl_uint)(n_pad / p->vw), n_pad_u = (cl_uint)n_pad, nv_u = (cl_uint)nv;
	cl_uint max_iter = g->max_iter ? (cl_uint)g->max_iter : 4 * nv_u + 64;
	size_t ne = 0, global = n_chunks, one_item = 1;
	struct rx_geo_sweep s = {0};
	float *u = NULL;
	cl_uint *fixed = NULL;
	cl_int *sweeps = NULL;
	cl_mem b[S_N] = {0};
	cl_float tol = (cl_float)g->rel_tol;
	enum rx_status st;
	cl_int err = CL_SUCCESS;

	if (nv * n_pad >= UINT32_MAX)
		return rx_error(g->ctx, RX_ERR_LIMIT,
		                "geodesic opencl: %zu vertices × %zu sources: at most 2^32 values",
		                nv, n);
	if ((st = rx_geo_sweep_build(g->ctx, m, t, &s)) != RX_OK)
		return st;
	ne = s.ord[0].off[nv];
	u = rx_alloc_array(nv * n_pad + 1, sizeof(*u));
	fixed = rx_alloc_array(nv * n_chunks + 1, sizeof(*fixed));
	sweeps = rx_alloc_array(n_chunks, sizeof(*sweeps));
	if (!u || !fixed || !sweeps) {
		st = rx_error(g->ctx, RX_ERR_NOMEM, "geodesic opencl: out of memory");
		goto done;
	}
	if ((st = start(g, m, t, sources, n, n_pad, p->vw, s.rank, u, fixed)) != RX_OK)
		goto done;
	{
		const void *host[S_N] = {u,
		                         s.ord[0].vert,
		                         s.ord[0].off,
		                         s.ord[0].ent,
		                         s.ord[1].vert,
		                         s.ord[1].off,
		                         s.ord[1].ent,
		                         fixed,
		                         NULL,
		                         NULL};
		size_t sizes[S_N] = {4 * nv * n_pad, 4 * nv,
		                     4 * (nv + 1),   48 * ne + 48,
		                     4 * nv,         4 * (nv + 1),
		                     48 * ne + 48,   4 * nv * n_chunks,
		                     nv * n_chunks,  4 * (size_t)n_chunks};
		for (int k = 0; k < S_N && err == CL_SUCCESS; k++)
			b[k] = clCreateBuffer(
			        c, CL_MEM_READ_WRITE | (host[k] ? CL_MEM_COPY_HOST_PTR : 0),
			        sizes[k], (void *)host[k], &err);
		if (err == CL_SUCCESS) {
			static const cl_uchar one = 1;
			err = clEnqueueFillBuffer(q, b[S_DIRTY], &one, 1, 0, sizes[S_DIRTY], 0,
			                          NULL, NULL);
		}
		if (err != CL_SUCCESS) {
			st = rx_cl_error(g->ctx, "geodesic opencl: buffers", err);
			goto done;
		}
		for (int k = 0; k < S_N; k++)
			if ((st = set_arg(g->ctx, p->sweep, k <= S_DIRTY ? (cl_uint)k : 14,
			                  sizeof(cl_mem), &b[k])) != RX_OK)
				goto done;
	}
	if ((st = set_arg(g->ctx, p->sweep, 9, sizeof(cl_uint), &nv_u)) ||
	    (st = set_arg(g->ctx, p->sweep, 10, sizeof(cl_uint), &n_pad_u)) ||
	    (st = set_arg(g->ctx, p->sweep, 11, sizeof(cl_uint), &n_chunks)) ||
	    (st = set_arg(g->ctx, p->sweep, 12, sizeof(cl_float), &tol)) ||
	    (st = set_arg(g->ctx, p->sweep, 13, sizeof(cl_uint), &max_iter)))
		goto done;
	/* One chunk a work-group: with the runtime's choice (PoCL: all 8 chunks
	 * of 120 sources in one group) the chunks ran on one CPU thread. */
	err = clEnqueueNDRangeKernel(q, p->sweep, 1, NULL, &global, &one_item, 0, NULL, NULL);
	if (err == CL_SUCCESS)
		err = clEnqueueReadBuffer(q, b[S_SWEEPS], CL_TRUE, 0, 4 * (size_t)n_chunks, sweeps,
		                          0, NULL, NULL);
	if (err != CL_SUCCESS) {
		st = rx_cl_error(g->ctx, "geodesic opencl: geo_sweep", err);
		goto done;
	}
	for (cl_uint k = 0; k < n_chunks; k++) {
		if (sweeps[k] < 0) {
			st = rx_error(g->ctx, RX_ERR_NOT_CONVERGED,
			              "geodesic opencl: %u sweeps and sources %u.. still changing "
			              "(tolerance %g)",
			              max_iter, k * p->vw, g->rel_tol);
			goto done;
		}
		if (sweeps[k] > g->iterations)
			g->iterations = sweeps[k];
	}
	err = clEnqueueReadBuffer(q, b[S_U], CL_TRUE, 0, 4 * nv * n_pad, u, 0, NULL, NULL);
	if (err != CL_SUCCESS) {
		st = rx_cl_error(g->ctx, "clEnqueueReadBuffer(fields)", err);
		goto done;
	}
	for (size_t k = 0; k < nv; k++)
		memcpy(dist + (size_t)s.orig[k] * n, u + k * n_pad, n * sizeof(float));
done:
	drain_release(q, st, b, S_N);
	free(u);
	free(fixed);
	free(sweeps);
	rx_geo_sweep_free(&s);
	return st;
}

static enum rx_status cl_fields(struct rx_geodesic *g, const struct rx_mesh *m,
                                const struct rx_geo_topo *t, const uint32_t *sources, size_t n,
                                float *dist)
{
	struct geo_cl *p = g->priv;
	return p->tiles ? tiles_fields(g, m, t, sources, n, dist)
	                : sweep_fields(g, m, t, sources, n, dist);
}

const struct rx_geodesic_ops rx_geodesic_cl_ops = {"opencl", cl_init, cl_fields, cl_fini};
const struct rx_geodesic_ops rx_geodesic_cl_tiles_ops = {"opencl-tiles", cl_init_tiles, cl_fields,
                                                         cl_fini};
