/*
 * What every fuzz target shares. Each fuzz_NAME.c defines
 * LLVMFuzzerTestOneInput, built two ways (tests/fuzz/CMakeLists.txt): with
 * libFuzzer in the RETEX_FUZZ build (scripts/fuzz.sh), and with replay.c as a
 * plain program that feeds it every file of its corpus (ctest 850-869), so
 * the corpora are regression tests in every build. docs/fuzzing.md.
 */
#ifndef RX_TESTS_FUZZ_H
#define RX_TESTS_FUZZ_H

#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/rx.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* A copy of data with a NUL after it (the readers get that from rx_fs_read);
 * NULL when out of memory. Free with free(). */
static inline char *fuzz_strdup(const uint8_t *data, size_t size)
{
	char *s = malloc(size + 1);

	if (s) {
		if (size)
			memcpy(s, data, size);
		s[size] = '\0';
	}
	return s;
}

/* A reader must say why it refused: an error status comes with a message
 * (docs/hardening.md: one clear line). */
static inline void fuzz_check_error(const struct rx_ctx *ctx, enum rx_status st)
{
	if (st != RX_OK && !rx_ctx_errmsg(ctx)[0])
		abort();
}

#endif
