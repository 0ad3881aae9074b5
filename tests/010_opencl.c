/* OpenCL: device list, the chosen device, every embedded kernel builds on it,
 * RETEX_CL_DEVICE selection, and build-failure messages. */
#include <stdlib.h>
#include <string.h>

#include "core/cl.h"
#include "core/embed.h"
#include "rxtest.h"

/* Opens the device in a fresh context with RETEX_CL_DEVICE=sel. */
static enum rx_status open_with(const char *sel, struct rx_ctx **ctx, struct rx_cl **cl)
{
	if (rx_ctx_create(ctx) != RX_OK)
		return RX_ERR_NOMEM;
	setenv("RETEX_CL_DEVICE", sel, 1);
	return rx_cl_get(*ctx, cl);
}

int main(void)
{
	struct rx_cl_device_info devs[16];
	struct rx_ctx *ctx = NULL, *c2 = NULL;
	struct rx_cl *cl = NULL, *cl2 = NULL;
	cl_program prog, again;
	size_t n = 0;
	enum rx_status st;

	unsetenv("RETEX_CL_DEVICE");
	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	RXT_OK(ctx, rx_cl_list(ctx, devs, 16, &n));
	RXT_REQUIRE(n > 0, "no OpenCL device: %s", rx_ctx_errmsg(ctx));
	for (size_t i = 0; i < n && i < 16; i++)
		fprintf(stderr, "opencl [%d] %s: %s | %s | %s | %u CUs | %llu MiB | fp64 %s\n",
		        devs[i].index, devs[i].platform, devs[i].name, devs[i].version,
		        devs[i].is_gpu   ? "GPU"
		        : devs[i].is_cpu ? "CPU"
		                         : "other",
		        devs[i].compute_units, devs[i].global_mem >> 20,
		        devs[i].has_fp64 ? "yes" : "no");

	RXT_OK(ctx, rx_cl_get(ctx, &cl));
	RXT_REQUIRE(cl != NULL, "device");
	fprintf(stderr, "chosen: [%d] %s\n", rx_cl_info(cl)->index, rx_cl_info(cl)->name);
	RXT_CHECK(rx_cl_context(cl) && rx_cl_queue(cl) && rx_cl_device(cl), "handles");
	for (const struct rx_embedded *const *k = rx_kernels; *k; k++) {
		st = rx_cl_program(ctx, (*k)->name, "", &prog);
		RXT_CHECK(st == RX_OK, "kernel %s: %s", (*k)->name, rx_ctx_errmsg(ctx));
		if (st != RX_OK)
			continue;
		fprintf(stderr, "built %s.cl\n", (*k)->name);
		RXT_OK(ctx, rx_cl_program(ctx, (*k)->name, "", &again));
		RXT_CHECK(again == prog, "%s: second build comes from the cache", (*k)->name);
		RXT_OK(ctx, rx_cl_program(ctx, (*k)->name, "-DRX_TEST_OPTION=1", &again));
		RXT_CHECK(again != prog, "%s: other options, other program", (*k)->name);
	}
	RXT_CHECK(rx_cl_program(ctx, "no_such_kernel", "", &prog) != RX_OK, "unknown kernel");

	/* A broken source: RX_ERR_OPENCL with the call, options and log. */
	st = rx_cl_program_source(ctx, "broken", "__kernel void k(__global int *a) { a[0] = b; }",
	                          "-DRX_BROKEN=1", &prog);
	RXT_CHECK(st == RX_ERR_OPENCL, "broken source -> %s", rx_status_str(st));
	RXT_CHECK(strstr(rx_ctx_errmsg(ctx), "clBuildProgram") != NULL, "call named: %s",
	          rx_ctx_errmsg(ctx));
	RXT_CHECK(strstr(rx_ctx_errmsg(ctx), "CL_BUILD_PROGRAM_FAILURE") != NULL, "error named: %s",
	          rx_ctx_errmsg(ctx));
	RXT_CHECK(strstr(rx_ctx_errmsg(ctx), "-DRX_BROKEN=1") != NULL, "options: %s",
	          rx_ctx_errmsg(ctx));
	RXT_CHECK(strstr(rx_ctx_errmsg(ctx), "build log:") != NULL &&
	                  strstr(rx_ctx_errmsg(ctx), "'b'") != NULL,
	          "log names the undeclared identifier: %s", rx_ctx_errmsg(ctx));
	RXT_CHECK(strstr(rx_ctx_errplace(ctx), "core/cl.c") != NULL, "place %s",
	          rx_ctx_errplace(ctx));
	rx_ctx_destroy(ctx);

	/* Selection by index and by substring, each in a fresh context. */
	st = open_with("0", &c2, &cl2);
	RXT_CHECK(st == RX_OK && rx_cl_info(cl2)->index == 0, "index 0: %s", rx_ctx_errmsg(c2));
	rx_ctx_destroy(c2);
	st = open_with("PThread", &c2, &cl2);
	{
		int any = 0;
		for (size_t i = 0; i < n && i < 16; i++)
			any |= strstr(devs[i].name, "pthread") != NULL;
		if (any)
			RXT_CHECK(st == RX_OK && strstr(rx_cl_info(cl2)->name, "pthread"),
			          "substring 'PThread': %s", rx_ctx_errmsg(c2));
		else
			fprintf(stderr, "no pthread device here: substring check skipped\n");
	}
	rx_ctx_destroy(c2);
	st = open_with("no-such-device-xyz", &c2, &cl2);
	RXT_CHECK(st == RX_ERR_NO_DEVICE, "nonsense selection -> %s", rx_status_str(st));
	RXT_CHECK(strstr(rx_ctx_errmsg(c2), devs[0].name) != NULL, "message lists devices: %s",
	          rx_ctx_errmsg(c2));
	fprintf(stderr, "nonsense selection says: %s\n", rx_ctx_errmsg(c2));
	rx_ctx_destroy(c2);
	{
		char idx[32];
		snprintf(idx, sizeof(idx), "%zu", n);
		st = open_with(idx, &c2, &cl2);
		RXT_CHECK(st == RX_ERR_NO_DEVICE, "index %s past the end -> %s", idx,
		          rx_status_str(st));
		rx_ctx_destroy(c2);
	}
	unsetenv("RETEX_CL_DEVICE");
	return rxt_done();
}
