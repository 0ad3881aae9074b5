/* Batched geodesic fields on OpenCL (kernels/geodesic.cl): every source of
 * the batch relaxes at once over an active list of (vertex, source) items;
 * the host only reads the next list's length between sweeps. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/cl.h"
#include "geodesic/geodesic_impl.h"

struct geo_cl {
	struct rx_cl *cl; /* the context's; borrowed */
	cl_kernel update, commit;
};

enum {
	B_XYZ,
	B_OFF,
	B_OPP,
	B_U,
	B_UNEW,
	B_FLAG,
	B_LIST0,
	B_LIST1,
	B_CHANGED,
	B_WAIT,
	B_COUNTS,
	B_N
};

static enum rx_status cl_init(struct rx_geodesic *g)
{
	struct geo_cl *p = rx_alloc_array(1, sizeof(*p));
	cl_program prog;
	enum rx_status st;

	if (!p)
		return rx_error(g->ctx, RX_ERR_NOMEM, "geodesic opencl: out of memory");
	g->priv = p;
	if ((st = rx_cl_get(g->ctx, &p->cl)) != RX_OK ||
	    (st = rx_cl_program(g->ctx, "geodesic", "-cl-denorms-are-zero", &prog)) != RX_OK ||
	    (st = rx_cl_kernel(g->ctx, prog, "geo_update", &p->update)) != RX_OK)
		return st;
	return rx_cl_kernel(g->ctx, prog, "geo_commit", &p->commit);
}

static void cl_fini(struct rx_geodesic *g)
{
	struct geo_cl *p = g->priv;

	if (!p)
		return;
	if (p->update)
		clReleaseKernel(p->update);
	if (p->commit)
		clReleaseKernel(p->commit);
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

/* One fixed work-group size: PoCL compiles a work-group function per local
 * size, and letting it pick one per list length recompiled every sweep. */
static const size_t local_size = 64;

static size_t round_up(size_t x)
{
	return (x + local_size - 1) / local_size * local_size;
}

/* Sweeps until no item is active or waiting, or the cap is hit. counts[0]:
 * changed this sweep, [1]: next list, [2]: waiting (kept across sweeps until
 * the band moves, then appended to the next list). */
/* The commit kernel's buffers (arguments 0-6) and its vertex count (8);
 * argument 7, the list it reads, changes per launch. */
static enum rx_status bind_commit(struct rx_ctx *ctx, cl_kernel k, const cl_mem *b,
                                  const cl_uint *n)
{
	static const int buf[7] = {B_OFF, B_OPP, B_U, B_UNEW, B_FLAG, B_CHANGED, B_COUNTS};
	enum rx_status st;

	for (cl_uint i = 0; i < 7; i++)
		if ((st = set_arg(ctx, k, i, sizeof(cl_mem), &b[buf[i]])) != RX_OK)
			return st;
	return set_arg(ctx, k, 8, sizeof(cl_uint), n);
}

static enum rx_status sweep(struct rx_geodesic *g, struct geo_cl *p, cl_mem *b, size_t n_first,
                            cl_uint n, size_t max_iter, double band0, double step)
{
	static const cl_uint zero[2] = {0, 0};
	cl_command_queue q = rx_cl_queue(p->cl);
	cl_float tol = (cl_float)g->rel_tol;
	cl_uint counts[3], n_active = (cl_uint)n_first;
	int cur = 0;
	double band = band0;
	enum rx_status st;
	cl_int err;

	if ((st = set_arg(g->ctx, p->update, 0, sizeof(cl_mem), &b[B_XYZ])) ||
	    (st = set_arg(g->ctx, p->update, 1, sizeof(cl_mem), &b[B_OFF])) ||
	    (st = set_arg(g->ctx, p->update, 2, sizeof(cl_mem), &b[B_OPP])) ||
	    (st = set_arg(g->ctx, p->update, 3, sizeof(cl_mem), &b[B_U])) ||
	    (st = set_arg(g->ctx, p->update, 4, sizeof(cl_mem), &b[B_UNEW])) ||
	    (st = set_arg(g->ctx, p->update, 5, sizeof(cl_mem), &b[B_FLAG])) ||
	    (st = set_arg(g->ctx, p->update, 8, sizeof(cl_mem), &b[B_CHANGED])) ||
	    (st = set_arg(g->ctx, p->update, 9, sizeof(cl_mem), &b[B_COUNTS])) ||
	    (st = set_arg(g->ctx, p->update, 10, sizeof(cl_uint), &n)) ||
	    (st = set_arg(g->ctx, p->update, 11, sizeof(cl_float), &tol)) ||
	    (st = set_arg(g->ctx, p->update, 13, sizeof(cl_mem), &b[B_WAIT])) ||
	    (st = bind_commit(g->ctx, p->commit, b, &n)))
		return st;
	counts[2] = 0;
	while (n_active > 0 || counts[2] > 0) {
		size_t global = round_up(n_active);
		cl_float band_f = (cl_float)band;
		if ((size_t)g->iterations >= max_iter)
			return rx_error(g->ctx, RX_ERR_NOT_CONVERGED,
			                "geodesic opencl: %d sweeps and %u items still active, %u "
			                "waiting (tolerance %g)",
			                g->iterations, n_active, counts[2], g->rel_tol);
		g->iterations++;
		if ((st = set_arg(g->ctx, p->update, 6, sizeof(cl_mem), &b[B_LIST0 + cur])) ||
		    (st = set_arg(g->ctx, p->update, 7, sizeof(cl_uint), &n_active)) ||
		    (st = set_arg(g->ctx, p->update, 12, sizeof(cl_float), &band_f)) ||
		    (st = set_arg(g->ctx, p->commit, 7, sizeof(cl_mem), &b[B_LIST0 + !cur])))
			return st;
		err = clEnqueueWriteBuffer(q, b[B_COUNTS], CL_FALSE, 0, sizeof(zero), zero, 0, NULL,
		                           NULL);
		if (err != CL_SUCCESS)
			return rx_cl_error(g->ctx, "clEnqueueWriteBuffer(counts)", err);
		if (n_active > 0) {
			err = clEnqueueNDRangeKernel(q, p->update, 1, NULL, &global, &local_size, 0,
			                             NULL, NULL);
			if (err != CL_SUCCESS)
				return rx_cl_error(g->ctx, "clEnqueueNDRangeKernel(geo_update)",
				                   err);
			err = clEnqueueNDRangeKernel(q, p->commit, 1, NULL, &global, &local_size, 0,
			                             NULL, NULL);
			if (err != CL_SUCCESS)
				return rx_cl_error(g->ctx, "clEnqueueNDRangeKernel(geo_commit)",
				                   err);
		}
		err = clEnqueueReadBuffer(q, b[B_COUNTS], CL_TRUE, 0, sizeof(counts), counts, 0,
		                          NULL, NULL);
		if (err != CL_SUCCESS)
			return rx_cl_error(g->ctx, "clEnqueueReadBuffer(counts)", err);
		n_active = counts[1];
		cur = !cur;
		if (counts[0] > 0 && n_active > 0)
			continue;
		/* Nothing inside the band changes any more: move it on and give the
		 * waiting items their turn. */
		band += step;
		if (counts[2] > 0) {
			static const cl_uint none = 0;
			err = clEnqueueCopyBuffer(q, b[B_WAIT], b[B_LIST0 + cur], 0,
			                          (size_t)n_active * 4, (size_t)counts[2] * 4, 0,
			                          NULL, NULL);
			if (err == CL_SUCCESS)
				err = clEnqueueWriteBuffer(q, b[B_COUNTS], CL_TRUE, 8, 4, &none, 0,
				                           NULL, NULL);
			if (err != CL_SUCCESS)
				return rx_cl_error(g->ctx, "geodesic opencl: waiting list", err);
			n_active += counts[2];
			counts[2] = 0;
		}
	}
	return RX_OK;
}

/* The band's step: the mean edge length (one ring a sweep, about). */
static double mean_edge(const struct rx_mesh *m, const struct rx_geo_topo *t)
{
	double sum = 0;
	size_t k = 0;

	for (uint32_t v = 0; v < m->n_vertices; v++)
		for (uint32_t e = t->off[v]; e < t->off[v + 1]; e++, k++) {
			const float *a = m->xyz + 3 * (size_t)v,
			            *c = m->xyz + 3 * (size_t)t->opp[2 * e];
			sum += sqrt(pow((double)a[0] - c[0], 2) + pow((double)a[1] - c[1], 2) +
			            pow((double)a[2] - c[2], 2));
		}
	return k && sum > 0 ? sum / (double)k : 1.0;
}

/* The start, as the CPU's: each source's ball at straight-line distances in
 * dist, fixed (flag 2: never activated), and all of them listed in *first as
 * changed so the first commit activates their neighbours. */
static enum rx_status start(struct rx_geodesic *g, const struct rx_mesh *m,
                            const struct rx_geo_topo *t, const uint32_t *sources, size_t n,
                            float *dist, uint32_t **first, uint32_t **flags, cl_uint *n_first,
                            double *band0)
{
	size_t items = (size_t)m->n_vertices * n, k = 0;
	struct rx_geo_fmm *f = NULL;
	enum rx_status st;

	*first = rx_alloc_array(items, sizeof(**first));
	*flags = rx_alloc_array(items, sizeof(**flags));
	if (!*first || !*flags)
		return rx_error(g->ctx, RX_ERR_NOMEM, "geodesic opencl: out of memory");
	if ((st = rx_geo_fmm_create(g->ctx, m->n_vertices, &f)) != RX_OK)
		return st;
	for (size_t j = 0; j < n; j++) {
		uint32_t nb = rx_geo_ball(f, t, sources[j], RX_GEODESIC_INIT_RINGS);
		const uint32_t *ball = rx_geo_ball_list(f);
		const float *s = m->xyz + 3 * (size_t)sources[j];
		for (uint32_t i = 0; i < nb; i++) {
			const float *p = m->xyz + 3 * (size_t)ball[i];
			double dx = (double)p[0] - s[0], dy = (double)p[1] - s[1],
			       dz = (double)p[2] - s[2];
			size_t vj = (size_t)ball[i] * n + j;
			dist[vj] = (float)sqrt(dx * dx + dy * dy + dz * dz);
			if (dist[vj] > *band0)
				*band0 = dist[vj];
			(*flags)[vj] = 2;
			(*first)[k++] = (uint32_t)vj;
		}
	}
	rx_geo_fmm_destroy(f);
	*n_first = (cl_uint)k;
	return RX_OK;
}

/* Uploads the mesh and the start (sources at 0, their neighbours active),
 * sweeps, reads the table back. */
static enum rx_status cl_fields(struct rx_geodesic *g, const struct rx_mesh *m,
                                const struct rx_geo_topo *t, const uint32_t *sources, size_t n,
                                float *dist)
{
	struct geo_cl *p = g->priv;
	cl_context c = rx_cl_context(p->cl);
	cl_command_queue q = rx_cl_queue(p->cl);
	size_t items = (size_t)m->n_vertices * n, corners = t->off[m->n_vertices];
	size_t max_iter = g->max_iter ? (size_t)g->max_iter : 4 * (size_t)m->n_vertices + 64;
	size_t sizes[B_N] = {12 * (size_t)m->n_vertices + 12,
	                     4 * ((size_t)m->n_vertices + 1),
	                     8 * corners + 8,
	                     4 * items,
	                     4 * items,
	                     4 * items,
	                     4 * items,
	                     4 * items,
	                     4 * items,
	                     4 * items,
	                     12};
	cl_mem b[B_N] = {0};
	uint32_t *first = NULL, *flags = NULL;
	cl_uint first_n[3] = {0, 0, 0}; /* the counts buffer's first contents */
	double band0 = 0;
	enum rx_status st = RX_OK;
	cl_int err = CL_SUCCESS;

	if (items >= UINT32_MAX)
		return rx_error(g->ctx, RX_ERR_LIMIT,
		                "geodesic opencl: %u vertices × %zu sources: at most 2^32 items",
		                m->n_vertices, n);
	for (int k = 0; k < B_N && err == CL_SUCCESS; k++)
		b[k] = clCreateBuffer(c, CL_MEM_READ_WRITE, sizes[k], NULL, &err);
	if (err != CL_SUCCESS) {
		st = rx_cl_error(g->ctx, "clCreateBuffer", err);
		goto done;
	}
	for (size_t i = 0; i < items; i++)
		dist[i] = INFINITY;
	if ((st = start(g, m, t, sources, n, dist, &first, &flags, &first_n[0], &band0)) != RX_OK)
		goto done;
	{
		size_t global = round_up(first_n[0]);
		cl_uint nn = (cl_uint)n;
		err = clEnqueueWriteBuffer(q, b[B_XYZ], CL_FALSE, 0, 12 * (size_t)m->n_vertices,
		                           m->xyz, 0, NULL, NULL);
		if (!err)
			err = clEnqueueWriteBuffer(q, b[B_OFF], CL_FALSE, 0, sizes[B_OFF], t->off,
			                           0, NULL, NULL);
		if (!err && corners)
			err = clEnqueueWriteBuffer(q, b[B_OPP], CL_FALSE, 0, 8 * corners, t->opp, 0,
			                           NULL, NULL);
		if (!err)
			err = clEnqueueWriteBuffer(q, b[B_U], CL_FALSE, 0, 4 * items, dist, 0, NULL,
			                           NULL);
		if (!err)
			err = clEnqueueWriteBuffer(q, b[B_UNEW], CL_FALSE, 0, 4 * items, dist, 0,
			                           NULL, NULL);
		if (!err)
			err = clEnqueueWriteBuffer(q, b[B_FLAG], CL_FALSE, 0, 4 * items, flags, 0,
			                           NULL, NULL);
		if (!err)
			err = clEnqueueWriteBuffer(q, b[B_CHANGED], CL_FALSE, 0,
			                           4 * (size_t)first_n[0], first, 0, NULL, NULL);
		if (!err)
			err = clEnqueueWriteBuffer(q, b[B_COUNTS], CL_FALSE, 0, sizeof(first_n),
			                           first_n, 0, NULL, NULL);
		if (err) {
			st = rx_cl_error(g->ctx, "clEnqueueWriteBuffer", err);
			goto done;
		}
		if ((st = bind_commit(g->ctx, p->commit, b, &nn)) ||
		    (st = set_arg(g->ctx, p->commit, 7, sizeof(cl_mem), &b[B_LIST0])))
			goto done;
		err = clEnqueueNDRangeKernel(q, p->commit, 1, NULL, &global, &local_size, 0, NULL,
		                             NULL);
		if (!err)
			err = clEnqueueReadBuffer(q, b[B_COUNTS], CL_TRUE, 0, sizeof(first_n),
			                          first_n, 0, NULL, NULL);
		if (err) {
			st = rx_cl_error(g->ctx, "geodesic opencl: start", err);
			goto done;
		}
	}
	if ((st = sweep(g, p, b, first_n[1], (cl_uint)n, max_iter, band0, mean_edge(m, t))) !=
	    RX_OK)
		goto done;
	err = clEnqueueReadBuffer(q, b[B_U], CL_TRUE, 0, 4 * items, dist, 0, NULL, NULL);
	if (err != CL_SUCCESS)
		st = rx_cl_error(g->ctx, "clEnqueueReadBuffer(fields)", err);
done:
	/* On an error the non-blocking writes may still read first, flags and
	 * dist: let the queue drain before they go. */
	if (st != RX_OK)
		clFinish(q);
	free(first);
	free(flags);
	for (int k = 0; k < B_N; k++)
		if (b[k])
			clReleaseMemObject(b[k]);
	return st;
}

const struct rx_geodesic_ops rx_geodesic_cl_ops = {"opencl", cl_init, cl_fields, cl_fini};
