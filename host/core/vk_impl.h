/* The insides of struct rx_vk, shared by core/vk.c (instance, device) and
 * core/vk_cmd.c (shaders, buffers, submits); host/core only. */
#ifndef RX_CORE_VK_IMPL_H
#define RX_CORE_VK_IMPL_H

#include "core/vk.h"

struct rx_vk {
	VkInstance instance;
	VkDebugUtilsMessengerEXT messenger;
	PFN_vkDestroyDebugUtilsMessengerEXT destroy_messenger;
	VkPhysicalDevice physical;
	VkDevice device;
	VkQueue queue;
	uint32_t family;
	VkCommandPool pool; /* one-shot command buffers come from here */
	struct rx_vk_device_info info;
	int validation;
	unsigned long validation_count;
};

#endif
