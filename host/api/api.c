/* The public API's small calls: version, freeing, device listing. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/cl.h"
#include "core/vk.h"

const char *rx_version(void)
{
	return RETEX_VERSION;
}

void rx_free(void *p)
{
	free(p);
}

#define LIST_MAX 64 /* devices asked of a driver at once; more are counted */

static enum rx_status list_cl(struct rx_ctx *ctx, struct rx_device_info *out, size_t max, size_t *n)
{
	struct rx_cl_device_info *info = rx_alloc_array(LIST_MAX, sizeof(*info));
	enum rx_status st;

	if (!info)
		return rx_error(ctx, RX_ERR_NOMEM, "devices: out of memory");
	if ((st = rx_cl_list(ctx, info, LIST_MAX, n)) == RX_OK)
		for (size_t i = 0; i < *n && i < max && i < LIST_MAX; i++) {
			out[i] = (struct rx_device_info){RX_IMPL_OPENCL, info[i].index, "",
			                                 info[i].is_gpu, info[i].is_cpu};
			snprintf(out[i].name, sizeof(out[i].name), "%.120s: %.120s",
			         info[i].platform, info[i].name);
		}
	free(info);
	return st;
}

static enum rx_status list_vk(struct rx_ctx *ctx, struct rx_device_info *out, size_t max, size_t *n)
{
	struct rx_vk_device_info *info = rx_alloc_array(LIST_MAX, sizeof(*info));
	enum rx_status st;

	if (!info)
		return rx_error(ctx, RX_ERR_NOMEM, "devices: out of memory");
	if ((st = rx_vk_list(ctx, info, LIST_MAX, n)) == RX_OK)
		for (size_t i = 0; i < *n && i < max && i < LIST_MAX; i++) {
			VkPhysicalDeviceType t = info[i].type;
			out[i] = (struct rx_device_info){
			        RX_IMPL_VULKAN, info[i].index, "",
			        t == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU ||
			                t == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU,
			        t == VK_PHYSICAL_DEVICE_TYPE_CPU};
			snprintf(out[i].name, sizeof(out[i].name), "%s", info[i].name);
		}
	free(info);
	return st;
}

enum rx_status rx_device_list(struct rx_ctx *ctx, enum rx_impl impl, struct rx_device_info *out,
                              size_t max, size_t *n)
{
	if (!ctx || !n || (max && !out))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_device_list: NULL argument");
	*n = 0;
	if (impl == RX_IMPL_OPENCL)
		return list_cl(ctx, out, max, n);
	if (impl == RX_IMPL_VULKAN)
		return list_vk(ctx, out, max, n);
	return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_device_list: %s has no devices to list",
	                rx_impl_name(impl));
}
