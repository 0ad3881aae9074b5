/* Compute programs: the descriptor-set layout, pipeline layout, pool, set and
 * pipelines that every compute stage needs, made one way. */
#include <stdio.h>
#include <string.h>

#include "core/vk.h"

static enum rx_status make_pipe(struct rx_ctx *ctx, VkDevice dev, VkPipelineLayout layout,
                                const char *name, VkPipeline *out)
{
	VkComputePipelineCreateInfo cpi = {.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
	VkShaderModule module = VK_NULL_HANDLE;
	enum rx_status st;
	char call[96];
	VkResult r;

	if ((st = rx_vk_shader(ctx, name, &module)) != RX_OK)
		return st;
	cpi.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
	cpi.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
	cpi.stage.module = module;
	cpi.stage.pName = "main";
	cpi.layout = layout;
	r = vkCreateComputePipelines(dev, VK_NULL_HANDLE, 1, &cpi, NULL, out);
	if (r != VK_SUCCESS) {
		*out = VK_NULL_HANDLE;
		snprintf(call, sizeof(call), "vkCreateComputePipelines(%s)", name);
		st = rx_vk_error(ctx, call, r);
	}
	vkDestroyShaderModule(dev, module, NULL);
	return st;
}

enum rx_status rx_vk_compute_create(struct rx_ctx *ctx, const char *const *shaders,
                                    uint32_t n_shaders, uint32_t n_bindings, uint32_t push_bytes,
                                    struct rx_vk_compute *out)
{
	VkDescriptorSetLayoutBinding b[RX_VK_COMPUTE_MAX_BINDINGS];
	VkDescriptorSetLayoutCreateInfo dli = {
	        .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
	VkPushConstantRange range = {VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes};
	VkPipelineLayoutCreateInfo pli = {.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
	VkDescriptorPoolSize ps = {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, n_bindings};
	VkDescriptorPoolCreateInfo dpi = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
	VkDescriptorSetAllocateInfo dai = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
	struct rx_vk *vk;
	enum rx_status st;
	VkDevice dev;
	VkResult r;

	memset(out, 0, sizeof(*out));
	if (n_shaders < 1 || n_shaders > RX_VK_COMPUTE_MAX_PIPES || n_bindings < 1 ||
	    n_bindings > RX_VK_COMPUTE_MAX_BINDINGS)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "vulkan compute: %u shaders, %u bindings",
		                n_shaders, n_bindings);
	if ((st = rx_vk_get(ctx, &vk)) != RX_OK)
		return st;
	dev = rx_vk_device(vk);
	out->vk = vk;
	out->n_bindings = n_bindings;
	memset(b, 0, sizeof(b));
	for (uint32_t i = 0; i < n_bindings; i++) {
		b[i].binding = i;
		b[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
		b[i].descriptorCount = 1;
		b[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
	}
	dli.bindingCount = n_bindings;
	dli.pBindings = b;
	if ((r = vkCreateDescriptorSetLayout(dev, &dli, NULL, &out->set_layout)) != VK_SUCCESS) {
		st = rx_vk_error(ctx, "vkCreateDescriptorSetLayout", r);
		goto fail;
	}
	pli.setLayoutCount = 1;
	pli.pSetLayouts = &out->set_layout;
	pli.pushConstantRangeCount = push_bytes ? 1 : 0;
	pli.pPushConstantRanges = &range;
	if ((r = vkCreatePipelineLayout(dev, &pli, NULL, &out->layout)) != VK_SUCCESS) {
		st = rx_vk_error(ctx, "vkCreatePipelineLayout", r);
		goto fail;
	}
	dpi.maxSets = 1;
	dpi.poolSizeCount = 1;
	dpi.pPoolSizes = &ps;
	if ((r = vkCreateDescriptorPool(dev, &dpi, NULL, &out->pool)) != VK_SUCCESS) {
		st = rx_vk_error(ctx, "vkCreateDescriptorPool", r);
		goto fail;
	}
	dai.descriptorPool = out->pool;
	dai.descriptorSetCount = 1;
	dai.pSetLayouts = &out->set_layout;
	if ((r = vkAllocateDescriptorSets(dev, &dai, &out->set)) != VK_SUCCESS) {
		st = rx_vk_error(ctx, "vkAllocateDescriptorSets", r);
		goto fail;
	}
	for (uint32_t i = 0; i < n_shaders; i++) {
		if ((st = make_pipe(ctx, dev, out->layout, shaders[i], &out->pipe[i])) != RX_OK)
			goto fail;
		out->n_pipes++;
	}
	return RX_OK;
fail:
	rx_vk_compute_destroy(out);
	return st;
}

void rx_vk_compute_bind(struct rx_vk_compute *c, const struct rx_vk_buffer *bufs)
{
	VkDescriptorBufferInfo info[RX_VK_COMPUTE_MAX_BINDINGS];
	VkWriteDescriptorSet w[RX_VK_COMPUTE_MAX_BINDINGS];

	memset(w, 0, sizeof(w));
	for (uint32_t i = 0; i < c->n_bindings; i++) {
		info[i].buffer = bufs[i].buf;
		info[i].offset = 0;
		info[i].range = VK_WHOLE_SIZE;
		w[i].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
		w[i].dstSet = c->set;
		w[i].dstBinding = i;
		w[i].descriptorCount = 1;
		w[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
		w[i].pBufferInfo = &info[i];
	}
	vkUpdateDescriptorSets(rx_vk_device(c->vk), c->n_bindings, w, 0, NULL);
}

void rx_vk_compute_destroy(struct rx_vk_compute *c)
{
	VkDevice dev;

	if (!c->vk) {
		memset(c, 0, sizeof(*c));
		return;
	}
	dev = rx_vk_device(c->vk);
	for (uint32_t i = 0; i < RX_VK_COMPUTE_MAX_PIPES; i++)
		if (c->pipe[i])
			vkDestroyPipeline(dev, c->pipe[i], NULL);
	if (c->pool) /* frees the set with it */
		vkDestroyDescriptorPool(dev, c->pool, NULL);
	if (c->layout)
		vkDestroyPipelineLayout(dev, c->layout, NULL);
	if (c->set_layout)
		vkDestroyDescriptorSetLayout(dev, c->set_layout, NULL);
	memset(c, 0, sizeof(*c));
}
