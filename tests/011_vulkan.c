/* Vulkan: the device opens (with validation when asked and installed), every
 * embedded shader makes a module, a buffer round trip through the queue, and
 * the validation layer stays silent. */
#include <stdlib.h>
#include <string.h>

#include "core/embed.h"
#include "core/vk.h"
#include "rxtest.h"

#define N_WORDS 4096

struct copy_arg {
	VkBuffer a, b;
};

/* b = a, then the second half of b = 0xdeadbeef, then make b host-readable. */
static void record_copy(VkCommandBuffer cmd, void *arg)
{
	struct copy_arg *c = arg;
	VkBufferCopy region = {0, 0, N_WORDS * 4};
	VkBufferMemoryBarrier mb = {.sType = VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};

	vkCmdCopyBuffer(cmd, c->a, c->b, 1, &region);
	mb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
	mb.dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
	mb.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
	mb.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
	mb.buffer = c->b;
	mb.size = VK_WHOLE_SIZE;
	vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0,
	                     0, NULL, 1, &mb, 0, NULL);
	vkCmdFillBuffer(cmd, c->b, N_WORDS * 2, N_WORDS * 2, 0xdeadbeefu);
	mb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
	vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0,
	                     NULL, 1, &mb, 0, NULL);
}

static int layer_installed(void)
{
	VkLayerProperties props[64];
	uint32_t n = 64;
	int found = 0;

	if (vkEnumerateInstanceLayerProperties(&n, props) < 0)
		return 0;
	for (uint32_t i = 0; i < n; i++)
		found |= !strcmp(props[i].layerName, "VK_LAYER_KHRONOS_validation");
	return found;
}

int main(void)
{
	struct rx_vk_device_info devs[16];
	struct rx_ctx *ctx = NULL;
	struct rx_vk *vk = NULL;
	struct rx_vk_buffer a, b, z;
	struct copy_arg copy;
	const char *want = getenv("RETEX_VK_VALIDATION");
	VkShaderModule mod;
	size_t n = 0;
	enum rx_status st;
	int bad = 0;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	st = rx_vk_list(ctx, devs, 16, &n);
	if ((st == RX_ERR_NO_DEVICE || (st == RX_OK && n == 0)) && !getenv("RETEX_VK_DEVICE")) {
		fprintf(stderr, "no Vulkan driver or device: %s\n", rx_ctx_errmsg(ctx));
		rx_ctx_destroy(ctx);
		RXT_SKIP("vulkan: no ICD or device");
	}
	RXT_OK(ctx, st);
	for (size_t i = 0; i < n && i < 16; i++)
		fprintf(stderr, "vulkan [%d] %s | type %d | API %u.%u.%u\n", devs[i].index,
		        devs[i].name, (int)devs[i].type, VK_API_VERSION_MAJOR(devs[i].api_version),
		        VK_API_VERSION_MINOR(devs[i].api_version),
		        VK_API_VERSION_PATCH(devs[i].api_version));
	RXT_OK(ctx, rx_vk_get(ctx, &vk));
	RXT_REQUIRE(vk != NULL, "device: %s", rx_ctx_errmsg(ctx));
	fprintf(stderr, "chosen: [%d] %s, queue family %u, validation %s\n", rx_vk_info(vk)->index,
	        rx_vk_info(vk)->name, rx_vk_queue_family(vk),
	        rx_vk_validation_enabled(vk) ? "on" : "off");
	if (want && !strcmp(want, "1") && layer_installed())
		RXT_CHECK(rx_vk_validation_enabled(vk), "validation asked for and installed");
	else
		fprintf(stderr, "validation not required (RETEX_VK_VALIDATION=%s, layer %s)\n",
		        want ? want : "", layer_installed() ? "installed" : "missing");
	RXT_CHECK(rx_vk_instance(vk) && rx_vk_physical(vk) && rx_vk_device(vk) && rx_vk_queue(vk),
	          "handles");

	for (const struct rx_embedded *const *s = rx_shaders; *s; s++) {
		st = rx_vk_shader(ctx, (*s)->name, &mod);
		RXT_CHECK(st == RX_OK, "shader %s: %s", (*s)->name, rx_ctx_errmsg(ctx));
		if (st == RX_OK) {
			fprintf(stderr, "module %s\n", (*s)->name);
			vkDestroyShaderModule(rx_vk_device(vk), mod, NULL);
		}
	}
	RXT_CHECK(rx_vk_shader(ctx, "no_such.comp", &mod) != RX_OK, "unknown shader");

	const VkBufferUsageFlags use =
	        VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
	RXT_OK(ctx, rx_vk_buffer_alloc(ctx, N_WORDS * 4, use, &a));
	RXT_OK(ctx, rx_vk_buffer_alloc(ctx, N_WORDS * 4, use, &b));
	RXT_CHECK(rx_vk_buffer_alloc(ctx, 0, use, &z) == RX_ERR_INVALID_ARG, "size 0 refused");
	if (a.map && b.map) {
		for (uint32_t i = 0; i < N_WORDS; i++)
			((uint32_t *)a.map)[i] = i * 2654435761u;
		memset(b.map, 0, N_WORDS * 4);
		copy.a = a.buf;
		copy.b = b.buf;
		RXT_OK(ctx, rx_vk_submit(ctx, record_copy, &copy));
		for (uint32_t i = 0; i < N_WORDS; i++) {
			uint32_t expect = i < N_WORDS / 2 ? i * 2654435761u : 0xdeadbeefu;
			bad += ((uint32_t *)b.map)[i] != expect;
		}
		RXT_CHECK(bad == 0, "round trip: %d words wrong", bad);
	}
	rx_vk_buffer_free(vk, &a);
	rx_vk_buffer_free(vk, &b);
	RXT_CHECK(rx_vk_validation_count(vk) == 0, "validation messages: %lu",
	          rx_vk_validation_count(vk));
	rx_ctx_destroy(ctx);

	/* The count is not vacuous: in another context, a deliberate misuse (a
	 * buffer with no usage bits) is reported and counted. */
	if (want && !strcmp(want, "1") && layer_installed()) {
		VkBufferCreateInfo bci = {.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
		VkBuffer buf = VK_NULL_HANDLE;
		RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
		RXT_OK(ctx, rx_vk_get(ctx, &vk));
		if (vk) {
			bci.size = 64;
			fprintf(stderr, "expect one validation error next:\n");
			if (vkCreateBuffer(rx_vk_device(vk), &bci, NULL, &buf) == VK_SUCCESS)
				vkDestroyBuffer(rx_vk_device(vk), buf, NULL);
			RXT_CHECK(rx_vk_validation_count(vk) >= 1, "misuse counted: %lu",
			          rx_vk_validation_count(vk));
		}
		rx_ctx_destroy(ctx);
	}
	return rxt_done();
}
