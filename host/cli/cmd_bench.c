#include <stdio.h>

#include "cli/cli.h"

void rx_usage_bench(void)
{
	printf("usage: retex bench\n");
}

int rx_cmd_bench(struct rx_ctx *ctx, int argc, char **argv)
{
	(void)argc;
	(void)argv;
	return rx_cli_fail(ctx, rx_error(ctx, RX_ERR_NOT_IMPLEMENTED, "bench: not built yet"));
}
