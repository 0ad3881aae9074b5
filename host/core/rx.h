/*
 * retex core: the status codes shared by every stage and backend, the library
 * context that keeps the last error message, and the small helpers every stage
 * uses (checked sizes, timing).
 *
 * Conventions for the whole library:
 *  - every fallible call returns enum rx_status; RX_OK is 0, errors negative;
 *  - on error the context holds a one-line message (rx_ctx_errmsg) naming what
 *    failed, and the library never exits or aborts;
 *  - each header states who owns every buffer it hands out.
 */
#ifndef RX_CORE_RX_H
#define RX_CORE_RX_H

#include <stddef.h>
#include <stdint.h>

#include "core/fault.h"

enum rx_status {
	RX_OK = 0,
	RX_ERR_INVALID_ARG = -1,      /* caller passed something meaningless */
	RX_ERR_NOMEM = -2,            /* allocation failed */
	RX_ERR_IO = -3,               /* a file could not be read or written */
	RX_ERR_FORMAT = -4,           /* an input file is malformed or inconsistent */
	RX_ERR_LIMIT = -5,            /* an input is beyond a documented limit */
	RX_ERR_UNSUPPORTED = -6,      /* valid, but not something retex handles */
	RX_ERR_NO_DEVICE = -7,        /* no OpenCL / Vulkan device matches */
	RX_ERR_OPENCL = -8,           /* an OpenCL call failed */
	RX_ERR_VULKAN = -9,           /* a Vulkan call failed */
	RX_ERR_NOT_CONVERGED = -10,   /* an iterative solver hit its cap */
	RX_ERR_SINGULAR = -11,        /* a linear system has no unique solution */
	RX_ERR_NOT_IMPLEMENTED = -12, /* a stage that is not there yet */
	RX_ERR_INTERNAL = -13,        /* a bug in retex */
};

/* Static string for a status ("RX_ERR_IO: input/output error"). */
const char *rx_status_str(enum rx_status st);

/* Which implementation of a device stage to use. */
enum rx_impl {
	RX_IMPL_CPU = 0, /* the C reference */
	RX_IMPL_OPENCL,
	RX_IMPL_VULKAN,
};
const char *rx_impl_name(enum rx_impl impl);

struct rx_ctx; /* opaque: last error, lazily opened devices */

/* rx_ctx_create reads RETEX_SIMD (core/simd.h) once: an unknown level is
 * RX_ERR_INVALID_ARG, one this CPU lacks RX_ERR_UNSUPPORTED (no context). */
enum rx_status rx_ctx_create(struct rx_ctx **out);
void rx_ctx_destroy(struct rx_ctx *ctx); /* NULL is fine */

/* Last error message; "" when none. Owned by ctx, valid until the next call. */
const char *rx_ctx_errmsg(const struct rx_ctx *ctx);
/* Source place (file:line) of the last error; "" when none. */
const char *rx_ctx_errplace(const struct rx_ctx *ctx);
/* Status of the last error (RX_OK when none). */
enum rx_status rx_ctx_errstatus(const struct rx_ctx *ctx);
void rx_ctx_clear_error(struct rx_ctx *ctx);
/* The threads a stage may split its work over under ctx: n >= 1, or 0 (the
 * default) for the online CPUs. A caller that runs several contexts at once
 * (a try-on batch, render/tryon.h) gives each its share. Results never
 * depend on it. rx_ctx_threads: the number in effect (>= 1). */
int rx_ctx_set_threads(struct rx_ctx *ctx, int n); /* returns the setting it replaced */
int rx_ctx_threads(const struct rx_ctx *ctx);

/* Records an error and returns st, so call sites read
 *	return rx_error(ctx, RX_ERR_FORMAT, "%s: width: must be > 0", path); */
enum rx_status rx_ctx_set_error(struct rx_ctx *ctx, enum rx_status st, const char *file, int line,
                                const char *fmt, ...) __attribute__((format(printf, 5, 6)));
#define rx_error(ctx, st, ...) rx_ctx_set_error((ctx), (st), __FILE__, __LINE__, __VA_ARGS__)
/* Prefixes the current message with more context ("scene.json: " + msg). */
void rx_ctx_prefix_error(struct rx_ctx *ctx, const char *fmt, ...)
        __attribute__((format(printf, 2, 3)));

/* Checked size arithmetic: return 0 and store the result, or 1 on overflow. */
static inline int rx_mul_size(size_t a, size_t b, size_t *out)
{
	return __builtin_mul_overflow(a, b, out);
}
static inline int rx_add_size(size_t a, size_t b, size_t *out)
{
	return __builtin_add_overflow(a, b, out);
}
/* The project's allocations all go through these four, so a fault-injection
 * build (core/fault.h) can make any one of them fail; free the results with
 * free(). The _at forms take the caller's place; use the macros.
 * rx_alloc_array: calloc-like (zeroed) n*size bytes, NULL on overflow or
 * failure. rx_realloc_array: p resized to n*size bytes (p may be NULL), NULL
 * on overflow or failure with p left as it was. rx_strdup: a copy of s. */
void *rx_alloc_array_at(size_t n, size_t size, const char *site);
/* As rx_alloc_array, not zeroed: for scratch a hot loop fills anyway. */
void *rx_malloc_array_at(size_t n, size_t size, const char *site);
void *rx_realloc_array_at(void *p, size_t n, size_t size, const char *site);
char *rx_strdup_at(const char *s, const char *site);
#ifdef RETEX_FAULT_INJECTION
#define RX_ALLOC_SITE(what) RX_FAULT_SITE(what)
#else
#define RX_ALLOC_SITE(what) NULL
#endif
#define rx_alloc_array(n, size)      rx_alloc_array_at((n), (size), RX_ALLOC_SITE("alloc"))
#define rx_malloc_array(n, size)     rx_malloc_array_at((n), (size), RX_ALLOC_SITE("alloc"))
#define rx_realloc_array(p, n, size) rx_realloc_array_at((p), (n), (size), RX_ALLOC_SITE("realloc"))
#define rx_strdup(s)                 rx_strdup_at((s), RX_ALLOC_SITE("strdup"))

/* cJSON allocates through the guarded allocator above (rx_ctx_create
 * installs it, for the whole process), so fault injection reaches it, and
 * each failed allocation is counted here. The output trees are built with
 * unchecked cJSON_Add* calls: one whose count moved while it was built
 * misses nodes and must not be written. */
unsigned long rx_json_alloc_failures(void);

/* Device choice by environment variable: 1 when s is a non-empty run of
 * digits (an index), and case-insensitive substring search (strcasestr is a
 * GNU extension). */
int rx_str_is_index(const char *s);
int rx_str_contains_ci(const char *hay, const char *needle);

/* Monotonic clock in milliseconds. */
double rx_now_ms(void);

#endif
