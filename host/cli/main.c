#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <errno.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include "cli/cli.h"
#include "core/registry.h"
#include "core/simd.h"

static const struct rx_cli_cmd commands[] = {
        {"demo", "generate scenes, retexture them, write a picture sheet", rx_cmd_demo,
         rx_usage_demo},
        {"run", "retexture a scene's garment with one or more flat garments", rx_cmd_run,
         rx_usage_run},
        {"serve", "serve try-ons over HTTP (docs/serving.md)", rx_cmd_serve, rx_usage_serve},
        {"worker", "serve try-on jobs from a Redis stream (docs/scaling.md)", rx_cmd_worker,
         rx_usage_worker},
        {"submit", "enqueue one try-on job on Redis, wait for it, write its files", rx_cmd_submit,
         rx_usage_submit},
        {"garments", "push a garment photo into the Redis catalogue", rx_cmd_garments,
         rx_usage_garments},
        {"synth", "write a synthetic scene, garment and ground truth", rx_cmd_synth,
         rx_usage_synth},
        {"capture", "read an RGB-D frame (.oni recording or OpenNI2 camera) as a scene",
         rx_cmd_capture, rx_usage_capture},
        {"segment", "garment mask and outer contour of a scene or garment bundle", rx_cmd_segment,
         rx_usage_segment},
        {"register", "match two contours, write the correspondences", rx_cmd_register,
         rx_usage_register},
        {"geodesic", "geodesic distances on a PLY or OBJ mesh", rx_cmd_geodesic, rx_usage_geodesic},
        {"map", "the photo pixel every garment pixel of a scene shows (thin-plate spline)",
         rx_cmd_map, rx_usage_map},
        {"render", "texture, shade and composite a scene's garment", rx_cmd_render,
         rx_usage_render},
        {"eval", "landmark and dense errors per garment type and method (Table 2)", rx_cmd_eval,
         rx_usage_eval},
        {"bench", "benchmark a stage, print numbers (JSON with --json)", rx_cmd_bench,
         rx_usage_bench},
        {"devices", "list the OpenCL and Vulkan devices and check each one", rx_cmd_devices,
         rx_usage_devices},
};
#define N_COMMANDS (sizeof(commands) / sizeof(commands[0]))

static void usage(FILE *f)
{
	fprintf(f, "usage: retex COMMAND [options]   (retex COMMAND --help for its options)\n\n"
	           "commands:\n");
	for (size_t i = 0; i < N_COMMANDS; i++)
		fprintf(f, "  %-9s %s\n", commands[i].name, commands[i].summary);
	fprintf(f, "\nenvironment:\n"
	           "  RETEX_CL_DEVICE  OpenCL device: index (as 'retex devices' lists) or name "
	           "substring\n"
	           "  RETEX_VK_DEVICE  Vulkan device: index or name substring\n"
	           "  RETEX_SIMD       CPU vector level: scalar, sse2, avx2, avx512, neon\n"
	           "                   (default: the widest this CPU has; --simd LEVEL, an\n"
	           "                   option of every command, sets it too)\n"
	           "\nexit codes: 0 success, 1 failure, 2 bad usage or bad input, 3 no usable "
	           "device\n");
}

int rx_cli_usage_error(const char *cmd, const char *fmt, ...)
{
	va_list ap;

	fprintf(stderr, "retex %s: usage error: ", cmd);
	va_start(ap, fmt);
	vfprintf(stderr, fmt, ap);
	va_end(ap);
	fprintf(stderr, " (see 'retex %s --help')\n", cmd);
	return 2;
}

int rx_cli_impl(const char *cmd, const char *opt, const struct rx_registry *r, const char *v,
                const struct rx_impl_entry **out)
{
	char msg[384];

	if (v && rx_registry_find(NULL, r, v, out) == RX_OK)
		return 0;
	rx_registry_unknown(r, v, msg, sizeof(msg));
	return rx_cli_usage_error(cmd, "%s: %s", opt, msg);
}

int rx_cli_fail(struct rx_ctx *ctx, enum rx_status st)
{
	const char *msg = rx_ctx_errmsg(ctx);

	if (!msg[0])
		msg = rx_status_str(st);
	fprintf(stderr, "retex: error: %s\n", msg);
	if (getenv("RETEX_DEBUG"))
		fprintf(stderr, "retex: (%s at %s)\n", rx_status_str(st), rx_ctx_errplace(ctx));
	switch (st) {
	case RX_ERR_INVALID_ARG:
	case RX_ERR_IO:
	case RX_ERR_FORMAT:
	case RX_ERR_LIMIT:
	case RX_ERR_UNSUPPORTED: return 2;
	case RX_ERR_NO_DEVICE:
	case RX_ERR_OPENCL:
	case RX_ERR_VULKAN: return 3;
	default: return 1;
	}
}

int rx_cli_parse_long(const char *s, long lo, long hi, long *out)
{
	char *end;
	long v;

	if (!s || !*s)
		return -1;
	errno = 0;
	v = strtol(s, &end, 10);
	if (errno || *end || v < lo || v > hi)
		return -1;
	*out = v;
	return 0;
}

/* Large buffers from the heap and kept there (glibc; elsewhere nothing).
 * Under glibc's defaults a frame's freed buffers went back to the kernel
 * (heap tops trimmed, blocks past the sliding mmap threshold unmapped) and
 * were faulted in and zeroed again by the next frame:
 *  - retex serve runs each try-on on the thread of its connection: ~3 600
 *    page faults a try-on, ~10 % of its CPU, a peak resident size that grew
 *    with the connections; so a few arenas shared by every thread (arenas:
 *    as many as try-ons at once, and one): 15 faults a try-on, peak resident
 *    275 -> 187 MB under scripts/loadtest.sh (docs/serving.md);
 *  - a program that tries on through the engine (as serve does) without
 *    these settings: ~4 000 faults a default-method frame, 7 with them, and
 *    the frame 8-10 % faster (docs/benchmarks.md, "Session 11"). run and
 *    bench took ~50 a frame either way; their set-up took 222 000 -> 35 000
 *    faults (bench pipeline).
 * Buffers up to 32 MiB come from the arenas, and up to 128 MiB stay free at
 * their tops. A process setting, so the program's and not the library's;
 * arenas 0 leaves their number to glibc. */
void rx_cli_malloc(int arenas)
{
#ifdef __GLIBC__
	if (arenas > 0)
		mallopt(M_ARENA_MAX, arenas);
	mallopt(M_MMAP_THRESHOLD, 32 << 20);
	mallopt(M_TRIM_THRESHOLD, 128 << 20);
#else
	(void)arenas;
#endif
}

int rx_cli_parse_double(const char *s, double *out)
{
	char *end;
	double v;

	if (!s || !*s)
		return -1;
	errno = 0;
	v = strtod(s, &end);
	if (errno || *end || v != v || v - v != 0)
		return -1;
	*out = v;
	return 0;
}

int rx_cli_parse_only;

/* --simd LEVEL (or --simd=LEVEL) anywhere after the command: taken out of
 * argv and put in RETEX_SIMD, so every context the command creates (a
 * try-on pool's too) reads the same level. 0, or 2 on a usage error. */
static int take_simd(const char *cmd, int *argc, char **argv)
{
	for (int a = 2; a < *argc; a++) {
		const char *v = NULL;
		int used = 1;
		if (!strcmp(argv[a], "--simd")) {
			if (a + 1 >= *argc)
				return rx_cli_usage_error(cmd, "--simd needs a level");
			v = argv[a + 1];
			used = 2;
		} else if (!strncmp(argv[a], "--simd=", 7)) {
			v = argv[a] + 7;
		} else {
			continue;
		}
		if (setenv("RETEX_SIMD", v, 1))
			return rx_cli_usage_error(cmd, "--simd: cannot set it");
		for (int b = a; b + used <= *argc; b++)
			argv[b] = argv[b + used]; /* argv[argc] is NULL: moved too */
		*argc -= used;
		a--;
	}
	return 0;
}

int rx_cli_main(int argc, char **argv)
{
	struct rx_ctx *ctx = NULL;
	int rc;

	if (argc < 2) {
		usage(stderr);
		return 2;
	}
	if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
		usage(stdout);
		return 0;
	}
	if (!strcmp(argv[1], "--version")) {
		printf("retex %s\n", RETEX_VERSION);
		return 0;
	}
	for (size_t i = 0; i < N_COMMANDS; i++) {
		if (strcmp(argv[1], commands[i].name))
			continue;
		for (int a = 2; a < argc; a++) {
			if (!strcmp(argv[a], "--help") || !strcmp(argv[a], "-h")) {
				commands[i].usage();
				return 0;
			}
		}
		enum rx_simd simd;
		enum rx_status st;
		char msg[160];
		if ((rc = take_simd(argv[1], &argc, argv)) != 0)
			return rc;
		/* A level the CPU lacks is the user's to fix: say so, not "out of
		 * memory". */
		if ((st = rx_simd_from_env(&simd, msg, sizeof(msg))) != RX_OK) {
			fprintf(stderr, "retex %s: error: %s\n", argv[1], msg);
			return st == RX_ERR_INVALID_ARG ? 2 : 3;
		}
		if (rx_ctx_create(&ctx) != RX_OK) {
			fprintf(stderr, "retex: error: out of memory\n");
			return 1;
		}
		rc = commands[i].run(ctx, argc - 1, argv + 1);
		rx_ctx_destroy(ctx);
		return rc;
	}
	fprintf(stderr, "retex: error: unknown command '%s' (see 'retex --help')\n", argv[1]);
	return 2;
}
