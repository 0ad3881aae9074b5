#include <stdio.h>

#include "cli/cli.h"

void rx_usage_demo(void)
{
	printf("usage: retex demo\n");
}

int rx_cmd_demo(struct rx_ctx *ctx, int argc, char **argv)
{
	(void)argc;
	(void)argv;
	return rx_cli_fail(ctx, rx_error(ctx, RX_ERR_NOT_IMPLEMENTED, "demo: not built yet"));
}
