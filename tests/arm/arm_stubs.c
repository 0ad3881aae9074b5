/* What the Arm kernel test (arm_kernels.c) links but never calls: the
 * objects it takes from the library (core, the CPU registration, the
 * spline's rows, the geodesic sweep) name the OpenCL and Vulkan devices,
 * LAPACK and cJSON, none of which is cross-built. Each stands in as "not in
 * this program": a device does not open, a solve is unsupported. */
#include <stddef.h>

#include "core/cl.h"
#include "core/vk.h"
#include "geodesic/geodesic_impl.h"
#include "tps/tps_impl.h"

enum rx_status rx_cl_get(struct rx_ctx *ctx, struct rx_cl **out)
{
	(void)out;
	return rx_error(ctx, RX_ERR_NO_DEVICE, "opencl: not in the Arm kernel test");
}

enum rx_status rx_vk_get(struct rx_ctx *ctx, struct rx_vk **out)
{
	(void)out;
	return rx_error(ctx, RX_ERR_NO_DEVICE, "vulkan: not in the Arm kernel test");
}

static enum rx_status geo_none(struct rx_geodesic *g)
{
	return rx_error(g->ctx, RX_ERR_NO_DEVICE, "geodesic opencl: not in the Arm kernel test");
}

static void geo_fini(struct rx_geodesic *g)
{
	(void)g;
}

const struct rx_geodesic_ops rx_geodesic_cl_ops = {"opencl", geo_none, NULL, geo_fini};
const struct rx_geodesic_ops rx_geodesic_cl_tiles_ops = {"opencl-tiles", geo_none, NULL, geo_fini};

static enum rx_status tps_none(struct rx_tps *t)
{
	return rx_error(t->ctx, RX_ERR_NO_DEVICE, "tps opencl: not in the Arm kernel test");
}

static void tps_fini(struct rx_tps *t)
{
	(void)t;
}

const struct rx_tps_ops rx_tps_cl_ops = {"opencl", tps_none, NULL, NULL, tps_fini};

enum rx_status rx_tps_system_create(struct rx_ctx *ctx, int n, const double *c_r,
                                    const float *gamma_nn, double lambda_rel,
                                    struct rx_tps_system **out)
{
	(void)n, (void)c_r, (void)gamma_nn, (void)lambda_rel;
	*out = NULL;
	return rx_error(ctx, RX_ERR_UNSUPPORTED, "tps solve: no LAPACK in the Arm kernel test");
}

void rx_tps_system_destroy(struct rx_tps_system *s)
{
	(void)s; /* none is ever made here */
}

enum rx_status rx_tps_solve_model(struct rx_tps *t, const struct rx_tps_system *s,
                                  const double *c_f, struct rx_tps_info *info)
{
	(void)s, (void)c_f, (void)info;
	return rx_error(t->ctx, RX_ERR_UNSUPPORTED, "tps solve: no LAPACK in the Arm kernel test");
}

/* LAPACK's QR (register_tps.c's basis): an illegal-argument code. */
int LAPACKE_dgeqrf(int layout, int m, int n, double *a, int lda, double *tau)
{
	(void)layout, (void)m, (void)n, (void)a, (void)lda, (void)tau;
	return -1;
}

/* cJSON's allocator hooks (ctx.c): there is no JSON here. */
void cJSON_InitHooks(void *hooks)
{
	(void)hooks;
}
