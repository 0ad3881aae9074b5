/* retex bench STAGE: run a benchmark, print numbers. */
#include <stdio.h>
#include <string.h>

#include "bench/bench.h"
#include "cli/cli.h"
#include "pipeline/map.h"

void rx_usage_bench(void)
{
	printf("usage: retex bench STAGE [--json] [--runs N] [--warmup N] [--impl NAME]\n"
	       "                   [--case NAME] [--method M]\n"
	       "\n"
	       "Runs each implementation of the stage's cases --warmup times untimed, then --runs\n"
	       "times, and prints the median, the fastest and the slowest run, and the median\n"
	       "of the runs' process CPU time (every thread's; what another tenant's load changes\n"
	       "least). With --json: one JSON object on stdout, {\"bench\", \"device\":\n"
	       "{\"opencl\", \"vulkan\", \"cpus\", \"cpu\", \"simd\"}, \"results\": [{\"case\", "
	       "\"impl\",\n"
	       "\"median_ms\", \"min_ms\", \"max_ms\", \"cpu_median_ms\", \"runs\", ...}]} (cpu: "
	       "the\n"
	       "CPU's model name; simd: the vector level, RETEX_SIMD or --simd). Benchmarks\n"
	       "measure; they never judge. --impl NAME times only the implementation called NAME\n"
	       "(as the report names it, e.g. cpu, opencl, cpu+vulkan; in bench simd a level):\n"
	       "for a profiler. --case NAME times only that case (e.g. frame). --method M: the\n"
	       "pipeline stage's method ('default' as retex run's; geodesic, the paper's,\n"
	       "without it).\n"
	       "\n"
	       "stages:\n");
	for (const struct rx_bench_def *d = rx_bench_defs; d->stage; d++)
		printf("  %-10s %s\n", d->stage, d->summary);
}

int rx_cmd_bench(struct rx_ctx *ctx, int argc, char **argv)
{
	struct rx_bench_opts o = {.runs = 5, .warmup = 1, .method = -1};
	const char *stage = NULL;
	long n;
	enum rx_status st;

	for (int i = 1; i < argc; i++) {
		if (!strcmp(argv[i], "--json")) {
			o.json = 1;
		} else if (!strcmp(argv[i], "--runs")) {
			if (rx_cli_parse_long(i + 1 < argc ? argv[i + 1] : NULL, 1, 1000, &n))
				return rx_cli_usage_error("bench", "--runs takes 1..1000");
			o.runs = (int)n;
			i++;
		} else if (!strcmp(argv[i], "--warmup")) {
			if (rx_cli_parse_long(i + 1 < argc ? argv[i + 1] : NULL, 0, 100, &n))
				return rx_cli_usage_error("bench", "--warmup takes 0..100");
			o.warmup = (int)n;
			i++;
		} else if (!strcmp(argv[i], "--method")) {
			enum rx_map_method m;
			if (i + 1 >= argc || rx_map_method_parse(argv[i + 1], &m))
				return rx_cli_usage_error("bench",
				                          "--method takes a method as 'retex "
				                          "run' does (default, geodesic, ...)");
			o.method = (int)m;
			i++;
		} else if (!strcmp(argv[i], "--case")) {
			if (i + 1 >= argc || !argv[i + 1][0])
				return rx_cli_usage_error("bench", "--case takes a name");
			o.only_case = argv[++i];
		} else if (!strcmp(argv[i], "--impl")) {
			if (i + 1 >= argc || !argv[i + 1][0])
				return rx_cli_usage_error("bench", "--impl takes a name");
			o.impl = argv[++i];
		} else if (argv[i][0] == '-' || stage) {
			return rx_cli_usage_error("bench", "unexpected '%s'", argv[i]);
		} else {
			stage = argv[i];
		}
	}
	if (!stage)
		return rx_cli_usage_error("bench", "name a stage");
	if (rx_cli_parse_only)
		return 0;
	st = rx_bench_main(ctx, stage, &o);
	return st == RX_OK ? 0 : rx_cli_fail(ctx, st);
}
