/* The registration's Gaussian sums on OpenCL (kernels/gmm.cl), in double.
 * The target set is uploaded once per prepare and stays on the device across
 * evaluations and levels; per evaluation only the warped model points go up
 * and the per-point sums come back. Buffers are kept for the next prepare of
 * the same or smaller size. */
#include <stdio.h>
#include <stdlib.h>

#include "core/cl.h"
#include "register/register_impl.h"

struct reg_cl {
	struct rx_cl *cl; /* the context's; borrowed */
	cl_kernel k;
	cl_mem t, y, out;
	size_t cap_m, cap_n; /* buffer capacities in points; 0: none */
	int n;               /* target points resident in y */
};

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

	p = calloc(1, sizeof(*p));
	if (!p)
		return rx_error(r->ctx, RX_ERR_NOMEM, "register opencl: out of memory");
	r->priv = p;
	if ((st = rx_cl_get(r->ctx, &p->cl)) != RX_OK)
		return st;
	if (!rx_cl_info(p->cl)->has_fp64)
		return rx_error(r->ctx, RX_ERR_UNSUPPORTED,
		                "register opencl: %s has no double precision (cl_khr_fp64)",
		                rx_cl_info(p->cl)->name);
	if ((st = rx_cl_program(r->ctx, "gmm", "", &prog)) != RX_OK)
		return st;
	return rx_cl_kernel(r->ctx, prog, "gmm_sums", &p->k);
}

static enum rx_status cl_set_target(struct rx_register *r, const double *y, size_t n)
{
	struct reg_cl *p = r->priv;
	enum rx_status st;
	cl_int err;

	if (n > p->cap_n) {
		release(&p->y);
		p->cap_n = 0;
		if ((st = make_buffer(r, p, 2 * n * sizeof(double), CL_MEM_READ_ONLY, &p->y)) !=
		    RX_OK)
			return st;
		p->cap_n = n;
	}
	err = clEnqueueWriteBuffer(rx_cl_queue(p->cl), p->y, CL_TRUE, 0, 2 * n * sizeof(double), y,
	                           0, NULL, NULL);
	if (err != CL_SUCCESS)
		return rx_cl_error(r->ctx, "clEnqueueWriteBuffer(target)", err);
	p->n = (int)n;
	return RX_OK;
}

static enum rx_status cl_sums(struct rx_register *r, const double *t, size_t m, double sigma,
                              double *out)
{
	struct reg_cl *p = r->priv;
	cl_command_queue q = rx_cl_queue(p->cl);
	const double inv_s2 = 1.0 / (sigma * sigma); /* as the C reference rounds it */
	const int mi = (int)m;
	const size_t global = m; /* the runtime picks the work-group size */
	enum rx_status st;
	cl_int err;

	if (m > p->cap_m) {
		release(&p->t);
		release(&p->out);
		p->cap_m = 0;
		if ((st = make_buffer(r, p, 2 * m * sizeof(double), CL_MEM_READ_ONLY, &p->t)) ||
		    (st = make_buffer(r, p, RX_GSUM_N * m * sizeof(double), CL_MEM_WRITE_ONLY,
		                      &p->out)))
			return st;
		p->cap_m = m;
	}
	/* Blocking write: t is rewritten by the caller for the next evaluation. */
	err = clEnqueueWriteBuffer(q, p->t, CL_TRUE, 0, 2 * m * sizeof(double), t, 0, NULL, NULL);
	if (err != CL_SUCCESS)
		return rx_cl_error(r->ctx, "clEnqueueWriteBuffer(model)", err);
	{
		const struct {
			size_t size;
			const void *value;
		} a[] = {{sizeof(cl_mem), &p->t},   {sizeof(cl_mem), &p->y},
		         {sizeof(int), &mi},        {sizeof(int), &p->n},
		         {sizeof(double), &inv_s2}, {sizeof(cl_mem), &p->out}};
		for (cl_uint i = 0; i < sizeof(a) / sizeof(a[0]); i++)
			if ((err = clSetKernelArg(p->k, i, a[i].size, a[i].value)) != CL_SUCCESS) {
				char call[48];
				snprintf(call, sizeof(call), "clSetKernelArg(gmm_sums, %u)", i);
				return rx_cl_error(r->ctx, call, err);
			}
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
	release(&p->t);
	release(&p->y);
	release(&p->out);
	free(p);
	r->priv = NULL;
}

const struct rx_register_ops rx_register_cl_ops = {"opencl", cl_init, cl_set_target, cl_sums,
                                                   cl_fini};
