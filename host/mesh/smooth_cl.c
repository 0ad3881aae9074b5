/* Masked Gaussian smoothing on OpenCL (kernels/smooth.cl): a row kernel and a
 * column kernel; the intermediate sums stay on the device, and the buffers
 * are kept for the next call of the same size. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/cl.h"
#include "mesh/smooth_impl.h"

struct smooth_cl {
	struct rx_cl *cl; /* the context's; borrowed */
	/* [src_u16][has_mask]: one program variant each, kernels made on first use */
	cl_kernel rows[2][2], cols[2][2];
	cl_mem src, mask, num, den, out; /* sized for n_pixels */
	cl_mem weights;                  /* RX_SMOOTH_MAX_RADIUS + 1 floats */
	size_t n_pixels;                 /* 0: no image buffers yet */
};

struct karg {
	size_t size;
	const void *value;
};

static void release_images(struct smooth_cl *p)
{
	cl_mem *all[] = {&p->src, &p->mask, &p->num, &p->den, &p->out};

	for (size_t i = 0; i < sizeof(all) / sizeof(all[0]); i++) {
		if (*all[i])
			clReleaseMemObject(*all[i]);
		*all[i] = NULL;
	}
	p->n_pixels = 0;
}

static enum rx_status make_buffer(struct rx_ctx *ctx, struct smooth_cl *p, size_t bytes,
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

/* (Re)allocates the image buffers when the pixel count changes. */
static enum rx_status ensure_buffers(struct rx_smooth *s, struct smooth_cl *p, size_t n)
{
	enum rx_status st;

	if (p->n_pixels == n)
		return RX_OK;
	release_images(p);
	/* src is sized for float so both sample types fit. */
	if ((st = make_buffer(s->ctx, p, n * sizeof(float), CL_MEM_READ_ONLY, &p->src)) ||
	    (st = make_buffer(s->ctx, p, n, CL_MEM_READ_ONLY, &p->mask)) ||
	    (st = make_buffer(s->ctx, p, n * sizeof(float), CL_MEM_READ_WRITE, &p->num)) ||
	    (st = make_buffer(s->ctx, p, n * sizeof(float), CL_MEM_READ_WRITE, &p->den)) ||
	    (st = make_buffer(s->ctx, p, n * sizeof(float), CL_MEM_WRITE_ONLY, &p->out))) {
		release_images(p);
		return st;
	}
	p->n_pixels = n;
	return RX_OK;
}

static enum rx_status ensure_kernels(struct rx_smooth *s, struct smooth_cl *p, int u16, int m)
{
	char options[64];
	cl_program prog;
	enum rx_status st;

	if (p->rows[u16][m] && p->cols[u16][m])
		return RX_OK;
	snprintf(options, sizeof(options), "-DRX_SRC_U16=%d -DRX_HAS_MASK=%d", u16, m);
	if ((st = rx_cl_program(s->ctx, "smooth", options, &prog)) != RX_OK)
		return st;
	if (!p->rows[u16][m] &&
	    (st = rx_cl_kernel(s->ctx, prog, "smooth_rows", &p->rows[u16][m])) != RX_OK)
		return st;
	return rx_cl_kernel(s->ctx, prog, "smooth_cols", &p->cols[u16][m]);
}

static enum rx_status set_args(struct rx_ctx *ctx, cl_kernel k, const char *kname,
                               const struct karg *a, cl_uint n)
{
	char call[80];
	cl_int err;

	for (cl_uint i = 0; i < n; i++) {
		if ((err = clSetKernelArg(k, i, a[i].size, a[i].value)) != CL_SUCCESS) {
			snprintf(call, sizeof(call), "clSetKernelArg(%s, %u)", kname, i);
			return rx_cl_error(ctx, call, err);
		}
	}
	return RX_OK;
}

static enum rx_status cl_init(struct rx_smooth *s)
{
	struct smooth_cl *p;
	enum rx_status st;

	p = rx_alloc_array(1, sizeof(*p));
	if (!p)
		return rx_error(s->ctx, RX_ERR_NOMEM, "smooth opencl: out of memory");
	s->priv = p;
	if ((st = rx_cl_get(s->ctx, &p->cl)) != RX_OK)
		return st;
	return make_buffer(s->ctx, p, (RX_SMOOTH_MAX_RADIUS + 1) * sizeof(float), CL_MEM_READ_ONLY,
	                   &p->weights);
}

static enum rx_status cl_run(struct rx_smooth *s, const struct rx_smooth_job *j)
{
	struct smooth_cl *p = s->priv;
	const size_t n = (size_t)j->width * (size_t)j->height;
	const size_t global[2] = {(size_t)j->width, (size_t)j->height};
	const int u16 = j->src_u16, m = j->mask != NULL;
	cl_command_queue q = rx_cl_queue(p->cl);
	enum rx_status st;
	cl_int err;

	if ((st = ensure_kernels(s, p, u16, m)) != RX_OK || (st = ensure_buffers(s, p, n)) != RX_OK)
		return st;
	/* Blocking writes: the job's memory is only borrowed for this call. */
	err = clEnqueueWriteBuffer(q, p->src, CL_TRUE, 0, n * (u16 ? 2 : 4), j->src, 0, NULL, NULL);
	if (err == CL_SUCCESS && m)
		err = clEnqueueWriteBuffer(q, p->mask, CL_TRUE, 0, n, j->mask, 0, NULL, NULL);
	if (err == CL_SUCCESS)
		err = clEnqueueWriteBuffer(q, p->weights, CL_TRUE, 0,
		                           (size_t)(j->radius + 1) * sizeof(float), j->weights_f, 0,
		                           NULL, NULL);
	if (err != CL_SUCCESS)
		return rx_cl_error(s->ctx, "clEnqueueWriteBuffer", err);
	{
		const struct karg rows[] = {
		        {sizeof(cl_mem), &p->src},     {sizeof(cl_mem), &p->mask},
		        {sizeof(cl_mem), &p->weights}, {sizeof(cl_mem), &p->num},
		        {sizeof(cl_mem), &p->den},     {sizeof(int), &j->width},
		        {sizeof(int), &j->height},     {sizeof(int), &j->radius},
		};
		const struct karg cols[] = {
		        {sizeof(cl_mem), &p->src},     {sizeof(cl_mem), &p->mask},
		        {sizeof(cl_mem), &p->weights}, {sizeof(cl_mem), &p->num},
		        {sizeof(cl_mem), &p->den},     {sizeof(cl_mem), &p->out},
		        {sizeof(int), &j->width},      {sizeof(int), &j->height},
		        {sizeof(int), &j->radius},
		};
		if ((st = set_args(s->ctx, p->rows[u16][m], "smooth_rows", rows, 8)) != RX_OK ||
		    (st = set_args(s->ctx, p->cols[u16][m], "smooth_cols", cols, 9)) != RX_OK)
			return st;
	}
	/* An in-order queue: the column pass sees the row pass's writes. */
	err = clEnqueueNDRangeKernel(q, p->rows[u16][m], 2, NULL, global, NULL, 0, NULL, NULL);
	if (err != CL_SUCCESS)
		return rx_cl_error(s->ctx, "clEnqueueNDRangeKernel(smooth_rows)", err);
	err = clEnqueueNDRangeKernel(q, p->cols[u16][m], 2, NULL, global, NULL, 0, NULL, NULL);
	if (err != CL_SUCCESS)
		return rx_cl_error(s->ctx, "clEnqueueNDRangeKernel(smooth_cols)", err);
	err = clEnqueueReadBuffer(q, p->out, CL_TRUE, 0, n * sizeof(float), j->out, 0, NULL, NULL);
	if (err != CL_SUCCESS)
		return rx_cl_error(s->ctx, "clEnqueueReadBuffer", err);
	return RX_OK;
}

static void cl_fini(struct rx_smooth *s)
{
	struct smooth_cl *p = s->priv;

	if (!p)
		return;
	for (int a = 0; a < 2; a++)
		for (int b = 0; b < 2; b++) {
			if (p->rows[a][b])
				clReleaseKernel(p->rows[a][b]);
			if (p->cols[a][b])
				clReleaseKernel(p->cols[a][b]);
		}
	release_images(p);
	if (p->weights)
		clReleaseMemObject(p->weights);
	free(p);
	s->priv = NULL;
}

const struct rx_smooth_ops rx_smooth_cl_ops = {"opencl", cl_init, cl_run, cl_fini};
