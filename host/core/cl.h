/*
 * OpenCL plumbing: device choice, one context and queue per rx_ctx, programs
 * built from the embedded kernels (kernels/NAME.cl) once per context, and error
 * reporting that names the call, the error and the place.
 *
 * Device choice: RETEX_CL_DEVICE (an index into rx_cl_list's order, or a
 * case-insensitive substring of "platform: device name"); else the first GPU;
 * else the first CPU device; else the first device. CPU devices are never
 * filtered out. A selection that matches nothing is RX_ERR_NO_DEVICE, and the
 * message lists the devices there are.
 */
#ifndef RX_CORE_CL_H
#define RX_CORE_CL_H

#include <CL/cl.h>

#include "core/rx.h"

struct rx_cl; /* opaque; owned by the rx_ctx, released with it */

struct rx_cl_device_info {
	int index;
	char platform[128];
	char name[256];
	char version[128];
	int is_gpu;
	int is_cpu;
	unsigned compute_units;
	unsigned long long global_mem;
	int has_fp64;
};

/* Lists every device of every platform in the order RETEX_CL_DEVICE indexes.
 * Fills at most max entries of out; *n gets the total count. No platform at
 * all is RX_ERR_NO_DEVICE. */
enum rx_status rx_cl_list(struct rx_ctx *ctx, struct rx_cl_device_info *out, size_t max, size_t *n);

/* The context's OpenCL device, opened on first call (choice above). */
enum rx_status rx_cl_get(struct rx_ctx *ctx, struct rx_cl **out);

cl_context rx_cl_context(const struct rx_cl *cl);
cl_device_id rx_cl_device(const struct rx_cl *cl);
cl_command_queue rx_cl_queue(const struct rx_cl *cl);
const struct rx_cl_device_info *rx_cl_info(const struct rx_cl *cl);

/* Builds the embedded kernel file `name` ("fim" for kernels/fim.cl) with
 * options, once per (name, options) per context; the program stays owned by
 * the context. A failed build puts the options and the full build log into the
 * error message and prints them to stderr. */
enum rx_status rx_cl_program(struct rx_ctx *ctx, const char *name, const char *options,
                             cl_program *out);
/* Builds src (NUL-terminated OpenCL C) with options, uncached: for sources
 * that are not embedded files and for checking the build-failure path. label
 * names the source in messages. The caller owns *out (clReleaseProgram). */
enum rx_status rx_cl_program_source(struct rx_ctx *ctx, const char *label, const char *src,
                                    const char *options, cl_program *out);
/* A kernel of a built program; caller releases it with clReleaseKernel. */
enum rx_status rx_cl_kernel(struct rx_ctx *ctx, cl_program prog, const char *kernel_name,
                            cl_kernel *out);

/* "CL_OUT_OF_RESOURCES" for -5, ... */
const char *rx_cl_errname(cl_int err);

/* For a failed OpenCL call: records "clFoo: CL_ERR_NAME (-N)" at the place. */
#define rx_cl_error(ctx, call_name, err)                                                           \
	rx_ctx_set_error((ctx), RX_ERR_OPENCL, __FILE__, __LINE__, "%s: %s (%d)", (call_name),     \
	                 rx_cl_errname(err), (int)(err))

/* Fault injection (core/fault.h): in a RETEX_FAULT_INJECTION build these
 * macros stand in for the OpenCL calls that allocate or queue work, so every
 * caller that includes this header is covered without an edit. A macro does
 * not expand inside itself, so the inner name is the real function; an
 * injected failure returns what a real one does (CL_OUT_OF_RESOURCES; NULL
 * and CL_MEM_OBJECT_ALLOCATION_FAILURE in *errcode_ret). */
#ifdef RETEX_FAULT_INJECTION
#include "core/fault.h"
static inline cl_mem rx_fault_cl_mem(cl_int *errcode_ret)
{
	if (errcode_ret)
		*errcode_ret = CL_MEM_OBJECT_ALLOCATION_FAILURE;
	return NULL;
}
#define clCreateBuffer(c, f, s, h, e)                                                              \
	(RX_FAULT("clCreateBuffer") ? rx_fault_cl_mem(e) : clCreateBuffer(c, f, s, h, e))
#define clEnqueueNDRangeKernel(...)                                                                \
	(RX_FAULT("clEnqueueNDRangeKernel") ? CL_OUT_OF_RESOURCES                                  \
	                                    : clEnqueueNDRangeKernel(__VA_ARGS__))
#define clEnqueueReadBuffer(...)                                                                   \
	(RX_FAULT("clEnqueueReadBuffer") ? CL_OUT_OF_RESOURCES : clEnqueueReadBuffer(__VA_ARGS__))
#define clEnqueueWriteBuffer(...)                                                                  \
	(RX_FAULT("clEnqueueWriteBuffer") ? CL_OUT_OF_RESOURCES : clEnqueueWriteBuffer(__VA_ARGS__))
#define clEnqueueCopyBuffer(...)                                                                   \
	(RX_FAULT("clEnqueueCopyBuffer") ? CL_OUT_OF_RESOURCES : clEnqueueCopyBuffer(__VA_ARGS__))
#define clEnqueueFillBuffer(...)                                                                   \
	(RX_FAULT("clEnqueueFillBuffer") ? CL_OUT_OF_RESOURCES : clEnqueueFillBuffer(__VA_ARGS__))
#endif

#endif
