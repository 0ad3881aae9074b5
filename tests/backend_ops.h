/* The shape of test 013 (after ggml's test-backend-ops): an op is a row
 * that builds a fixed input, runs it on the reference (the scalar C code:
 * SIMD level scalar, the CPU implementation) and on one implementation,
 * and compares the two under the op's stated tolerance. The columns are
 * every implementation this build knows: each vector level (core/simd.h),
 * OpenCL, Vulkan. Included by 013_backend_ops.c and its op files. */
#ifndef RX_TESTS_BACKEND_OPS_H
#define RX_TESTS_BACKEND_OPS_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/simd.h"
#include "rxtest.h"

/* One column: a SIMD level of the CPU implementation or a device one. */
struct bo_col {
	const char *name;
	enum rx_impl impl; /* RX_IMPL_CPU for a SIMD level */
	enum rx_simd simd; /* the context's level while the column runs */
};

/* What an op's run produced: values in an order the op fixes. */
struct bo_out {
	double *v;
	size_t n;
};

/* Which columns an op has a path for. */
enum { BO_SIMD = 1, BO_OPENCL = 2, BO_VULKAN = 4 };

struct bo_op {
	const char *name;
	unsigned impls;
	const char *tol; /* the tolerance, as a sentence for the table */
	/* Builds the fixed input into *st. */
	enum rx_status (*setup)(struct rx_ctx *ctx, void **st);
	/* Runs col (NULL: the reference) into out (out->v malloc'd). A create
	 * that finds no device returns RX_ERR_NO_DEVICE or RX_ERR_UNSUPPORTED:
	 * a SKIP with the context's message; any other error a FAIL. */
	enum rx_status (*run)(struct rx_ctx *ctx, void *st, const struct bo_col *col,
	                      struct bo_out *out);
	/* 1 when got is within the tolerance of ref; msg: the error measured. */
	int (*cmp)(void *st, const struct bo_col *col, const struct bo_out *ref,
	           const struct bo_out *got, char *msg, size_t n);
	void (*teardown)(void *st);
};

/* out->v for n values; RX_ERR_NOMEM when calloc fails. */
static inline enum rx_status bo_alloc(struct bo_out *out, size_t n)
{
	out->v = calloc(n ? n : 1, sizeof(double));
	out->n = n;
	return out->v ? RX_OK : RX_ERR_NOMEM;
}

/* Largest |a − b| over n values scaled by the largest |b| (entries near 0
 * are not compared alone); INFINITY for a NaN or a zero reference. */
static inline double bo_rel_max(const double *a, const double *b, size_t n)
{
	double d = 0, s = 0;

	for (size_t i = 0; i < n; i++) {
		double e = fabs(a[i] - b[i]);
		if (!(e <= d))
			d = isnan(e) ? INFINITY : e;
		s = fmax(s, fabs(b[i]));
	}
	return isfinite(d) && s > 0 ? d / s : (d == 0 && s == 0 ? 0 : INFINITY);
}

#endif
