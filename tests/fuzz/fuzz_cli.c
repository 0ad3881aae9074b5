/* The command line: the input is split into arguments at NUL and newline
 * bytes and run through the dispatcher (rx_cli_main, what main() runs) with
 * rx_cli_parse_only set, so every command parses and checks its options and
 * returns before doing any work (no file is read or written, no device
 * opened). An exit code outside 0..3 or a crash is a finding. */
#include <stdio.h>

#include "cli/cli.h"
#include "fuzz.h"

#define MAX_ARGS 64

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	char *argv[MAX_ARGS + 2];
	char *text = fuzz_strdup(data, size);
	int argc = 1, rc;

	if (!text)
		return 0;
	argv[0] = (char *)"retex";
	for (size_t i = 0, start = 0; i <= size && argc <= MAX_ARGS; i++) {
		if (i == size || text[i] == '\0' || text[i] == '\n') {
			text[i] = '\0';
			argv[argc++] = text + start;
			start = i + 1;
		}
	}
	argv[argc] = NULL;
	rx_cli_parse_only = 1;
	rc = rx_cli_main(argc, argv);
	if (rc < 0 || rc > 3)
		abort();
	fflush(stdout);
	free(text);
	return 0;
}
