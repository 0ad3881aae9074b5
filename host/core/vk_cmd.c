/* Vulkan helpers on an open device (core/vk.h): shader modules from the
 * embedded SPIR-V, host-visible buffers, one-shot submissions. */
#include <stdio.h>
#include <string.h>

#include "core/embed.h"
#include "core/vk.h"
#include "core/vk_impl.h"

enum rx_status rx_vk_shader(struct rx_ctx *ctx, const char *name, VkShaderModule *out)
{
	VkShaderModuleCreateInfo ci = {.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
	const struct rx_embedded *file;
	struct rx_vk *vk;
	enum rx_status st;
	char call[160];
	VkResult r;

	if (!name || !out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_vk_shader: NULL argument");
	*out = VK_NULL_HANDLE;
	if ((st = rx_vk_get(ctx, &vk)) != RX_OK)
		return st;
	file = rx_embedded_find(rx_shaders, name);
	if (!file)
		return rx_error(ctx, RX_ERR_INTERNAL, "no embedded shader '%s'", name);
	if (file->size == 0 || file->size % 4)
		return rx_error(ctx, RX_ERR_INTERNAL, "shader '%s': %lu bytes is not SPIR-V", name,
		                file->size);
	ci.codeSize = file->size;
	ci.pCode = (const uint32_t *)(const void *)file->data; /* embed aligns to 4 */
	if ((r = vkCreateShaderModule(vk->device, &ci, NULL, out)) != VK_SUCCESS) {
		snprintf(call, sizeof(call), "vkCreateShaderModule(%s)", name);
		return rx_vk_error(ctx, call, r);
	}
	return RX_OK;
}

enum rx_status rx_vk_buffer_alloc(struct rx_ctx *ctx, VkDeviceSize size, VkBufferUsageFlags usage,
                                  struct rx_vk_buffer *out)
{
	const VkMemoryPropertyFlags want =
	        VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
	VkBufferCreateInfo bci = {.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
	VkMemoryAllocateInfo mai = {.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
	VkPhysicalDeviceMemoryProperties mp;
	VkMemoryRequirements req;
	struct rx_vk *vk;
	enum rx_status st;
	VkResult r;

	if (!out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_vk_buffer_alloc: NULL output");
	memset(out, 0, sizeof(*out));
	if (size == 0)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_vk_buffer_alloc: size 0");
	if ((st = rx_vk_get(ctx, &vk)) != RX_OK)
		return st;
	bci.size = size;
	bci.usage = usage;
	bci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
	if ((r = vkCreateBuffer(vk->device, &bci, NULL, &out->buf)) != VK_SUCCESS) {
		st = rx_vk_error(ctx, "vkCreateBuffer", r);
		goto fail;
	}
	vkGetBufferMemoryRequirements(vk->device, out->buf, &req);
	vkGetPhysicalDeviceMemoryProperties(vk->physical, &mp);
	mai.memoryTypeIndex = UINT32_MAX;
	for (uint32_t i = 0; i < mp.memoryTypeCount; i++)
		if ((req.memoryTypeBits & (1u << i)) &&
		    (mp.memoryTypes[i].propertyFlags & want) == want) {
			mai.memoryTypeIndex = i;
			break;
		}
	if (mai.memoryTypeIndex == UINT32_MAX) {
		st = rx_error(ctx, RX_ERR_UNSUPPORTED,
		              "Vulkan device has no host-visible coherent memory for buffers");
		goto fail;
	}
	mai.allocationSize = req.size;
	if ((r = vkAllocateMemory(vk->device, &mai, NULL, &out->mem)) != VK_SUCCESS) {
		st = rx_vk_error(ctx, "vkAllocateMemory", r);
		goto fail;
	}
	if ((r = vkBindBufferMemory(vk->device, out->buf, out->mem, 0)) != VK_SUCCESS) {
		st = rx_vk_error(ctx, "vkBindBufferMemory", r);
		goto fail;
	}
	if ((r = vkMapMemory(vk->device, out->mem, 0, VK_WHOLE_SIZE, 0, &out->map)) != VK_SUCCESS) {
		st = rx_vk_error(ctx, "vkMapMemory", r);
		goto fail;
	}
	out->size = size;
	return RX_OK;
fail:
	rx_vk_buffer_free(vk, out);
	return st;
}

void rx_vk_buffer_free(struct rx_vk *vk, struct rx_vk_buffer *b)
{
	if (!vk || !b)
		return;
	if (b->map)
		vkUnmapMemory(vk->device, b->mem);
	if (b->buf)
		vkDestroyBuffer(vk->device, b->buf, NULL);
	if (b->mem)
		vkFreeMemory(vk->device, b->mem, NULL);
	memset(b, 0, sizeof(*b));
}

enum rx_status rx_vk_submit(struct rx_ctx *ctx, void (*record)(VkCommandBuffer cmd, void *arg),
                            void *arg)
{
	VkCommandBufferAllocateInfo cai = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
	VkCommandBufferBeginInfo cbi = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
	VkFenceCreateInfo fci = {.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
	VkSubmitInfo si = {.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO};
	VkCommandBuffer cmd = VK_NULL_HANDLE;
	VkFence fence = VK_NULL_HANDLE;
	struct rx_vk *vk;
	enum rx_status st;
	VkResult r;

	if (!record)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_vk_submit: NULL record function");
	if ((st = rx_vk_get(ctx, &vk)) != RX_OK)
		return st;
	cai.commandPool = vk->pool;
	cai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
	cai.commandBufferCount = 1;
	if ((r = vkAllocateCommandBuffers(vk->device, &cai, &cmd)) != VK_SUCCESS) {
		cmd = VK_NULL_HANDLE;
		st = rx_vk_error(ctx, "vkAllocateCommandBuffers", r);
		goto done;
	}
	cbi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
	if ((r = vkBeginCommandBuffer(cmd, &cbi)) != VK_SUCCESS) {
		st = rx_vk_error(ctx, "vkBeginCommandBuffer", r);
		goto done;
	}
	record(cmd, arg);
	if ((r = vkEndCommandBuffer(cmd)) != VK_SUCCESS) {
		st = rx_vk_error(ctx, "vkEndCommandBuffer", r);
		goto done;
	}
	if ((r = vkCreateFence(vk->device, &fci, NULL, &fence)) != VK_SUCCESS) {
		fence = VK_NULL_HANDLE;
		st = rx_vk_error(ctx, "vkCreateFence", r);
		goto done;
	}
	si.commandBufferCount = 1;
	si.pCommandBuffers = &cmd;
	if ((r = vkQueueSubmit(vk->queue, 1, &si, fence)) != VK_SUCCESS) {
		st = rx_vk_error(ctx, "vkQueueSubmit", r);
		goto done;
	}
	if ((r = vkWaitForFences(vk->device, 1, &fence, VK_TRUE, UINT64_MAX)) != VK_SUCCESS)
		st = rx_vk_error(ctx, "vkWaitForFences", r);
done:
	if (fence)
		vkDestroyFence(vk->device, fence, NULL);
	if (cmd)
		vkFreeCommandBuffers(vk->device, vk->pool, 1, &cmd);
	return st;
}
