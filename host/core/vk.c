/* Vulkan plumbing (core/vk.h): headless instance with optional validation,
 * device choice, one queue and command pool (buffers, shaders and submits
 * are in vk_cmd.c). */
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/ctx_impl.h"
#include "core/vk.h"
#include "core/vk_impl.h"

#define VALIDATION_LAYER "VK_LAYER_KHRONOS_validation"

static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT sev,
                                                 VkDebugUtilsMessageTypeFlagsEXT type,
                                                 const VkDebugUtilsMessengerCallbackDataEXT *data,
                                                 void *user)
{
	struct rx_vk *vk = user;

	(void)type;
	if (sev & (VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
	           VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)) {
		vk->validation_count++;
		fprintf(stderr, "retex: vulkan validation %s: %s\n",
		        (sev & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "error" : "warning",
		        data && data->pMessage ? data->pMessage : "(no message)");
	}
	return VK_FALSE; /* never abort the call that triggered the message */
}

static int layer_available(const char *name)
{
	VkLayerProperties *props = NULL;
	uint32_t n = 0;
	int found = 0;

	if (vkEnumerateInstanceLayerProperties(&n, NULL) != VK_SUCCESS || n == 0)
		return 0;
	props = rx_alloc_array(n, sizeof(*props));
	if (props && vkEnumerateInstanceLayerProperties(&n, props) == VK_SUCCESS)
		for (uint32_t i = 0; i < n; i++)
			if (!strcmp(props[i].layerName, name))
				found = 1;
	free(props);
	return found;
}

/* Creates vk->instance; with validation when asked for and installed. */
static enum rx_status create_instance(struct rx_ctx *ctx, struct rx_vk *vk, int want_validation)
{
	const char *layers[] = {VALIDATION_LAYER};
	const char *exts[] = {VK_EXT_DEBUG_UTILS_EXTENSION_NAME};
	VkApplicationInfo app = {.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO};
	VkInstanceCreateInfo ici = {.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
	VkDebugUtilsMessengerCreateInfoEXT dci = {
	        .sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
	PFN_vkCreateDebugUtilsMessengerEXT create_messenger;
	VkResult r;

	app.pApplicationName = "retex";
	app.pEngineName = "retex";
	app.apiVersion = VK_API_VERSION_1_1;
	ici.pApplicationInfo = &app;
	vk->validation = want_validation && layer_available(VALIDATION_LAYER);
	if (vk->validation) {
		dci.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
		                      VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
		dci.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
		                  VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
		                  VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
		dci.pfnUserCallback = on_message;
		dci.pUserData = vk;
		/* Chained so that instance creation and destruction are checked too. */
		ici.pNext = &dci;
		ici.enabledLayerCount = 1;
		ici.ppEnabledLayerNames = layers;
		ici.enabledExtensionCount = 1;
		ici.ppEnabledExtensionNames = exts;
	}
	r = vkCreateInstance(&ici, NULL, &vk->instance);
	if (r == VK_ERROR_INCOMPATIBLE_DRIVER)
		return rx_error(ctx, RX_ERR_NO_DEVICE,
		                "vkCreateInstance: no Vulkan 1.1 driver (ICD) is installed");
	if (r != VK_SUCCESS)
		return rx_vk_error(ctx, "vkCreateInstance", r);
	if (!vk->validation)
		return RX_OK;
	create_messenger = (PFN_vkCreateDebugUtilsMessengerEXT)vkGetInstanceProcAddr(
	        vk->instance, "vkCreateDebugUtilsMessengerEXT");
	vk->destroy_messenger = (PFN_vkDestroyDebugUtilsMessengerEXT)vkGetInstanceProcAddr(
	        vk->instance, "vkDestroyDebugUtilsMessengerEXT");
	if (!create_messenger || !vk->destroy_messenger)
		return rx_error(ctx, RX_ERR_VULKAN, "vkGetInstanceProcAddr: no debug utils");
	r = create_messenger(vk->instance, &dci, NULL, &vk->messenger);
	if (r != VK_SUCCESS)
		return rx_vk_error(ctx, "vkCreateDebugUtilsMessengerEXT", r);
	return RX_OK;
}

/* Physical devices of inst; *out malloc'ed (caller frees), *n its length. */
static enum rx_status enumerate(struct rx_ctx *ctx, VkInstance inst, VkPhysicalDevice **out,
                                uint32_t *n)
{
	VkPhysicalDevice *devs = NULL;
	VkResult r;

	*out = NULL;
	*n = 0;
	r = vkEnumeratePhysicalDevices(inst, n, NULL);
	if (r != VK_SUCCESS)
		return rx_vk_error(ctx, "vkEnumeratePhysicalDevices", r);
	if (*n == 0)
		return RX_OK;
	devs = rx_alloc_array(*n, sizeof(*devs));
	if (!devs)
		return rx_error(ctx, RX_ERR_NOMEM, "Vulkan device list: out of memory");
	r = vkEnumeratePhysicalDevices(inst, n, devs);
	if (r != VK_SUCCESS && r != VK_INCOMPLETE) {
		free(devs);
		return rx_vk_error(ctx, "vkEnumeratePhysicalDevices", r);
	}
	*out = devs;
	return RX_OK;
}

static void describe(VkPhysicalDevice dev, int index, struct rx_vk_device_info *info)
{
	VkPhysicalDeviceProperties p;

	vkGetPhysicalDeviceProperties(dev, &p);
	memset(info, 0, sizeof(*info));
	info->index = index;
	snprintf(info->name, sizeof(info->name), "%s", p.deviceName);
	info->api_version = p.apiVersion;
	info->type = p.deviceType;
}

enum rx_status rx_vk_list(struct rx_ctx *ctx, struct rx_vk_device_info *out, size_t max, size_t *n)
{
	struct rx_vk tmp = {0};
	VkPhysicalDevice *devs = NULL;
	VkInstance inst;
	uint32_t count = 0;
	enum rx_status st;

	if (!n || (max && !out))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_vk_list: NULL output");
	*n = 0;
	/* Reuse the context's instance; else a plain one just for listing. */
	if (ctx && ctx->vk) {
		inst = ctx->vk->instance;
	} else {
		if ((st = create_instance(ctx, &tmp, 0)) != RX_OK)
			goto done;
		inst = tmp.instance;
	}
	if ((st = enumerate(ctx, inst, &devs, &count)) != RX_OK)
		goto done;
	for (uint32_t i = 0; i < count && i < max; i++)
		describe(devs[i], (int)i, &out[i]);
	*n = count;
done:
	free(devs);
	if (tmp.instance)
		vkDestroyInstance(tmp.instance, NULL);
	return st;
}

static const char *type_name(VkPhysicalDeviceType t)
{
	switch (t) {
	case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete GPU";
	case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated GPU";
	case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual GPU";
	case VK_PHYSICAL_DEVICE_TYPE_CPU: return "CPU";
	default: return "other";
	}
}

/* RETEX_VK_DEVICE, else the first GPU, else the first device. */
static enum rx_status choose(struct rx_ctx *ctx, const struct rx_vk_device_info *d, uint32_t n,
                             uint32_t *pick)
{
	const char *env = getenv("RETEX_VK_DEVICE");
	size_t len;

	if (n == 0)
		return rx_error(ctx, RX_ERR_NO_DEVICE, "no Vulkan device (the driver lists none)");
	if (env && *env) {
		for (uint32_t i = 0; i < n; i++)
			if (rx_str_is_index(env) ? strtoul(env, NULL, 10) == i
			                         : rx_str_contains_ci(d[i].name, env)) {
				*pick = i;
				return RX_OK;
			}
		rx_error(ctx, RX_ERR_NO_DEVICE,
		         "RETEX_VK_DEVICE='%s' matches no Vulkan device; there are:", env);
		for (uint32_t i = 0; i < n; i++) {
			len = strlen(ctx->msg);
			snprintf(ctx->msg + len, sizeof(ctx->msg) - len, " [%u] %s (%s)%s", i,
			         d[i].name, type_name(d[i].type), i + 1 < n ? ";" : "");
		}
		return RX_ERR_NO_DEVICE;
	}
	*pick = 0;
	for (uint32_t i = 0; i < n; i++)
		if (d[i].type == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU ||
		    d[i].type == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU) {
			*pick = i;
			break;
		}
	return RX_OK;
}

/* A family with graphics and compute (the renderer needs graphics), else
 * compute alone. */
static enum rx_status pick_family(struct rx_ctx *ctx, VkPhysicalDevice dev, uint32_t *family)
{
	VkQueueFamilyProperties *q;
	const VkQueueFlags both = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
	uint32_t n = 0, best = UINT32_MAX;

	vkGetPhysicalDeviceQueueFamilyProperties(dev, &n, NULL);
	q = rx_alloc_array(n, sizeof(*q));
	if (!q)
		return rx_error(ctx, RX_ERR_NOMEM, "Vulkan queue families: out of memory");
	vkGetPhysicalDeviceQueueFamilyProperties(dev, &n, q);
	for (uint32_t i = 0; i < n && best == UINT32_MAX; i++)
		if (q[i].queueCount && (q[i].queueFlags & both) == both)
			best = i;
	for (uint32_t i = 0; i < n && best == UINT32_MAX; i++)
		if (q[i].queueCount && (q[i].queueFlags & VK_QUEUE_COMPUTE_BIT))
			best = i;
	free(q);
	if (best == UINT32_MAX)
		return rx_error(ctx, RX_ERR_NO_DEVICE, "Vulkan device has no compute queue");
	*family = best;
	return RX_OK;
}

static void vk_destroy(struct rx_vk *vk)
{
	if (!vk)
		return;
	if (vk->device) {
		vkDeviceWaitIdle(vk->device);
		if (vk->pool)
			vkDestroyCommandPool(vk->device, vk->pool, NULL);
		vkDestroyDevice(vk->device, NULL);
	}
	if (vk->messenger)
		vk->destroy_messenger(vk->instance, vk->messenger, NULL);
	if (vk->instance)
		vkDestroyInstance(vk->instance, NULL);
	free(vk);
}

static void vk_release(struct rx_ctx *ctx)
{
	vk_destroy(ctx->vk);
	ctx->vk = NULL;
	ctx->vk_release = NULL;
}

/* Chooses the physical device and creates the device, queue and pool. */
static enum rx_status open_device(struct rx_ctx *ctx, struct rx_vk *vk)
{
	struct rx_vk_device_info *infos = NULL;
	VkPhysicalDevice *devs = NULL;
	VkDeviceQueueCreateInfo qci = {.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
	VkDeviceCreateInfo dci = {.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
	VkCommandPoolCreateInfo pci = {.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
	const float prio = 1.0f;
	uint32_t n = 0, pick = 0;
	enum rx_status st;
	VkResult r;

	if ((st = enumerate(ctx, vk->instance, &devs, &n)) != RX_OK)
		goto done;
	infos = rx_alloc_array(n ? n : 1, sizeof(*infos));
	if (!infos) {
		st = rx_error(ctx, RX_ERR_NOMEM, "Vulkan device list: out of memory");
		goto done;
	}
	for (uint32_t i = 0; i < n; i++)
		describe(devs[i], (int)i, &infos[i]);
	if ((st = choose(ctx, infos, n, &pick)) != RX_OK)
		goto done;
	vk->physical = devs[pick];
	vk->info = infos[pick];
	if ((st = pick_family(ctx, vk->physical, &vk->family)) != RX_OK)
		goto done;
	qci.queueFamilyIndex = vk->family;
	qci.queueCount = 1;
	qci.pQueuePriorities = &prio;
	dci.queueCreateInfoCount = 1;
	dci.pQueueCreateInfos = &qci;
	if ((r = vkCreateDevice(vk->physical, &dci, NULL, &vk->device)) != VK_SUCCESS) {
		st = rx_vk_error(ctx, "vkCreateDevice", r);
		goto done;
	}
	vkGetDeviceQueue(vk->device, vk->family, 0, &vk->queue);
	pci.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
	pci.queueFamilyIndex = vk->family;
	if ((r = vkCreateCommandPool(vk->device, &pci, NULL, &vk->pool)) != VK_SUCCESS)
		st = rx_vk_error(ctx, "vkCreateCommandPool", r);
done:
	free(infos);
	free(devs);
	return st;
}

enum rx_status rx_vk_get(struct rx_ctx *ctx, struct rx_vk **out)
{
	const char *env = getenv("RETEX_VK_VALIDATION");
	struct rx_vk *vk;
	enum rx_status st;

	if (!ctx || !out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_vk_get: NULL argument");
	if (ctx->vk) {
		*out = ctx->vk;
		return RX_OK;
	}
	*out = NULL;
	vk = rx_alloc_array(1, sizeof(*vk));
	if (!vk)
		return rx_error(ctx, RX_ERR_NOMEM, "Vulkan context: out of memory");
	if ((st = create_instance(ctx, vk, env && !strcmp(env, "1"))) != RX_OK)
		goto fail;
	if ((st = open_device(ctx, vk)) != RX_OK)
		goto fail;
	ctx->vk = vk;
	ctx->vk_release = vk_release;
	*out = vk;
	return RX_OK;
fail:
	vk_destroy(vk);
	return st;
}

VkInstance rx_vk_instance(const struct rx_vk *vk)
{
	return vk->instance;
}

VkPhysicalDevice rx_vk_physical(const struct rx_vk *vk)
{
	return vk->physical;
}

VkDevice rx_vk_device(const struct rx_vk *vk)
{
	return vk->device;
}

VkQueue rx_vk_queue(const struct rx_vk *vk)
{
	return vk->queue;
}

uint32_t rx_vk_queue_family(const struct rx_vk *vk)
{
	return vk->family;
}

const struct rx_vk_device_info *rx_vk_info(const struct rx_vk *vk)
{
	return &vk->info;
}

int rx_vk_validation_enabled(const struct rx_vk *vk)
{
	return vk ? vk->validation : 0;
}

unsigned long rx_vk_validation_count(const struct rx_vk *vk)
{
	return vk ? vk->validation_count : 0;
}
