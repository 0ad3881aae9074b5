/* OpenCL plumbing (core/cl.h): device listing and choice, the context's
 * device, queue and program cache, and build-failure reporting. */
#include <ctype.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/cl.h"
#include "core/ctx_impl.h"
#include "core/embed.h"

/* One cached program: built from embedded file `name` with `options`. */
struct rx_cl_prog {
	char *name;
	char *options;
	cl_program prog;
};

struct rx_cl {
	cl_platform_id platform;
	cl_device_id device;
	cl_context context;
	cl_command_queue queue;
	struct rx_cl_device_info info;
	struct rx_cl_prog *progs; /* owned; n_progs used of cap_progs */
	size_t n_progs, cap_progs;
};

/* A listed device with the handles needed to open it. */
struct cl_dev {
	struct rx_cl_device_info info;
	cl_platform_id platform;
	cl_device_id device;
};

/* Appends to the context's message, cutting at RX_MSG_MAX. */
static void append_msg(struct rx_ctx *ctx, const char *fmt, ...)
        __attribute__((format(printf, 2, 3)));
static void append_msg(struct rx_ctx *ctx, const char *fmt, ...)
{
	size_t len = strlen(ctx->msg);
	va_list ap;

	if (len + 1 >= sizeof(ctx->msg))
		return;
	va_start(ap, fmt);
	vsnprintf(ctx->msg + len, sizeof(ctx->msg) - len, fmt, ap);
	va_end(ap);
}

/* String info of a platform (dev == NULL) or device, truncated to fit buf:
 * the query fails outright when the buffer is short, so ask the size first. */
static cl_int get_str(cl_platform_id plat, cl_device_id dev, cl_uint param, char *buf, size_t bufsz)
{
	size_t need = 0;
	char *tmp = NULL;
	cl_int err;

	buf[0] = '\0';
	err = dev ? clGetDeviceInfo(dev, param, 0, NULL, &need)
	          : clGetPlatformInfo(plat, param, 0, NULL, &need);
	if (err != CL_SUCCESS)
		goto out;
	tmp = rx_alloc_array(need + 1, 1);
	if (!tmp) {
		err = CL_OUT_OF_HOST_MEMORY;
		goto out;
	}
	err = dev ? clGetDeviceInfo(dev, param, need, tmp, NULL)
	          : clGetPlatformInfo(plat, param, need, tmp, NULL);
	if (err == CL_SUCCESS)
		snprintf(buf, bufsz, "%s", tmp);
out:
	free(tmp);
	return err;
}

static enum rx_status fill_info(struct rx_ctx *ctx, struct cl_dev *d, const char *platform)
{
	cl_device_type type = 0;
	cl_uint cus = 0;
	cl_ulong mem = 0;
	cl_device_fp_config fp64 = 0;
	cl_int err;

	snprintf(d->info.platform, sizeof(d->info.platform), "%s", platform);
	if ((err = get_str(NULL, d->device, CL_DEVICE_NAME, d->info.name, sizeof(d->info.name))) !=
	    CL_SUCCESS)
		return rx_cl_error(ctx, "clGetDeviceInfo(CL_DEVICE_NAME)", err);
	if ((err = get_str(NULL, d->device, CL_DEVICE_VERSION, d->info.version,
	                   sizeof(d->info.version))) != CL_SUCCESS)
		return rx_cl_error(ctx, "clGetDeviceInfo(CL_DEVICE_VERSION)", err);
	if ((err = clGetDeviceInfo(d->device, CL_DEVICE_TYPE, sizeof(type), &type, NULL)))
		return rx_cl_error(ctx, "clGetDeviceInfo(CL_DEVICE_TYPE)", err);
	if ((err = clGetDeviceInfo(d->device, CL_DEVICE_MAX_COMPUTE_UNITS, sizeof(cus), &cus,
	                           NULL)))
		return rx_cl_error(ctx, "clGetDeviceInfo(CL_DEVICE_MAX_COMPUTE_UNITS)", err);
	if ((err = clGetDeviceInfo(d->device, CL_DEVICE_GLOBAL_MEM_SIZE, sizeof(mem), &mem, NULL)))
		return rx_cl_error(ctx, "clGetDeviceInfo(CL_DEVICE_GLOBAL_MEM_SIZE)", err);
	/* Optional in OpenCL 1.2: a device without fp64 may refuse the query. */
	if (clGetDeviceInfo(d->device, CL_DEVICE_DOUBLE_FP_CONFIG, sizeof(fp64), &fp64, NULL))
		fp64 = 0;
	d->info.is_gpu = (type & CL_DEVICE_TYPE_GPU) != 0;
	d->info.is_cpu = (type & CL_DEVICE_TYPE_CPU) != 0;
	d->info.compute_units = cus;
	d->info.global_mem = mem;
	d->info.has_fp64 = fp64 != 0;
	return RX_OK;
}

/* Every device of every platform, in RETEX_CL_DEVICE's index order. *out is
 * malloc'ed (caller frees), possibly NULL with *n == 0. */
static enum rx_status enumerate(struct rx_ctx *ctx, struct cl_dev **out, size_t *n)
{
	cl_platform_id *plats = NULL;
	cl_device_id *ids = NULL;
	struct cl_dev *devs = NULL, *grown;
	cl_uint n_plat = 0, n_ids;
	size_t count = 0;
	char pname[128];
	enum rx_status st = RX_OK;
	cl_int err;

	*out = NULL;
	*n = 0;
	err = clGetPlatformIDs(0, NULL, &n_plat);
	if (err == -1001 /* CL_PLATFORM_NOT_FOUND_KHR */ || (err == CL_SUCCESS && n_plat == 0)) {
		st = rx_error(
		        ctx, RX_ERR_NO_DEVICE,
		        "no OpenCL platform: no driver (ICD) is installed or it failed to load");
		goto done;
	}
	if (err != CL_SUCCESS) {
		st = rx_cl_error(ctx, "clGetPlatformIDs", err);
		goto done;
	}
	plats = rx_alloc_array(n_plat, sizeof(*plats));
	if (!plats) {
		st = rx_error(ctx, RX_ERR_NOMEM, "OpenCL platform list: out of memory");
		goto done;
	}
	if ((err = clGetPlatformIDs(n_plat, plats, NULL)) != CL_SUCCESS) {
		st = rx_cl_error(ctx, "clGetPlatformIDs", err);
		goto done;
	}
	for (cl_uint p = 0; p < n_plat; p++) {
		if ((err = get_str(plats[p], NULL, CL_PLATFORM_NAME, pname, sizeof(pname)))) {
			st = rx_cl_error(ctx, "clGetPlatformInfo(CL_PLATFORM_NAME)", err);
			goto done;
		}
		err = clGetDeviceIDs(plats[p], CL_DEVICE_TYPE_ALL, 0, NULL, &n_ids);
		if (err == CL_DEVICE_NOT_FOUND || (err == CL_SUCCESS && n_ids == 0))
			continue; /* a platform with no device is not an error */
		if (err != CL_SUCCESS) {
			st = rx_cl_error(ctx, "clGetDeviceIDs", err);
			goto done;
		}
		free(ids);
		ids = rx_alloc_array(n_ids, sizeof(*ids));
		grown = ids ? rx_realloc_array(devs, count + n_ids, sizeof(*devs)) : NULL;
		if (!grown) {
			st = rx_error(ctx, RX_ERR_NOMEM, "OpenCL device list: out of memory");
			goto done;
		}
		devs = grown;
		if ((err = clGetDeviceIDs(plats[p], CL_DEVICE_TYPE_ALL, n_ids, ids, NULL))) {
			st = rx_cl_error(ctx, "clGetDeviceIDs", err);
			goto done;
		}
		for (cl_uint i = 0; i < n_ids; i++, count++) {
			memset(&devs[count], 0, sizeof(devs[count]));
			devs[count].info.index = (int)count;
			devs[count].platform = plats[p];
			devs[count].device = ids[i];
			if ((st = fill_info(ctx, &devs[count], pname)) != RX_OK)
				goto done;
		}
	}
	*out = devs;
	*n = count;
	devs = NULL;
done:
	free(devs);
	free(ids);
	free(plats);
	return st;
}

static const char *type_name(const struct rx_cl_device_info *i)
{
	return i->is_gpu ? "GPU" : i->is_cpu ? "CPU" : "other";
}

/* Picks a device by RETEX_CL_DEVICE or by type preference. */
static enum rx_status choose(struct rx_ctx *ctx, const struct cl_dev *d, size_t n, size_t *pick)
{
	const char *env = getenv("RETEX_CL_DEVICE");
	char full[400];

	if (n == 0)
		return rx_error(ctx, RX_ERR_NO_DEVICE, "no OpenCL device on any platform");
	if (env && *env) {
		for (size_t i = 0; i < n; i++) {
			snprintf(full, sizeof(full), "%s: %s", d[i].info.platform, d[i].info.name);
			if (rx_str_is_index(env) ? strtoul(env, NULL, 10) == i
			                         : rx_str_contains_ci(full, env)) {
				*pick = i;
				return RX_OK;
			}
		}
		rx_error(ctx, RX_ERR_NO_DEVICE,
		         "RETEX_CL_DEVICE='%s' matches no OpenCL device; there are:", env);
		for (size_t i = 0; i < n; i++)
			append_msg(ctx, " [%zu] %s: %s (%s)%s", i, d[i].info.platform,
			           d[i].info.name, type_name(&d[i].info), i + 1 < n ? ";" : "");
		return RX_ERR_NO_DEVICE;
	}
	for (size_t i = 0; i < n; i++)
		if (d[i].info.is_gpu) {
			*pick = i;
			return RX_OK;
		}
	for (size_t i = 0; i < n; i++)
		if (d[i].info.is_cpu) {
			*pick = i;
			return RX_OK;
		}
	*pick = 0;
	return RX_OK;
}

enum rx_status rx_cl_list(struct rx_ctx *ctx, struct rx_cl_device_info *out, size_t max, size_t *n)
{
	struct cl_dev *devs;
	size_t count;
	enum rx_status st;

	if (!n || (max && !out))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_cl_list: NULL output");
	*n = 0;
	if ((st = enumerate(ctx, &devs, &count)) != RX_OK)
		return st;
	for (size_t i = 0; i < count && i < max; i++)
		out[i] = devs[i].info;
	*n = count;
	free(devs);
	return RX_OK;
}

static void cl_release(struct rx_ctx *ctx)
{
	struct rx_cl *cl = ctx->cl;

	if (!cl)
		return;
	for (size_t i = 0; i < cl->n_progs; i++) {
		clReleaseProgram(cl->progs[i].prog);
		free(cl->progs[i].name);
		free(cl->progs[i].options);
	}
	free(cl->progs);
	if (cl->queue)
		clReleaseCommandQueue(cl->queue);
	if (cl->context)
		clReleaseContext(cl->context);
	free(cl);
	ctx->cl = NULL;
	ctx->cl_release = NULL;
}

enum rx_status rx_cl_get(struct rx_ctx *ctx, struct rx_cl **out)
{
	struct cl_dev *devs = NULL;
	struct rx_cl *cl = NULL;
	size_t n = 0, pick = 0;
	cl_context_properties props[3];
	enum rx_status st;
	cl_int err;

	if (!ctx || !out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_cl_get: NULL argument");
	if (ctx->cl) {
		*out = ctx->cl;
		return RX_OK;
	}
	*out = NULL;
	if ((st = enumerate(ctx, &devs, &n)) != RX_OK)
		goto fail;
	if ((st = choose(ctx, devs, n, &pick)) != RX_OK)
		goto fail;
	cl = rx_alloc_array(1, sizeof(*cl));
	if (!cl) {
		st = rx_error(ctx, RX_ERR_NOMEM, "OpenCL context: out of memory");
		goto fail;
	}
	cl->platform = devs[pick].platform;
	cl->device = devs[pick].device;
	cl->info = devs[pick].info;
	props[0] = CL_CONTEXT_PLATFORM;
	props[1] = (cl_context_properties)cl->platform;
	props[2] = 0;
	cl->context = clCreateContext(props, 1, &cl->device, NULL, NULL, &err);
	if (err != CL_SUCCESS) {
		st = rx_cl_error(ctx, "clCreateContext", err);
		goto fail;
	}
	cl->queue = clCreateCommandQueue(cl->context, cl->device, 0, &err);
	if (err != CL_SUCCESS) {
		st = rx_cl_error(ctx, "clCreateCommandQueue", err);
		goto fail;
	}
	free(devs);
	ctx->cl = cl;
	ctx->cl_release = cl_release;
	*out = cl;
	return RX_OK;
fail:
	if (cl) {
		if (cl->context)
			clReleaseContext(cl->context);
		free(cl);
	}
	free(devs);
	return st;
}

cl_context rx_cl_context(const struct rx_cl *cl)
{
	return cl->context;
}

cl_device_id rx_cl_device(const struct rx_cl *cl)
{
	return cl->device;
}

cl_command_queue rx_cl_queue(const struct rx_cl *cl)
{
	return cl->queue;
}

const struct rx_cl_device_info *rx_cl_info(const struct rx_cl *cl)
{
	return &cl->info;
}

/* After a failed clBuildProgram: the status message gets the call, program,
 * options and as much of the log as fits; stderr gets the whole log. */
static enum rx_status build_failed(struct rx_ctx *ctx, struct rx_cl *cl, cl_program prog,
                                   const char *label, const char *options, cl_int build_err)
{
	const char *more = " [log cut; full log on stderr]";
	size_t size = 0, len, room;
	char *log = NULL;
	cl_int err;

	err = clGetProgramBuildInfo(prog, cl->device, CL_PROGRAM_BUILD_LOG, 0, NULL, &size);
	if (err == CL_SUCCESS && (log = rx_alloc_array(size + 1, 1)) != NULL)
		err = clGetProgramBuildInfo(prog, cl->device, CL_PROGRAM_BUILD_LOG, size, log,
		                            NULL);
	rx_cl_error(ctx, "clBuildProgram", build_err);
	append_msg(ctx, "; program '%s', options '%s'", label, options);
	if (err != CL_SUCCESS || !log) {
		append_msg(ctx, "; no build log (%s)", rx_cl_errname(err));
		goto out;
	}
	fprintf(stderr, "retex: OpenCL build of '%s' (options '%s') on %s failed; log:\n%s\n",
	        label, options, cl->info.name, log);
	len = strlen(ctx->msg);
	room = sizeof(ctx->msg) - len - 1;
	if (strlen(log) + 16 <= room) {
		append_msg(ctx, "; build log:\n%s", log);
	} else if (room > strlen(more) + 16) {
		log[room - strlen(more) - 16] = '\0';
		append_msg(ctx, "; build log:\n%s%s", log, more);
	}
out:
	free(log);
	return RX_ERR_OPENCL;
}

static enum rx_status build(struct rx_ctx *ctx, struct rx_cl *cl, const char *label,
                            const char *src, const char *options, cl_program *out)
{
	cl_program prog;
	cl_int err;

	prog = clCreateProgramWithSource(cl->context, 1, &src, NULL, &err);
	if (err != CL_SUCCESS)
		return rx_cl_error(ctx, "clCreateProgramWithSource", err);
	err = clBuildProgram(prog, 1, &cl->device, options, NULL, NULL);
	if (err != CL_SUCCESS) {
		build_failed(ctx, cl, prog, label, options, err);
		clReleaseProgram(prog);
		return RX_ERR_OPENCL;
	}
	*out = prog;
	return RX_OK;
}

enum rx_status rx_cl_program_source(struct rx_ctx *ctx, const char *label, const char *src,
                                    const char *options, cl_program *out)
{
	struct rx_cl *cl;
	enum rx_status st;

	if (!ctx || !src || !out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_cl_program_source: NULL argument");
	*out = NULL;
	if ((st = rx_cl_get(ctx, &cl)) != RX_OK)
		return st;
	return build(ctx, cl, label ? label : "(source)", src, options ? options : "", out);
}

enum rx_status rx_cl_program(struct rx_ctx *ctx, const char *name, const char *options,
                             cl_program *out)
{
	const struct rx_embedded *file;
	struct rx_cl_prog *grown, *slot;
	struct rx_cl *cl;
	cl_program prog = NULL;
	enum rx_status st;

	if (!ctx || !name || !out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_cl_program: NULL argument");
	*out = NULL;
	if (!options)
		options = "";
	if ((st = rx_cl_get(ctx, &cl)) != RX_OK)
		return st;
	for (size_t i = 0; i < cl->n_progs; i++)
		if (!strcmp(cl->progs[i].name, name) && !strcmp(cl->progs[i].options, options)) {
			*out = cl->progs[i].prog;
			return RX_OK;
		}
	file = rx_embedded_find(rx_kernels, name);
	if (!file)
		return rx_error(ctx, RX_ERR_INTERNAL, "no embedded kernel file '%s.cl'", name);
	if (cl->n_progs == cl->cap_progs) {
		size_t cap = cl->cap_progs ? 2 * cl->cap_progs : 8;
		grown = rx_realloc_array(cl->progs, cap, sizeof(*grown));
		if (!grown)
			return rx_error(ctx, RX_ERR_NOMEM, "OpenCL program cache: out of memory");
		cl->progs = grown;
		cl->cap_progs = cap;
	}
	if ((st = build(ctx, cl, name, (const char *)file->data, options, &prog)) != RX_OK)
		return st;
	slot = &cl->progs[cl->n_progs];
	slot->name = rx_strdup(name);
	slot->options = rx_strdup(options);
	if (!slot->name || !slot->options) {
		free(slot->name);
		free(slot->options);
		clReleaseProgram(prog);
		return rx_error(ctx, RX_ERR_NOMEM, "OpenCL program cache: out of memory");
	}
	slot->prog = prog;
	cl->n_progs++;
	*out = prog;
	return RX_OK;
}

enum rx_status rx_cl_kernel(struct rx_ctx *ctx, cl_program prog, const char *kernel_name,
                            cl_kernel *out)
{
	char call[160];
	cl_int err;

	if (!prog || !kernel_name || !out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_cl_kernel: NULL argument");
	*out = clCreateKernel(prog, kernel_name, &err);
	if (err != CL_SUCCESS) {
		*out = NULL;
		snprintf(call, sizeof(call), "clCreateKernel(%s)", kernel_name);
		return rx_cl_error(ctx, call, err);
	}
	return RX_OK;
}
