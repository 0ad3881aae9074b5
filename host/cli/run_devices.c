/* retex run's choice of renderer and the CPU part of report.json's
 * devices (cli.h). */
#include <stdio.h>

#include <cjson/cJSON.h>

#include "cli/cli.h"
#include "core/simd.h"
#include "core/vk.h"

enum rx_impl rx_cli_run_renderer(struct rx_ctx *ctx, enum rx_impl asked, int autopick,
                                 struct cJSON *warn, const char **why)
{
	struct rx_vk *vk = NULL;
	/* --render cpu opens no Vulkan device. */
	const int have = (autopick || asked == RX_IMPL_VULKAN) && rx_vk_get(ctx, &vk) == RX_OK;
	char w[1024];

	/* auto: a Vulkan device that is a CPU (lavapipe) rasterises slower than
	 * the CPU renderer (bench render: 20.3 vs 7.4 ms a frame on an AVX2
	 * EPYC, docs/render.md), and with none the CPU renders too: Vulkan
	 * only on a GPU. Both give the same picture to test 500's tolerance. */
	if (autopick) {
		*why = !have ? "auto: no Vulkan device"
		       : rx_vk_info(vk)->type == VK_PHYSICAL_DEVICE_TYPE_CPU
		               ? "auto: the Vulkan device is a CPU device, the CPU raster is faster"
		               : "auto: a Vulkan GPU";
		rx_ctx_clear_error(ctx);
		return have && rx_vk_info(vk)->type != VK_PHYSICAL_DEVICE_TYPE_CPU ? RX_IMPL_VULKAN
		                                                                   : RX_IMPL_CPU;
	}
	*why = "given (--render)";
	if (asked != RX_IMPL_VULKAN || have)
		return asked;
	snprintf(w, sizeof(w), "no Vulkan device (%s): rendered on the CPU", rx_ctx_errmsg(ctx));
	cJSON_AddItemToArray(warn, cJSON_CreateString(w));
	rx_ctx_clear_error(ctx);
	return RX_IMPL_CPU;
}

void rx_cli_report_cpu(struct rx_ctx *ctx, struct cJSON *devices)
{
	char cpu[128];

	rx_simd_cpu_model(cpu, sizeof(cpu));
	cJSON_AddStringToObject(devices, "cpu", cpu);
	cJSON_AddStringToObject(devices, "simd", rx_simd_name(rx_ctx_simd(ctx)));
}
