#include <ctype.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "core/ctx_impl.h"
#include "core/embed.h"

/* OpenBLAS's own, when it is the BLAS LAPACKE runs on (Debian's default
 * alternative); weak, so any other BLAS links and runs as well. */
void openblas_set_num_threads(int n) __attribute__((weak));

static atomic_ulong json_failures;

/* cJSON's allocator: the project's guarded one (fault injection reaches
 * cJSON), and every failure counted (rx_json_alloc_failures). */
static void *json_malloc(size_t n)
{
	void *p = rx_malloc_array_at(n, 1, RX_ALLOC_SITE("cJSON"));

	if (!p)
		atomic_fetch_add(&json_failures, 1);
	return p;
}

unsigned long rx_json_alloc_failures(void)
{
	return atomic_load(&json_failures);
}

enum rx_status rx_ctx_create(struct rx_ctx **out)
{
	cJSON_Hooks hooks = {json_malloc, free};

	struct rx_ctx *ctx;
	enum rx_simd simd;
	enum rx_status st;

	if (!out)
		return RX_ERR_INVALID_ARG;
	*out = NULL;
	if ((st = rx_simd_from_env(&simd, NULL, 0)) != RX_OK)
		return st;
	ctx = rx_alloc_array(1, sizeof(*ctx));
	if (!ctx)
		return RX_ERR_NOMEM;
	ctx->simd = simd;
	/* retex's systems are small (≤ ~500 unknowns, banded or dense) and its
	 * own stages keep the CPUs busy: OpenBLAS's worker threads only
	 * spin-wait against them (NRICP's solves 1.4x slower with them). */
	if (openblas_set_num_threads)
		openblas_set_num_threads(1);
	cJSON_InitHooks(&hooks); /* process-wide, the same each time */
	*out = ctx;
	return RX_OK;
}

int rx_ctx_set_threads(struct rx_ctx *ctx, int n)
{
	int old = ctx ? ctx->threads : 0;

	if (ctx)
		ctx->threads = n > 0 ? n : 0;
	return old;
}

int rx_ctx_threads(const struct rx_ctx *ctx)
{
	long cpus;

	if (ctx && ctx->threads > 0)
		return ctx->threads;
	cpus = sysconf(_SC_NPROCESSORS_ONLN);
	return cpus > 1 ? (int)(cpus < 1024 ? cpus : 1024) : 1;
}

void rx_ctx_destroy(struct rx_ctx *ctx)
{
	if (!ctx)
		return;
	if (ctx->cl_release)
		ctx->cl_release(ctx);
	if (ctx->vk_release)
		ctx->vk_release(ctx);
	free(ctx);
}

const char *rx_ctx_errmsg(const struct rx_ctx *ctx)
{
	return ctx ? ctx->msg : "no context";
}

const char *rx_ctx_errplace(const struct rx_ctx *ctx)
{
	return ctx ? ctx->place : "";
}

enum rx_status rx_ctx_errstatus(const struct rx_ctx *ctx)
{
	return ctx ? ctx->status : RX_ERR_INVALID_ARG;
}

void rx_ctx_clear_error(struct rx_ctx *ctx)
{
	if (!ctx)
		return;
	ctx->status = RX_OK;
	ctx->msg[0] = '\0';
	ctx->place[0] = '\0';
}

enum rx_status rx_ctx_set_error(struct rx_ctx *ctx, enum rx_status st, const char *file, int line,
                                const char *fmt, ...)
{
	va_list ap;
	const char *base;

	if (!ctx)
		return st;
	va_start(ap, fmt);
	vsnprintf(ctx->msg, sizeof(ctx->msg), fmt, ap);
	va_end(ap);
	/* Keep only "host/x/y.c" of the path the compiler gave. */
	base = strstr(file, "host/");
	if (!base)
		base = file;
	snprintf(ctx->place, sizeof(ctx->place), "%s:%d", base, line);
	ctx->status = st;
	return st;
}

void rx_ctx_prefix_error(struct rx_ctx *ctx, const char *fmt, ...)
{
	char prefix[512];
	char old[RX_MSG_MAX];
	va_list ap;

	if (!ctx)
		return;
	va_start(ap, fmt);
	vsnprintf(prefix, sizeof(prefix), fmt, ap);
	va_end(ap);
	memcpy(old, ctx->msg, sizeof(old));
	/* A message cut at RX_MSG_MAX is still useful; the check only quiets gcc. */
	if (snprintf(ctx->msg, sizeof(ctx->msg), "%s%s", prefix, old) < 0)
		ctx->msg[0] = '\0';
}

void *rx_alloc_array_at(size_t n, size_t size, const char *site)
{
	size_t bytes;

	(void)site;
	if (rx_mul_size(n, size, &bytes) || RX_FAULT_AT(site))
		return NULL;
	return calloc(bytes ? bytes : 1, 1);
}

void *rx_malloc_array_at(size_t n, size_t size, const char *site)
{
	size_t bytes;

	(void)site;
	if (rx_mul_size(n, size, &bytes) || RX_FAULT_AT(site))
		return NULL;
	return malloc(bytes ? bytes : 1);
}

void *rx_realloc_array_at(void *p, size_t n, size_t size, const char *site)
{
	size_t bytes;

	(void)site;
	if (rx_mul_size(n, size, &bytes) || RX_FAULT_AT(site))
		return NULL;
	return realloc(p, bytes ? bytes : 1);
}

char *rx_strdup_at(const char *s, const char *site)
{
	size_t n = strlen(s) + 1;
	char *d = rx_alloc_array_at(n, 1, site);

	if (d)
		memcpy(d, s, n);
	return d;
}

double rx_now_ms(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

const struct rx_embedded *rx_embedded_find(const struct rx_embedded *const *table, const char *name)
{
	for (; *table; table++)
		if (strcmp((*table)->name, name) == 0)
			return *table;
	return NULL;
}

int rx_str_is_index(const char *s)
{
	if (!*s)
		return 0;
	for (; *s; s++)
		if (!isdigit((unsigned char)*s))
			return 0;
	return 1;
}

int rx_str_contains_ci(const char *hay, const char *needle)
{
	size_t n = strlen(needle);

	for (; *hay; hay++) {
		size_t i = 0;
		while (i < n && hay[i] &&
		       tolower((unsigned char)hay[i]) == tolower((unsigned char)needle[i]))
			i++;
		if (i == n)
			return 1;
	}
	return n == 0;
}
