/* retex core: one way to choose an implementation. Each device stage has a
 * static table of its implementations (in its dispatch file: smooth.c,
 * register.c, geodesic.c, tps.c, render.c), each a name, the rx_impl value
 * it aliases (RX_REGISTRY_NAMED for one chosen by name only), a check that
 * it can run on a context, and the stage's ops. Stages look names and
 * values up here, so an unknown one is the same status everywhere
 * (RX_ERR_INVALID_ARG) with one message: "unknown <stage> implementation
 * 'x' (have: a, b, c)". The CLI lists the tables (retex devices).
 *
 * Thread-safety: the tables are constant; the checks follow the context's
 * rules (they open its devices). */
#ifndef RX_CORE_REGISTRY_H
#define RX_CORE_REGISTRY_H

#include <stddef.h>

#include "core/rx.h"

#define RX_REGISTRY_NAMED (-1) /* no rx_impl value: by name only */

struct rx_impl_entry {
	const char *name;
	int impl; /* enum rx_impl, or RX_REGISTRY_NAMED */
	/* RX_OK when it can run on ctx (NULL: always), else the status and
	 * message of what is missing (RX_ERR_NO_DEVICE, ...). */
	enum rx_status (*available)(struct rx_ctx *ctx);
	const void *ops; /* the stage's ops struct */
};

struct rx_registry {
	const char *stage; /* "smooth", "register", "geodesic", "tps", "render" */
	const struct rx_impl_entry *entries;
	size_t n;
};

/* The entry called name (exact), or the value impl aliases; an unknown one
 * is RX_ERR_INVALID_ARG with the message above (ctx may be NULL). */
enum rx_status rx_registry_find(struct rx_ctx *ctx, const struct rx_registry *r, const char *name,
                                const struct rx_impl_entry **out);
enum rx_status rx_registry_find_impl(struct rx_ctx *ctx, const struct rx_registry *r,
                                     enum rx_impl impl, const struct rx_impl_entry **out);
/* "unknown <stage> implementation 'name' (have: a, b, c)" into buf. */
void rx_registry_unknown(const struct rx_registry *r, const char *name, char *buf, size_t n);
/* "a, b, c" into buf. */
void rx_registry_names(const struct rx_registry *r, char *buf, size_t n);

/* The availability checks the tables share: the context's OpenCL or
 * Vulkan device opens. */
enum rx_status rx_registry_opencl(struct rx_ctx *ctx);
enum rx_status rx_registry_vulkan(struct rx_ctx *ctx);

/* The stages' tables (defined in their dispatch files). */
extern const struct rx_registry rx_smooth_registry;
extern const struct rx_registry rx_register_registry;
extern const struct rx_registry rx_geodesic_registry;
extern const struct rx_registry rx_tps_registry;
extern const struct rx_registry rx_render_registry;

#endif
