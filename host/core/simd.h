/* retex core: the one SIMD knob. Every vector kernel (registration sums and
 * K products, spline rows, geodesic sweep) is written once, width-generic,
 * and instantiated per level; which level runs is the context's, read once
 * from RETEX_SIMD when the context is created (rx_ctx_set_simd changes it).
 * The scalar level runs each stage's plain C reference.
 *
 * Thread-safety: the rx_simd_* functions are pure (rx_simd_cpu_model reads
 * /proc/cpuinfo); the context's setting follows the context's rules. */
#ifndef RX_CORE_SIMD_H
#define RX_CORE_SIMD_H

#include <stddef.h>

#include "core/rx.h"

/* Ordered from narrow to wide within an architecture. */
enum rx_simd {
	RX_SIMD_SCALAR = 0, /* the C references */
	RX_SIMD_SSE2,       /* x86-64 baseline, 2 doubles */
	RX_SIMD_AVX2,       /* AVX2 + FMA, 4 doubles */
	RX_SIMD_AVX512,     /* AVX-512F + VL, 8 doubles */
	RX_SIMD_NEON,       /* AArch64 Advanced SIMD, 2 doubles */
	RX_SIMD_COUNT
};

/* "scalar", "sse2", "avx2", "avx512", "neon"; "?" out of range. */
const char *rx_simd_name(enum rx_simd s);
/* The level called name (case-insensitive); RX_ERR_INVALID_ARG for an
 * unknown name (out untouched). */
enum rx_status rx_simd_parse(const char *name, enum rx_simd *out);
/* 1 when this build has the level's kernels and this CPU runs them. */
int rx_simd_supported(enum rx_simd s);
/* The widest supported level (the default). */
enum rx_simd rx_simd_best(void);
/* RETEX_SIMD's level: the best when unset or empty; RX_ERR_INVALID_ARG for
 * an unknown name, RX_ERR_UNSUPPORTED for a level this CPU or build lacks,
 * with a sentence for the user in msg (n bytes; may be NULL). */
enum rx_status rx_simd_from_env(enum rx_simd *out, char *msg, size_t n);
/* The CPU's model name ("AMD EPYC", from /proc/cpuinfo) into buf, or
 * "unknown"; buf always terminated. */
void rx_simd_cpu_model(char *buf, size_t n);

/* The context's level. rx_ctx_set_simd: RX_ERR_UNSUPPORTED (and a
 * message) for a level rx_simd_supported denies, the setting unchanged. */
enum rx_simd rx_ctx_simd(const struct rx_ctx *ctx); /* NULL: rx_simd_best() */
enum rx_status rx_ctx_set_simd(struct rx_ctx *ctx, enum rx_simd s);

#endif
