/* The SIMD knob (core/simd.h): which levels this build and CPU have. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "core/ctx_impl.h"
#include "core/simd.h"

static const char *const names[RX_SIMD_COUNT] = {"scalar", "sse2", "avx2", "avx512", "neon"};

const char *rx_simd_name(enum rx_simd s)
{
	return (unsigned)s < RX_SIMD_COUNT ? names[s] : "?";
}

enum rx_status rx_simd_parse(const char *name, enum rx_simd *out)
{
	for (int s = 0; name && s < RX_SIMD_COUNT; s++)
		if (!strcasecmp(name, names[s])) {
			*out = (enum rx_simd)s;
			return RX_OK;
		}
	return RX_ERR_INVALID_ARG;
}

int rx_simd_supported(enum rx_simd s)
{
	switch (s) {
	case RX_SIMD_SCALAR: return 1;
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
	case RX_SIMD_SSE2: return 1; /* x86-64's baseline */
	case RX_SIMD_AVX2: return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
	case RX_SIMD_AVX512:
		/* The kernels also use AVX2's integer forms on 256 bits (VL). */
		return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
		       __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl");
#endif
#if defined(__aarch64__)
	case RX_SIMD_NEON: return 1; /* AArch64's baseline */
#endif
	default: return 0;
	}
}

enum rx_simd rx_simd_best(void)
{
	static const enum rx_simd order[] = {RX_SIMD_AVX512, RX_SIMD_AVX2, RX_SIMD_NEON,
	                                     RX_SIMD_SSE2};

	for (size_t i = 0; i < sizeof(order) / sizeof(order[0]); i++)
		if (rx_simd_supported(order[i]))
			return order[i];
	return RX_SIMD_SCALAR;
}

enum rx_status rx_simd_from_env(enum rx_simd *out, char *msg, size_t n)
{
	const char *v = getenv("RETEX_SIMD");
	enum rx_simd s;

	if (!v || !*v) {
		*out = rx_simd_best();
		return RX_OK;
	}
	if (rx_simd_parse(v, &s) != RX_OK) {
		if (msg)
			snprintf(msg, n,
			         "RETEX_SIMD=%s: unknown level (scalar, sse2, avx2, avx512, neon)",
			         v);
		return RX_ERR_INVALID_ARG;
	}
	if (!rx_simd_supported(s)) {
		if (msg)
			snprintf(msg, n, "RETEX_SIMD=%s: this CPU or build has no %s (best: %s)", v,
			         names[s], names[rx_simd_best()]);
		return RX_ERR_UNSUPPORTED;
	}
	*out = s;
	return RX_OK;
}

void rx_simd_cpu_model(char *buf, size_t n)
{
	FILE *f = fopen("/proc/cpuinfo", "r");
	char line[256];

	if (!n)
		return;
	snprintf(buf, n, "unknown");
	if (!f)
		return;
	while (fgets(line, sizeof(line), f)) {
		char *c = strchr(line, ':');
		if (!c || strncmp(line, "model name", 10))
			continue;
		c++;
		while (*c == ' ' || *c == '\t')
			c++;
		c[strcspn(c, "\n")] = 0;
		snprintf(buf, n, "%s", c);
		break;
	}
	fclose(f);
}

enum rx_simd rx_ctx_simd(const struct rx_ctx *ctx)
{
	return ctx ? ctx->simd : rx_simd_best();
}

enum rx_status rx_ctx_set_simd(struct rx_ctx *ctx, enum rx_simd s)
{
	if (!ctx)
		return RX_ERR_INVALID_ARG;
	if (!rx_simd_supported(s))
		return rx_error(ctx, RX_ERR_UNSUPPORTED,
		                "simd: this CPU or build has no %s (best: %s)", rx_simd_name(s),
		                rx_simd_name(rx_simd_best()));
	ctx->simd = s;
	return RX_OK;
}

/* The public API's form (include/retex.h): levels by name. */
enum rx_status rx_ctx_set_simd_name(struct rx_ctx *ctx, const char *level)
{
	enum rx_simd s;

	if (!ctx)
		return RX_ERR_INVALID_ARG;
	if (!level || rx_simd_parse(level, &s) != RX_OK)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "simd: '%.32s': scalar, sse2, avx2, avx512 or neon",
		                level ? level : "(null)");
	return rx_ctx_set_simd(ctx, s);
}

const char *rx_ctx_simd_name(const struct rx_ctx *ctx)
{
	return rx_simd_name(rx_ctx_simd(ctx));
}
