/* The CPU part of report.json's devices (cli.h). */
#include <stdio.h>

#include <cjson/cJSON.h>

#include "cli/cli.h"
#include "core/simd.h"

void rx_cli_report_cpu(struct rx_ctx *ctx, struct cJSON *devices)
{
	char cpu[128];

	rx_simd_cpu_model(cpu, sizeof(cpu));
	cJSON_AddStringToObject(devices, "cpu", cpu);
	cJSON_AddStringToObject(devices, "simd", rx_simd_name(rx_ctx_simd(ctx)));
}
