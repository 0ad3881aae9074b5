#include <stdio.h>

#include "cli/cli.h"

void rx_usage_synth(void)
{
	printf("usage: retex synth\n");
}

int rx_cmd_synth(struct rx_ctx *ctx, int argc, char **argv)
{
	(void)argc;
	(void)argv;
	return rx_cli_fail(ctx, rx_error(ctx, RX_ERR_NOT_IMPLEMENTED, "synth: not built yet"));
}
