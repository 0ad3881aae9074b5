/* The registration's Gaussian sums and K products on OpenCL
 * (kernels/gmm.cl), in double. The target set and the m × m bending kernel K
 * are uploaded once per prepare and stay on the device across evaluations
 * and levels; per evaluation only m-sized vectors travel (w and the gradient
 * up for the two K products, the warped points up for the sums, results
 * back). Point sets travel as x values then y values, each padded to a
 * multiple of 8 (the kernel's vector width), then the box of each block of
 * 8 (x min, x max, y min, y max: the kernel skips blocks beyond the
 * cut-off). Buffers are kept for the next prepare of the same or smaller
 * size. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "core/cl.h"
#include "register/register_impl.h"

struct reg_cl {
	struct rx_cl *cl; /* the context's; borrowed */
	cl_kernel k, kmul;
	cl_mem t, y, out;    /* sums: model points, target points, per-point sums */
	cl_mem kmat, v, kv;  /* products: K, input columns, output columns */
	size_t cap_m, cap_n; /* sums buffer capacities in points; 0: none */
	size_t cap_k;        /* K buffers' capacity in points */
	int n, m;            /* target points resident in y; K's order */
	double *split;       /* host staging of the split, padded points */
	size_t cap_split;    /* its capacity in doubles */
};

/* Rounds a point count up to the kernel's vector width. */
static size_t padded(size_t n)
{
	return (n + 7) / 8 * 8;
}

/* Doubles of a point set on the device: x, y, block boxes. */
static size_t set_doubles(size_t n)
{
	return 2 * padded(n) + padded(n) / 2;
}

/* p's n interleaved points as np x values then np y values (zeros beyond
 * n), then the boxes of their blocks of 8, in the staging buffer; NULL when
 * out of memory. */
static double *split_points(struct reg_cl *c, const double *p, size_t n)
{
	const size_t np = padded(n);
	double *box;

	if (set_doubles(n) > c->cap_split) {
		free(c->split);
		c->cap_split = 0;
		if (!(c->split = rx_malloc_array(set_doubles(n), sizeof(double))))
			return NULL;
		c->cap_split = set_doubles(n);
	}
	box = c->split + 2 * np;
	for (size_t i = 0; i < np; i++) {
		c->split[i] = i < n ? p[2 * i] : 0.0;
		c->split[np + i] = i < n ? p[2 * i + 1] : 0.0;
	}
	for (size_t b = 0; b < np / 8; b++) {
		double *o = box + 4 * b;
		o[0] = o[2] = INFINITY;
		o[1] = o[3] = -INFINITY;
		for (size_t i = 8 * b; i < 8 * b + 8 && i < n; i++) {
			o[0] = fmin(o[0], p[2 * i]);
			o[1] = fmax(o[1], p[2 * i]);
			o[2] = fmin(o[2], p[2 * i + 1]);
			o[3] = fmax(o[3], p[2 * i + 1]);
		}
	}
	return c->split;
}

static void release(cl_mem *b)
{
	if (*b)
		clReleaseMemObject(*b);
	*b = NULL;
}

static enum rx_status make_buffer(struct rx_register *r, struct reg_cl *p, size_t bytes,
                                  cl_mem_flags flags, cl_mem *out)
{
	cl_int err;

	*out = clCreateBuffer(rx_cl_context(p->cl), flags, bytes, NULL, &err);
	if (err != CL_SUCCESS) {
		*out = NULL;
		return rx_cl_error(r->ctx, "clCreateBuffer", err);
	}
	return RX_OK;
}

static enum rx_status cl_init(struct rx_register *r)
{
	struct reg_cl *p;
	cl_program prog;
	enum rx_status st;

	p = rx_alloc_array(1, sizeof(*p));
	if (!p)
		return rx_error(r->ctx, RX_ERR_NOMEM, "register opencl: out of memory");
	r->priv = p;
	if ((st = rx_cl_get(r->ctx, &p->cl)) != RX_OK)
		return st;
	if (!rx_cl_info(p->cl)->has_fp64)
		return rx_error(r->ctx, RX_ERR_UNSUPPORTED,
		                "register opencl: %s has no double precision (cl_khr_fp64)",
		                rx_cl_info(p->cl)->name);
	if ((st = rx_cl_program(r->ctx, "gmm", "", &prog)) != RX_OK ||
	    (st = rx_cl_kernel(r->ctx, prog, "gmm_sums", &p->k)) != RX_OK)
		return st;
	return rx_cl_kernel(r->ctx, prog, "gmm_kmul", &p->kmul);
}

static enum rx_status cl_set_target(struct rx_register *r, const double *y, size_t n)
{
	struct reg_cl *p = r->priv;
	const double *sp = split_points(p, y, n);
	enum rx_status st;
	cl_int err;

	if (!sp)
		return rx_error(r->ctx, RX_ERR_NOMEM, "register opencl: out of memory");
	if (padded(n) > p->cap_n) {
		release(&p->y);
		p->cap_n = 0;
		if ((st = make_buffer(r, p, set_doubles(n) * sizeof(double), CL_MEM_READ_ONLY,
		                      &p->y)) != RX_OK)
			return st;
		p->cap_n = padded(n);
	}
	err = clEnqueueWriteBuffer(rx_cl_queue(p->cl), p->y, CL_TRUE, 0,
	                           set_doubles(n) * sizeof(double), sp, 0, NULL, NULL);
	if (err != CL_SUCCESS)
		return rx_cl_error(r->ctx, "clEnqueueWriteBuffer(target)", err);
	p->n = (int)n;
	return RX_OK;
}

static enum rx_status cl_set_kernel(struct rx_register *r, const double *k, size_t m)
{
	struct reg_cl *p = r->priv;
	enum rx_status st;
	cl_int err;

	if (m > p->cap_k) {
		release(&p->kmat);
		release(&p->v);
		release(&p->kv);
		p->cap_k = 0;
		if ((st = make_buffer(r, p, m * m * sizeof(double), CL_MEM_READ_ONLY, &p->kmat)) ||
		    (st = make_buffer(r, p, 2 * m * sizeof(double), CL_MEM_READ_ONLY, &p->v)) ||
		    (st = make_buffer(r, p, 2 * m * sizeof(double), CL_MEM_WRITE_ONLY, &p->kv)))
			return st;
		p->cap_k = m;
	}
	err = clEnqueueWriteBuffer(rx_cl_queue(p->cl), p->kmat, CL_TRUE, 0, m * m * sizeof(double),
	                           k, 0, NULL, NULL);
	if (err != CL_SUCCESS)
		return rx_cl_error(r->ctx, "clEnqueueWriteBuffer(kernel)", err);
	p->m = (int)m;
	return RX_OK;
}

static enum rx_status set_args(struct rx_register *r, cl_kernel k, const char *kname,
                               const size_t *size, const void *const *value, cl_uint n)
{
	cl_int err;

	for (cl_uint i = 0; i < n; i++)
		if ((err = clSetKernelArg(k, i, size[i], value[i])) != CL_SUCCESS) {
			char call[48];
			snprintf(call, sizeof(call), "clSetKernelArg(%s, %u)", kname, i);
			return rx_cl_error(r->ctx, call, err);
		}
	return RX_OK;
}

static enum rx_status cl_kmul(struct rx_register *r, const double *vx, const double *vy, double *ox,
                              double *oy)
{
	struct reg_cl *p = r->priv;
	cl_command_queue q = rx_cl_queue(p->cl);
	const size_t m = (size_t)p->m, bytes = m * sizeof(double), global = m;
	const size_t size[] = {sizeof(cl_mem), sizeof(cl_mem), sizeof(int), sizeof(cl_mem)};
	const void *const value[] = {&p->kmat, &p->v, &p->m, &p->kv};
	enum rx_status st;
	cl_int err;

	/* The host vectors live through this call, and the in-order queue has
	 * the writes done before the blocking reads return. */
	err = clEnqueueWriteBuffer(q, p->v, CL_FALSE, 0, bytes, vx, 0, NULL, NULL);
	if (err == CL_SUCCESS)
		err = clEnqueueWriteBuffer(q, p->v, CL_FALSE, bytes, bytes, vy, 0, NULL, NULL);
	if (err != CL_SUCCESS) {
		st = rx_cl_error(r->ctx, "clEnqueueWriteBuffer(kmul)", err);
		goto fail;
	}
	if ((st = set_args(r, p->kmul, "gmm_kmul", size, value, 4)) != RX_OK)
		goto fail;
	err = clEnqueueNDRangeKernel(q, p->kmul, 1, NULL, &global, NULL, 0, NULL, NULL);
	if (err != CL_SUCCESS) {
		st = rx_cl_error(r->ctx, "clEnqueueNDRangeKernel(gmm_kmul)", err);
		goto fail;
	}
	err = clEnqueueReadBuffer(q, p->kv, CL_FALSE, 0, bytes, ox, 0, NULL, NULL);
	if (err == CL_SUCCESS)
		err = clEnqueueReadBuffer(q, p->kv, CL_TRUE, bytes, bytes, oy, 0, NULL, NULL);
	if (err != CL_SUCCESS) {
		st = rx_cl_error(r->ctx, "clEnqueueReadBuffer(kmul)", err);
		goto fail;
	}
	return RX_OK;
fail:
	/* Non-blocking transfers may still use the caller's vectors. */
	clFinish(q);
	return st;
}

static enum rx_status cl_sums(struct rx_register *r, const double *t, size_t m, double sigma,
                              double *out)
{
	struct reg_cl *p = r->priv;
	cl_command_queue q = rx_cl_queue(p->cl);
	const double inv_s2 = 1.0 / (sigma * sigma); /* as the C reference rounds it */
	const int mi = (int)m, mp = (int)padded(m), np = (int)padded((size_t)p->n);
	const size_t global = m; /* the runtime picks the work-group size */
	const double *sp = split_points(p, t, m);
	enum rx_status st;
	cl_int err;

	if (!sp)
		return rx_error(r->ctx, RX_ERR_NOMEM, "register opencl: out of memory");
	if (padded(m) > p->cap_m) {
		release(&p->t);
		release(&p->out);
		p->cap_m = 0;
		if ((st = make_buffer(r, p, set_doubles(m) * sizeof(double), CL_MEM_READ_ONLY,
		                      &p->t)) ||
		    (st = make_buffer(r, p, RX_GSUM_N * padded(m) * sizeof(double),
		                      CL_MEM_WRITE_ONLY, &p->out)))
			return st;
		p->cap_m = padded(m);
	}
	/* Blocking write: the staging buffer is rewritten for the next
	 * evaluation. */
	err = clEnqueueWriteBuffer(q, p->t, CL_TRUE, 0, set_doubles(m) * sizeof(double), sp, 0,
	                           NULL, NULL);
	if (err != CL_SUCCESS)
		return rx_cl_error(r->ctx, "clEnqueueWriteBuffer(model)", err);
	{
		const size_t size[] = {sizeof(cl_mem), sizeof(cl_mem), sizeof(int),
		                       sizeof(int),    sizeof(int),    sizeof(int),
		                       sizeof(double), sizeof(cl_mem)};
		const void *const value[] = {&p->t, &p->y, &mi, &mp, &p->n, &np, &inv_s2, &p->out};
		if ((st = set_args(r, p->k, "gmm_sums", size, value, 8)) != RX_OK)
			return st;
	}
	err = clEnqueueNDRangeKernel(q, p->k, 1, NULL, &global, NULL, 0, NULL, NULL);
	if (err != CL_SUCCESS)
		return rx_cl_error(r->ctx, "clEnqueueNDRangeKernel(gmm_sums)", err);
	err = clEnqueueReadBuffer(q, p->out, CL_TRUE, 0, RX_GSUM_N * m * sizeof(double), out, 0,
	                          NULL, NULL);
	if (err != CL_SUCCESS)
		return rx_cl_error(r->ctx, "clEnqueueReadBuffer(sums)", err);
	return RX_OK;
}

static void cl_fini(struct rx_register *r)
{
	struct reg_cl *p = r->priv;

	if (!p)
		return;
	if (p->k)
		clReleaseKernel(p->k);
	if (p->kmul)
		clReleaseKernel(p->kmul);
	release(&p->kmat);
	release(&p->v);
	release(&p->kv);
	release(&p->t);
	release(&p->y);
	release(&p->out);
	free(p->split);
	free(p);
	r->priv = NULL;
}

const struct rx_register_ops rx_register_cl_ops = {"opencl", cl_init, cl_set_target, cl_set_kernel,
                                                   cl_kmul,  cl_sums, cl_fini};
