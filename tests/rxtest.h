/* A minimal test harness: checks that report the place and keep going, a
 * summary, and skips that say why (ctest sees exit code 77). */
#ifndef RX_TESTS_RXTEST_H
#define RX_TESTS_RXTEST_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "core/rx.h"

static int rxt_failures;
static int rxt_checks;

#define RXT_CHECK(cond, ...)                                                                       \
	do {                                                                                       \
		rxt_checks++;                                                                      \
		if (!(cond)) {                                                                     \
			rxt_failures++;                                                            \
			fprintf(stderr, "%s:%d: FAIL: %s: ", __FILE__, __LINE__, #cond);           \
			fprintf(stderr, __VA_ARGS__);                                              \
			fputc('\n', stderr);                                                       \
		}                                                                                  \
	} while (0)

/* A call that must return RX_OK; prints the context's message if not. */
#define RXT_OK(ctx, call)                                                                          \
	do {                                                                                       \
		enum rx_status rxt_st_ = (call);                                                   \
		RXT_CHECK(rxt_st_ == RX_OK, "%s -> %s: %s", #call, rx_status_str(rxt_st_),         \
		          rx_ctx_errmsg(ctx));                                                     \
	} while (0)

/* cond is evaluated once: it may have effects (mkdtemp fills its template,
 * rx_ctx_create allocates), so a second evaluation would fail or leak. */
#define RXT_REQUIRE(cond, ...)                                                                     \
	do {                                                                                       \
		int rxt_ok_ = !!(cond);                                                            \
		rxt_checks++;                                                                      \
		if (!rxt_ok_) {                                                                    \
			rxt_failures++;                                                            \
			fprintf(stderr, "%s:%d: FAIL: %s: ", __FILE__, __LINE__, #cond);           \
			fprintf(stderr, __VA_ARGS__);                                              \
			fputc('\n', stderr);                                                       \
			return rxt_done();                                                         \
		}                                                                                  \
	} while (0)

#define RXT_SKIP(...)                                                                              \
	do {                                                                                       \
		fprintf(stderr, "SKIP: ");                                                         \
		fprintf(stderr, __VA_ARGS__);                                                      \
		fputc('\n', stderr);                                                               \
		exit(77);                                                                          \
	} while (0)

static inline int rxt_done(void)
{
	fprintf(stderr, "%d checks, %d failed\n", rxt_checks, rxt_failures);
	return rxt_failures ? 1 : 0;
}

#endif
