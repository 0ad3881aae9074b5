/*
 * Vulkan plumbing: a headless instance and device (no surface), one per
 * rx_ctx, a compute-capable queue, shader modules from the embedded SPIR-V
 * (shaders/NAME), and small helpers for buffers and one-shot submissions.
 *
 * Device choice: RETEX_VK_DEVICE (an index into rx_vk_list's order, or a
 * case-insensitive substring of the device name); else the first discrete or
 * integrated GPU; else the first device of any type (CPU devices such as
 * llvmpipe included).
 *
 * Validation: when RETEX_VK_VALIDATION=1 and VK_LAYER_KHRONOS_validation is
 * installed, the layer is enabled and every warning or error message it sends
 * is counted (rx_vk_validation_count) and printed to stderr.
 */
#ifndef RX_CORE_VK_H
#define RX_CORE_VK_H

#include <vulkan/vulkan.h>

#include "core/rx.h"

struct rx_vk; /* opaque; owned by the rx_ctx, released with it */

struct rx_vk_device_info {
	int index;
	char name[256];
	uint32_t api_version;
	VkPhysicalDeviceType type;
};

enum rx_status rx_vk_list(struct rx_ctx *ctx, struct rx_vk_device_info *out, size_t max, size_t *n);
enum rx_status rx_vk_get(struct rx_ctx *ctx, struct rx_vk **out);

VkInstance rx_vk_instance(const struct rx_vk *vk);
VkPhysicalDevice rx_vk_physical(const struct rx_vk *vk);
VkDevice rx_vk_device(const struct rx_vk *vk);
VkQueue rx_vk_queue(const struct rx_vk *vk);
uint32_t rx_vk_queue_family(const struct rx_vk *vk);
const struct rx_vk_device_info *rx_vk_info(const struct rx_vk *vk);

/* 1 when the validation layer is on for this context. */
int rx_vk_validation_enabled(const struct rx_vk *vk);
/* Warnings and errors the validation layer reported so far. */
unsigned long rx_vk_validation_count(const struct rx_vk *vk);

/* A shader module of the embedded file `name` ("smooth.comp"); caller destroys
 * it with vkDestroyShaderModule. */
enum rx_status rx_vk_shader(struct rx_ctx *ctx, const char *name, VkShaderModule *out);

/* A buffer with its own memory. Host-visible, coherent memory (simple and
 * right for lavapipe and for the small transfers retex makes); free with
 * rx_vk_buffer_free. */
struct rx_vk_buffer {
	VkBuffer buf;
	VkDeviceMemory mem;
	VkDeviceSize size;
	void *map; /* persistently mapped */
};
enum rx_status rx_vk_buffer_alloc(struct rx_ctx *ctx, VkDeviceSize size, VkBufferUsageFlags usage,
                                  struct rx_vk_buffer *out);
void rx_vk_buffer_free(struct rx_vk *vk, struct rx_vk_buffer *b);

/* Records commands with record(cmd, arg) into a fresh command buffer, submits
 * it and waits for completion. */
enum rx_status rx_vk_submit(struct rx_ctx *ctx, void (*record)(VkCommandBuffer cmd, void *arg),
                            void *arg);

/* A compute program: n storage buffers at bindings 0..n-1 of one descriptor
 * set, one push-constant range, and a pipeline per shader, all sharing the
 * layout (vk_compute.c). Made once per stage and kept; destroy before the
 * context. */
#define RX_VK_COMPUTE_MAX_PIPES    4
#define RX_VK_COMPUTE_MAX_BINDINGS 16
struct rx_vk_compute {
	struct rx_vk *vk; /* the context's; borrowed */
	VkDescriptorSetLayout set_layout;
	VkPipelineLayout layout;
	VkDescriptorPool pool;
	VkDescriptorSet set;
	VkPipeline pipe[RX_VK_COMPUTE_MAX_PIPES]; /* in the order of the shaders given */
	uint32_t n_bindings, n_pipes;
};
enum rx_status rx_vk_compute_create(struct rx_ctx *ctx, const char *const *shaders,
                                    uint32_t n_shaders, uint32_t n_bindings, uint32_t push_bytes,
                                    struct rx_vk_compute *out);
/* Points the set's bindings at bufs[0..n_bindings-1] (not while in use). */
void rx_vk_compute_bind(struct rx_vk_compute *c, const struct rx_vk_buffer *bufs);
void rx_vk_compute_destroy(struct rx_vk_compute *c); /* a zeroed one is fine */

/* "VK_ERROR_OUT_OF_DEVICE_MEMORY" for -2, ... */
const char *rx_vk_resultname(VkResult r);

#define rx_vk_error(ctx, call_name, res)                                                           \
	rx_ctx_set_error((ctx), RX_ERR_VULKAN, __FILE__, __LINE__, "%s: %s (%d)", (call_name),     \
	                 rx_vk_resultname(res), (int)(res))

/* Fault injection (core/fault.h): in a RETEX_FAULT_INJECTION build
 * vkAllocateMemory can be made to fail as a full device does
 * (VK_ERROR_OUT_OF_DEVICE_MEMORY); the inner name is the real function. */
#ifdef RETEX_FAULT_INJECTION
#include "core/fault.h"
#define vkAllocateMemory(...)                                                                      \
	(RX_FAULT("vkAllocateMemory") ? VK_ERROR_OUT_OF_DEVICE_MEMORY                              \
	                              : vkAllocateMemory(__VA_ARGS__))
#endif

#endif
