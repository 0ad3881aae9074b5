#include <stdio.h>

#include "cli/cli.h"

void rx_usage_devices(void)
{
	printf("usage: retex devices\n");
}

int rx_cmd_devices(struct rx_ctx *ctx, int argc, char **argv)
{
	(void)argc;
	(void)argv;
	return rx_cli_fail(ctx, rx_error(ctx, RX_ERR_NOT_IMPLEMENTED, "devices: not built yet"));
}
