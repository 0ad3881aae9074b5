/* retex devices: lists the OpenCL and Vulkan devices, marks the ones the
 * environment picks, and checks each picked device with the smoothing op
 * against the CPU reference. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "cli/cli.h"
#include "core/cl.h"
#include "core/image.h"
#include "core/registry.h"
#include "core/vk.h"
#include "mesh/smooth.h"

#define MAX_DEVICES 64
#define CHECK_W     64
#define CHECK_H     48

/* What is known about one API: its devices, the pick, the check. */
struct api_report {
	enum rx_status list_st, pick_st, check_st;
	char list_err[512], pick_err[512], check_msg[512];
	size_t n;
	int chosen; /* -1 when none */
};

void rx_usage_devices(void)
{
	printf("usage: retex devices [--json]\n\n"
	       "Lists the OpenCL devices (index, platform, name, version, type, compute units,\n"
	       "memory, fp64) and the Vulkan devices (index, name, type, API version), marks\n"
	       "with '*' the device each environment choice picks, then runs the masked\n"
	       "smoothing op on each picked device against the CPU reference and prints\n"
	       "'check: ok' or the error. Then each stage's implementations (the names\n"
	       "--impl, --device and --render take), '-' before one that cannot run here.\n\n"
	       "options:\n"
	       "  --json   one JSON object on stdout instead of text\n\n"
	       "environment:\n"
	       "  RETEX_CL_DEVICE      OpenCL device: index or 'platform: name' substring\n"
	       "  RETEX_VK_DEVICE      Vulkan device: index or name substring\n"
	       "  RETEX_VK_VALIDATION  1: enable the Khronos validation layer if installed\n\n"
	       "exit: 0 when both picked devices pass, 3 when a device is missing or fails\n");
}

static void keep_error(struct rx_ctx *ctx, char *buf, size_t size)
{
	snprintf(buf, size, "%s", rx_ctx_errmsg(ctx));
	rx_ctx_clear_error(ctx);
}

/* A depth-like U16 image with holes and a mask with a hole. */
static void make_inputs(struct rx_image *depth, struct rx_image *mask)
{
	for (int y = 0; y < CHECK_H; y++)
		for (int x = 0; x < CHECK_W; x++) {
			int dx = x - CHECK_W / 2, dy = y - CHECK_H / 2;
			int hole = (x * 7 + y * 13) % 17 == 0;
			*rx_image_u16(depth, x, y) =
			        hole ? 0 : (uint16_t)(1200 + 10 * x + 5 * y + (x * y) % 31);
			*rx_image_u8(mask, x, y) =
			        dx * dx + dy * dy < 22 * 22 && !(abs(dx - 4) < 3 && abs(dy) < 4);
		}
}

/* Runs the smoothing op on impl and compares with the reference. */
static enum rx_status run_check(struct rx_ctx *ctx, enum rx_impl impl, char *msg, size_t size)
{
	struct rx_image depth = {0}, mask = {0}, ref = {0}, got = {0};
	struct rx_smooth *cpu = NULL, *dev = NULL;
	double worst = 0;
	long bad_zero = 0;
	enum rx_status st;

	if ((st = rx_image_alloc(ctx, &depth, CHECK_W, CHECK_H, 1, RX_PIX_U16)) != RX_OK ||
	    (st = rx_image_alloc(ctx, &mask, CHECK_W, CHECK_H, 1, RX_PIX_U8)) != RX_OK)
		goto fail;
	make_inputs(&depth, &mask);
	if ((st = rx_smooth_create(ctx, RX_IMPL_CPU, &cpu)) != RX_OK ||
	    (st = rx_smooth_masked(cpu, &depth, &mask, 2.0f, &ref)) != RX_OK ||
	    (st = rx_smooth_create(ctx, impl, &dev)) != RX_OK ||
	    (st = rx_smooth_masked(dev, &depth, &mask, 2.0f, &got)) != RX_OK)
		goto fail;
	for (size_t i = 0; i < (size_t)CHECK_W * CHECK_H; i++) {
		float g = ((float *)got.data)[i], r = ((float *)ref.data)[i];
		if (r == 0.0f) {
			bad_zero += g != 0.0f;
			continue;
		}
		double e = fabs((double)g - r) / fabs((double)r);
		worst = e <= worst ? worst : (isnan(e) ? INFINITY : e);
	}
	if (worst > 1e-4 || bad_zero) {
		st = RX_ERR_INTERNAL;
		snprintf(msg, size,
		         "smooth %dx%d differs from the cpu reference: max relative error %.3g, "
		         "%ld pixels not zero",
		         CHECK_W, CHECK_H, worst, bad_zero);
		goto done;
	}
	snprintf(msg, size, "ok (smooth %dx%d vs cpu, max relative error %.2g)", CHECK_W, CHECK_H,
	         worst);
	goto done;
fail:
	keep_error(ctx, msg, size);
done:
	rx_smooth_destroy(dev);
	rx_smooth_destroy(cpu);
	rx_image_free(&got);
	rx_image_free(&ref);
	rx_image_free(&mask);
	rx_image_free(&depth);
	return st;
}

static void gather_cl(struct rx_ctx *ctx, struct rx_cl_device_info *d, struct api_report *r)
{
	struct rx_cl *cl;

	r->chosen = -1;
	r->list_st = rx_cl_list(ctx, d, MAX_DEVICES, &r->n);
	if (r->list_st != RX_OK)
		keep_error(ctx, r->list_err, sizeof(r->list_err));
	if (r->n > MAX_DEVICES)
		r->n = MAX_DEVICES;
	r->pick_st = rx_cl_get(ctx, &cl);
	if (r->pick_st != RX_OK) {
		keep_error(ctx, r->pick_err, sizeof(r->pick_err));
		r->check_st = r->pick_st;
		snprintf(r->check_msg, sizeof(r->check_msg), "%s", r->pick_err);
		return;
	}
	r->chosen = rx_cl_info(cl)->index;
	r->check_st = run_check(ctx, RX_IMPL_OPENCL, r->check_msg, sizeof(r->check_msg));
}

static void gather_vk(struct rx_ctx *ctx, struct rx_vk_device_info *d, struct api_report *r)
{
	struct rx_vk *vk;

	r->chosen = -1;
	r->list_st = rx_vk_list(ctx, d, MAX_DEVICES, &r->n);
	if (r->list_st != RX_OK)
		keep_error(ctx, r->list_err, sizeof(r->list_err));
	if (r->n > MAX_DEVICES)
		r->n = MAX_DEVICES;
	r->pick_st = rx_vk_get(ctx, &vk);
	if (r->pick_st != RX_OK) {
		keep_error(ctx, r->pick_err, sizeof(r->pick_err));
		r->check_st = r->pick_st;
		snprintf(r->check_msg, sizeof(r->check_msg), "%s", r->pick_err);
		return;
	}
	r->chosen = rx_vk_info(vk)->index;
	r->check_st = run_check(ctx, RX_IMPL_VULKAN, r->check_msg, sizeof(r->check_msg));
	if (r->check_st == RX_OK && rx_vk_validation_count(vk) > 0) {
		r->check_st = RX_ERR_VULKAN;
		snprintf(r->check_msg, sizeof(r->check_msg),
		         "the validation layer reported %lu messages (see stderr)",
		         rx_vk_validation_count(vk));
	}
}

static const char *cl_type(const struct rx_cl_device_info *d)
{
	return d->is_gpu ? "GPU" : d->is_cpu ? "CPU" : "other";
}

static const char *vk_type(VkPhysicalDeviceType t)
{
	switch (t) {
	case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete GPU";
	case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated GPU";
	case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual GPU";
	case VK_PHYSICAL_DEVICE_TYPE_CPU: return "CPU";
	default: return "other";
	}
}

static void print_text(const struct rx_cl_device_info *cd, const struct api_report *cr,
                       const struct rx_vk_device_info *vd, const struct api_report *vr)
{
	const char *env = getenv("RETEX_CL_DEVICE");

	printf("OpenCL devices (RETEX_CL_DEVICE=%s):\n", env ? env : "");
	if (cr->list_st != RX_OK)
		printf("  none: %s\n", cr->list_err);
	for (size_t i = 0; i < cr->n; i++)
		printf("%s [%d] %s: %s\n       %s, %s, %u compute units, %.1f GiB, fp64 %s\n",
		       cd[i].index == cr->chosen ? "  *" : "   ", cd[i].index, cd[i].platform,
		       cd[i].name, cd[i].version, cl_type(&cd[i]), cd[i].compute_units,
		       (double)cd[i].global_mem / (1024.0 * 1024.0 * 1024.0),
		       cd[i].has_fp64 ? "yes" : "no");
	env = getenv("RETEX_VK_DEVICE");
	printf("Vulkan devices (RETEX_VK_DEVICE=%s):\n", env ? env : "");
	if (vr->list_st != RX_OK)
		printf("  none: %s\n", vr->list_err);
	for (size_t i = 0; i < vr->n; i++)
		printf("%s [%d] %s\n       %s, Vulkan %u.%u.%u\n",
		       vd[i].index == vr->chosen ? "  *" : "   ", vd[i].index, vd[i].name,
		       vk_type(vd[i].type), VK_API_VERSION_MAJOR(vd[i].api_version),
		       VK_API_VERSION_MINOR(vd[i].api_version),
		       VK_API_VERSION_PATCH(vd[i].api_version));
	printf("opencl check: %s%s\n", cr->check_st == RX_OK ? "" : "error: ", cr->check_msg);
	printf("vulkan check: %s%s\n", vr->check_st == RX_OK ? "" : "error: ", vr->check_msg);
}

static const struct rx_registry *const stages[] = {&rx_smooth_registry, &rx_register_registry,
                                                   &rx_geodesic_registry, &rx_tps_registry,
                                                   &rx_render_registry};
#define N_STAGES (sizeof(stages) / sizeof(stages[0]))

/* Whether entry e of a stage can run on ctx (its check opens the device
 * that gather_cl and gather_vk already opened). */
static int impl_here(struct rx_ctx *ctx, const struct rx_impl_entry *e)
{
	int ok = !e->available || e->available(ctx) == RX_OK;

	rx_ctx_clear_error(ctx);
	return ok;
}

static void print_impls(struct rx_ctx *ctx)
{
	printf("implementations ('-': cannot run here):\n");
	for (size_t k = 0; k < N_STAGES; k++) {
		printf("  %-9s", stages[k]->stage);
		for (size_t i = 0; i < stages[k]->n; i++)
			printf(" %s%s", impl_here(ctx, &stages[k]->entries[i]) ? "" : "-",
			       stages[k]->entries[i].name);
		printf("\n");
	}
}

/* "implementations": {stage: {name: available}}; NULL-safe on cJSON
 * failures (the caller counts them). */
static void json_impls(struct rx_ctx *ctx, cJSON *root)
{
	cJSON *o = cJSON_AddObjectToObject(root, "implementations");

	for (size_t k = 0; o && k < N_STAGES; k++) {
		cJSON *st = cJSON_AddObjectToObject(o, stages[k]->stage);
		for (size_t i = 0; st && i < stages[k]->n; i++)
			cJSON_AddBoolToObject(st, stages[k]->entries[i].name,
			                      impl_here(ctx, &stages[k]->entries[i]));
	}
}

/* Adds the fields every API section shares; NULL-safe on cJSON failures. */
static void json_common(cJSON *o, const struct api_report *r)
{
	if (r->list_st != RX_OK)
		cJSON_AddStringToObject(o, "list_error", r->list_err);
	if (r->chosen >= 0)
		cJSON_AddNumberToObject(o, "chosen", r->chosen);
	else
		cJSON_AddNullToObject(o, "chosen");
	cJSON_AddBoolToObject(o, "ok", r->check_st == RX_OK);
	cJSON_AddStringToObject(o, "check", r->check_st == RX_OK ? "ok" : r->check_msg);
}

static enum rx_status print_json(struct rx_ctx *ctx, const struct rx_cl_device_info *cd,
                                 const struct api_report *cr, const struct rx_vk_device_info *vd,
                                 const struct api_report *vr)
{
	const unsigned long fails = rx_json_alloc_failures();
	cJSON *root = cJSON_CreateObject();
	cJSON *cl = cJSON_AddObjectToObject(root, "opencl");
	cJSON *vk = cJSON_AddObjectToObject(root, "vulkan");
	cJSON *cla = cJSON_AddArrayToObject(cl, "devices");
	cJSON *vka = cJSON_AddArrayToObject(vk, "devices");
	enum rx_status st = RX_OK;
	char *text = NULL;

	if (!root || !cl || !vk || !cla || !vka) {
		st = rx_error(ctx, RX_ERR_NOMEM, "devices: JSON: out of memory");
		goto done;
	}
	for (size_t i = 0; i < cr->n; i++) {
		cJSON *d = cJSON_CreateObject();
		if (!d || !cJSON_AddItemToArray(cla, d)) {
			cJSON_Delete(d);
			st = rx_error(ctx, RX_ERR_NOMEM, "devices: JSON: out of memory");
			goto done;
		}
		cJSON_AddNumberToObject(d, "index", cd[i].index);
		cJSON_AddStringToObject(d, "platform", cd[i].platform);
		cJSON_AddStringToObject(d, "name", cd[i].name);
		cJSON_AddStringToObject(d, "version", cd[i].version);
		cJSON_AddStringToObject(d, "type", cl_type(&cd[i]));
		cJSON_AddNumberToObject(d, "compute_units", cd[i].compute_units);
		cJSON_AddNumberToObject(d, "global_mem_bytes", (double)cd[i].global_mem);
		cJSON_AddBoolToObject(d, "fp64", cd[i].has_fp64);
	}
	for (size_t i = 0; i < vr->n; i++) {
		char ver[32];
		cJSON *d = cJSON_CreateObject();
		if (!d || !cJSON_AddItemToArray(vka, d)) {
			cJSON_Delete(d);
			st = rx_error(ctx, RX_ERR_NOMEM, "devices: JSON: out of memory");
			goto done;
		}
		snprintf(ver, sizeof(ver), "%u.%u.%u", VK_API_VERSION_MAJOR(vd[i].api_version),
		         VK_API_VERSION_MINOR(vd[i].api_version),
		         VK_API_VERSION_PATCH(vd[i].api_version));
		cJSON_AddNumberToObject(d, "index", vd[i].index);
		cJSON_AddStringToObject(d, "name", vd[i].name);
		cJSON_AddStringToObject(d, "type", vk_type(vd[i].type));
		cJSON_AddStringToObject(d, "api_version", ver);
	}
	json_common(cl, cr);
	json_common(vk, vr);
	json_impls(ctx, root);
	text = rx_json_alloc_failures() == fails ? cJSON_Print(root) : NULL;
	if (!text) {
		st = rx_error(ctx, RX_ERR_NOMEM, "devices: JSON: out of memory");
		goto done;
	}
	printf("%s\n", text);
done:
	free(text);
	cJSON_Delete(root);
	return st;
}

int rx_cmd_devices(struct rx_ctx *ctx, int argc, char **argv)
{
	static struct rx_cl_device_info cd[MAX_DEVICES];
	static struct rx_vk_device_info vd[MAX_DEVICES];
	struct api_report cr, vr;
	int json = 0;
	enum rx_status st;

	for (int a = 1; a < argc; a++) {
		if (!strcmp(argv[a], "--json"))
			json = 1;
		else
			return rx_cli_usage_error("devices", "unknown argument '%s'", argv[a]);
	}
	if (rx_cli_parse_only)
		return 0;
	memset(&cr, 0, sizeof(cr));
	memset(&vr, 0, sizeof(vr));
	gather_cl(ctx, cd, &cr);
	gather_vk(ctx, vd, &vr);
	if (json) {
		if ((st = print_json(ctx, cd, &cr, vd, &vr)) != RX_OK)
			return rx_cli_fail(ctx, st);
	} else {
		print_text(cd, &cr, vd, &vr);
		print_impls(ctx);
	}
	return cr.check_st == RX_OK && vr.check_st == RX_OK ? 0 : 3;
}
