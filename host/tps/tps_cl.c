/* TPS evaluation on OpenCL (kernels/tps_eval.cl). ω and the affine part are
 * uploaded once per solve and stay on the device; each evaluation uploads
 * the Γ table and the centred vertices and reads back (u, v). Buffers grow
 * to the largest call and are kept. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/cl.h"
#include "tps/tps_impl.h"

struct tps_cl {
	struct rx_cl *cl; /* the context's; borrowed */
	cl_kernel kernel;
	int fp64;       /* real = double on the device */
	size_t real_sz; /* sizeof(real) */
	cl_mem omega;   /* 2n + 8 reals */
	size_t omega_cap;
	cl_mem gamma, x, out; /* sized for cap_cells / cap_x */
	size_t cap_cells, cap_x;
	void *host_x, *host_out; /* staging in the device's real type, cap_x × 3 and × 2 */
};

static void release(cl_mem *m)
{
	if (*m)
		clReleaseMemObject(*m);
	*m = NULL;
}

static enum rx_status make_buffer(struct rx_ctx *ctx, struct tps_cl *p, size_t bytes,
                                  cl_mem_flags flags, cl_mem *out)
{
	cl_int err;

	*out = clCreateBuffer(rx_cl_context(p->cl), flags, bytes, NULL, &err);
	if (err != CL_SUCCESS) {
		*out = NULL;
		return rx_cl_error(ctx, "clCreateBuffer", err);
	}
	return RX_OK;
}

/* 1 when the variable is set to something other than "" or "0". */
static int getenv_flag(const char *name)
{
	const char *v = getenv(name);
	return v && *v && strcmp(v, "0") != 0;
}

static enum rx_status cl_init(struct rx_tps *t)
{
	struct tps_cl *p;
	cl_program prog;
	enum rx_status st;

	p = rx_alloc_array(1, sizeof(*p));
	if (!p)
		return rx_error(t->ctx, RX_ERR_NOMEM, "tps opencl: out of memory");
	t->priv = p;
	if ((st = rx_cl_get(t->ctx, &p->cl)) != RX_OK)
		return st;
	/* Double where the device has it: ω's terms cancel, and float loses
	 * digits there (see the precision test in tests/401_tps_backends.c). */
	p->fp64 = rx_cl_info(p->cl)->has_fp64 && !getenv_flag("RETEX_TPS_FP32");
	p->real_sz = p->fp64 ? sizeof(double) : sizeof(float);
	if ((st = rx_cl_program(t->ctx, "tps_eval", p->fp64 ? "-DRX_TPS_FP64=1" : "-DRX_TPS_FP64=0",
	                        &prog)) != RX_OK)
		return st;
	return rx_cl_kernel(t->ctx, prog, "tps_eval", &p->kernel);
}

static void put_real(const struct tps_cl *p, void *dst, size_t i, double v)
{
	if (p->fp64)
		((double *)dst)[i] = v;
	else
		((float *)dst)[i] = (float)v;
}

static enum rx_status cl_load(struct rx_tps *t)
{
	struct tps_cl *p = t->priv;
	const struct rx_tps_model *m = &t->m;
	const size_t count = 2 * (size_t)m->n + 8;
	void *host = rx_alloc_array(1, count * p->real_sz);
	enum rx_status st = RX_OK;
	cl_int err;

	if (!host)
		return rx_error(t->ctx, RX_ERR_NOMEM, "tps opencl: out of memory");
	for (size_t j = 0; j < 2 * (size_t)m->n; j++)
		put_real(p, host, j, m->w[j]);
	put_real(p, host, 2 * (size_t)m->n, m->a0[0]);
	put_real(p, host, 2 * (size_t)m->n + 1, m->a0[1]);
	for (int k = 0; k < 6; k++)
		put_real(p, host, 2 * (size_t)m->n + 2 + (size_t)k, m->a[k / 3][k % 3]);
	if (p->omega_cap < count) {
		release(&p->omega);
		p->omega_cap = 0;
		if ((st = make_buffer(t->ctx, p, count * p->real_sz, CL_MEM_READ_ONLY,
		                      &p->omega)) != RX_OK)
			goto done;
		p->omega_cap = count;
	}
	err = clEnqueueWriteBuffer(rx_cl_queue(p->cl), p->omega, CL_TRUE, 0, count * p->real_sz,
	                           host, 0, NULL, NULL);
	if (err != CL_SUCCESS)
		st = rx_cl_error(t->ctx, "clEnqueueWriteBuffer(omega)", err);
done:
	free(host);
	return st;
}

static enum rx_status ensure_buffers(struct rx_tps *t, struct tps_cl *p, size_t n_x, size_t cells)
{
	enum rx_status st;

	if (cells > p->cap_cells) {
		release(&p->gamma);
		p->cap_cells = 0;
		if ((st = make_buffer(t->ctx, p, cells * sizeof(float), CL_MEM_READ_ONLY,
		                      &p->gamma)) != RX_OK)
			return st;
		p->cap_cells = cells;
	}
	if (n_x > p->cap_x) {
		release(&p->x);
		release(&p->out);
		free(p->host_x);
		free(p->host_out);
		p->cap_x = 0;
		p->host_x = rx_alloc_array(n_x * 3, p->real_sz);
		p->host_out = rx_alloc_array(n_x * 2, p->real_sz);
		if (!p->host_x || !p->host_out)
			return rx_error(t->ctx, RX_ERR_NOMEM, "tps opencl: out of memory");
		if ((st = make_buffer(t->ctx, p, n_x * 3 * p->real_sz, CL_MEM_READ_ONLY, &p->x)) ||
		    (st = make_buffer(t->ctx, p, n_x * 2 * p->real_sz, CL_MEM_WRITE_ONLY, &p->out)))
			return st;
		p->cap_x = n_x;
	}
	return RX_OK;
}

static enum rx_status cl_eval(struct rx_tps *t, const struct rx_tps_job *j)
{
	struct tps_cl *p = t->priv;
	const struct rx_tps_model *m = &t->m;
	const size_t cells = j->n_x * (size_t)m->n, local = 64;
	const size_t global = (j->n_x + local - 1) / local * local;
	cl_command_queue q = rx_cl_queue(p->cl);
	const cl_uint n_x = (cl_uint)j->n_x;
	const double inv_l = m->inv_l, ln_inv_l = log(m->inv_l);
	const float inv_l_f = (float)m->inv_l, ln_inv_l_f = (float)ln_inv_l;
	enum rx_status st;
	cl_int err;

	if (j->n_x > 0xffffffffu)
		return rx_error(t->ctx, RX_ERR_LIMIT, "tps opencl: %zu vertices: too many", j->n_x);
	if ((st = ensure_buffers(t, p, j->n_x, cells)) != RX_OK)
		return st;
	/* Centred in double on the host, so float devices keep the digits. */
	for (size_t i = 0; i < j->n_x; i++)
		for (int c = 0; c < 3; c++)
			put_real(p, p->host_x, 3 * i + (size_t)c, j->x[3 * i + c] - m->centre[c]);
	err = clEnqueueWriteBuffer(q, p->gamma, CL_FALSE, 0, cells * sizeof(float), j->gamma, 0,
	                           NULL, NULL);
	if (err == CL_SUCCESS)
		err = clEnqueueWriteBuffer(q, p->x, CL_FALSE, 0, j->n_x * 3 * p->real_sz, p->host_x,
		                           0, NULL, NULL);
	if (err != CL_SUCCESS) {
		st = rx_cl_error(t->ctx, "clEnqueueWriteBuffer", err);
		goto fail;
	}
	{
		const void *inv = p->fp64 ? (const void *)&inv_l : (const void *)&inv_l_f;
		const void *ln_inv = p->fp64 ? (const void *)&ln_inv_l : (const void *)&ln_inv_l_f;
		const struct {
			size_t size;
			const void *value;
		} args[] = {
		        {sizeof(cl_mem), &p->gamma}, {sizeof(cl_mem), &p->x},
		        {sizeof(cl_mem), &p->omega}, {sizeof(cl_mem), &p->out},
		        {sizeof(int), &m->n},        {sizeof(cl_uint), &n_x},
		        {p->real_sz, inv},           {p->real_sz, ln_inv},
		};
		for (cl_uint a = 0; a < sizeof(args) / sizeof(args[0]); a++)
			if ((err = clSetKernelArg(p->kernel, a, args[a].size, args[a].value)) !=
			    CL_SUCCESS) {
				char call[48];
				snprintf(call, sizeof(call), "clSetKernelArg(tps_eval, %u)", a);
				st = rx_cl_error(t->ctx, call, err);
				goto fail;
			}
	}
	err = clEnqueueNDRangeKernel(q, p->kernel, 1, NULL, &global, &local, 0, NULL, NULL);
	if (err != CL_SUCCESS) {
		st = rx_cl_error(t->ctx, "clEnqueueNDRangeKernel(tps_eval)", err);
		goto fail;
	}
	/* Blocking: the staging writes above and this read finish before we
	 * return, so the borrowed job memory is free again. */
	err = clEnqueueReadBuffer(q, p->out, CL_TRUE, 0, j->n_x * 2 * p->real_sz, p->host_out, 0,
	                          NULL, NULL);
	if (err != CL_SUCCESS) {
		st = rx_cl_error(t->ctx, "clEnqueueReadBuffer(tps_eval)", err);
		goto fail;
	}
	for (size_t i = 0; i < 2 * j->n_x; i++)
		j->out[i] =
		        p->fp64 ? ((double *)p->host_out)[i] : (double)((float *)p->host_out)[i];
	return RX_OK;
fail:
	/* The writes were not blocking: they may still read the caller's
	 * gamma, which is only borrowed until we return. */
	clFinish(q);
	return st;
}

static void cl_fini(struct rx_tps *t)
{
	struct tps_cl *p = t->priv;

	if (!p)
		return;
	if (p->kernel)
		clReleaseKernel(p->kernel);
	release(&p->omega);
	release(&p->gamma);
	release(&p->x);
	release(&p->out);
	free(p->host_x);
	free(p->host_out);
	free(p);
	t->priv = NULL;
}

const struct rx_tps_ops rx_tps_cl_ops = {"opencl", cl_init, cl_load, cl_eval, cl_fini};
