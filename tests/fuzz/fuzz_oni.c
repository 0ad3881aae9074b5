/* .oni recordings through retex's own structural check (rx_oni_check_stream,
 * what rx_oni_check_file runs on the open file) on an fmemopen stream. Only
 * that check is fuzzed: it is what stands between a file and OpenNI2's
 * player, which trusts the sizes in a file (docs/fuzzing.md). */
#include <stdio.h>

#include "fuzz.h"
#include "io/oni_format.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static uint8_t empty[1];
	struct rx_ctx *ctx = NULL;
	FILE *f;
	enum rx_status st;

	/* fmemopen needs a non-empty buffer; an empty file is that with size 0. */
	f = fmemopen(size ? (void *)data : empty, size ? size : 1, "rb");
	if (!f)
		return 0;
	if (rx_ctx_create(&ctx) == RX_OK) {
		st = rx_oni_check_stream(ctx, "fuzz.oni", f, size);
		fuzz_check_error(ctx, st);
	}
	fclose(f);
	rx_ctx_destroy(ctx);
	return 0;
}
