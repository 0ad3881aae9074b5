/* The implementation registry (core/registry.h): lookups and messages. */
#include <stdio.h>
#include <string.h>

#include "core/cl.h"
#include "core/registry.h"
#include "core/vk.h"

void rx_registry_names(const struct rx_registry *r, char *buf, size_t n)
{
	size_t at = 0;

	if (!n)
		return;
	buf[0] = '\0';
	for (size_t k = 0; k < r->n && at < n; k++) {
		int w = snprintf(buf + at, n - at, "%s%s", k ? ", " : "", r->entries[k].name);
		if (w < 0)
			break;
		at += (size_t)w;
	}
}

void rx_registry_unknown(const struct rx_registry *r, const char *name, char *buf, size_t n)
{
	char have[256];

	rx_registry_names(r, have, sizeof(have));
	snprintf(buf, n, "unknown %s implementation '%.64s' (have: %s)", r->stage,
	         name ? name : "(null)", have);
}

static enum rx_status unknown(struct rx_ctx *ctx, const struct rx_registry *r, const char *name)
{
	char msg[384];

	rx_registry_unknown(r, name, msg, sizeof(msg));
	return rx_error(ctx, RX_ERR_INVALID_ARG, "%s", msg);
}

enum rx_status rx_registry_find(struct rx_ctx *ctx, const struct rx_registry *r, const char *name,
                                const struct rx_impl_entry **out)
{
	for (size_t k = 0; name && k < r->n; k++)
		if (!strcmp(r->entries[k].name, name)) {
			*out = &r->entries[k];
			return RX_OK;
		}
	return unknown(ctx, r, name);
}

enum rx_status rx_registry_find_impl(struct rx_ctx *ctx, const struct rx_registry *r,
                                     enum rx_impl impl, const struct rx_impl_entry **out)
{
	char num[16];

	for (size_t k = 0; k < r->n; k++)
		if (r->entries[k].impl != RX_REGISTRY_NAMED && r->entries[k].impl == (int)impl) {
			*out = &r->entries[k];
			return RX_OK;
		}
	/* A value outside the enum has no name of its own. */
	snprintf(num, sizeof(num), "%d", (int)impl);
	return unknown(ctx, r, strcmp(rx_impl_name(impl), "unknown") ? rx_impl_name(impl) : num);
}

enum rx_status rx_registry_opencl(struct rx_ctx *ctx)
{
	struct rx_cl *cl;

	return rx_cl_get(ctx, &cl);
}

enum rx_status rx_registry_vulkan(struct rx_ctx *ctx)
{
	struct rx_vk *vk;

	return rx_vk_get(ctx, &vk);
}
