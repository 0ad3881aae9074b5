/*
 * retex core, internal: what every stage uses beyond the public API
 * (include/retex.h: status codes, the context): setting errors, checked
 * sizes, the guarded allocator, timing. Embedders never include this.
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

/* The status codes, rx_impl, the context and its error and thread calls
 * are the public API's (include/retex.h): one definition for both. */
#include "retex.h"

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
