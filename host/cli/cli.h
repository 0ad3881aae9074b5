/* The retex command: one function per subcommand, all listed in main.c. */
#ifndef RX_CLI_CLI_H
#define RX_CLI_CLI_H

#include "core/rx.h"
#include "io/bundle.h"

struct rx_cli_cmd {
	const char *name;
	const char *summary;
	/* argv[0] is the subcommand name; returns the process exit code. */
	int (*run)(struct rx_ctx *ctx, int argc, char **argv);
	void (*usage)(void);
};

int rx_cmd_synth(struct rx_ctx *ctx, int argc, char **argv);
void rx_usage_synth(void);
int rx_cmd_bench(struct rx_ctx *ctx, int argc, char **argv);
void rx_usage_bench(void);
int rx_cmd_demo(struct rx_ctx *ctx, int argc, char **argv);
void rx_usage_demo(void);
int rx_cmd_devices(struct rx_ctx *ctx, int argc, char **argv);
void rx_usage_devices(void);
int rx_cmd_register(struct rx_ctx *ctx, int argc, char **argv);
void rx_usage_register(void);
int rx_cmd_render(struct rx_ctx *ctx, int argc, char **argv);
void rx_usage_render(void);
int rx_cmd_geodesic(struct rx_ctx *ctx, int argc, char **argv);
void rx_usage_geodesic(void);
int rx_cmd_capture(struct rx_ctx *ctx, int argc, char **argv);
void rx_usage_capture(void);

/* retex synth --oni: writes frames of a slowly swaying scene (synth_oni.c). */
struct rx_synth_params;
/* A flat photo (PNG or JPEG, RGB) as a garment of type: its mask from
 * rx_segment_garment. *g owned by the caller (rx_garment_free). */
enum rx_status rx_cli_photo_garment(struct rx_ctx *ctx, const char *file, enum rx_garment_type type,
                                    struct rx_garment *g);
enum rx_status rx_cli_synth_oni(struct rx_ctx *ctx, const struct rx_synth_params *p,
                                const char *path, long frames);
int rx_cmd_serve(struct rx_ctx *ctx, int argc, char **argv);
void rx_usage_serve(void);
/* retex worker, submit, garments: the Redis Streams queue (docs/scaling.md). */
int rx_cmd_worker(struct rx_ctx *ctx, int argc, char **argv);
void rx_usage_worker(void);
int rx_cmd_submit(struct rx_ctx *ctx, int argc, char **argv);
void rx_usage_submit(void);
int rx_cmd_garments(struct rx_ctx *ctx, int argc, char **argv);
void rx_usage_garments(void);
int rx_cmd_run(struct rx_ctx *ctx, int argc, char **argv);
void rx_usage_run(void);
int rx_cmd_map(struct rx_ctx *ctx, int argc, char **argv);
void rx_usage_map(void);
int rx_cmd_segment(struct rx_ctx *ctx, int argc, char **argv);
void rx_usage_segment(void);
int rx_cmd_eval(struct rx_ctx *ctx, int argc, char **argv);
void rx_usage_eval(void);

/* Prints "retex: error: <message>" for the context's error and returns the exit
 * code for st: 2 for bad usage or input, 3 for devices, 1 otherwise. */
int rx_cli_fail(struct rx_ctx *ctx, enum rx_status st);
/* "retex CMD: usage error: ..." then returns 2. */
int rx_cli_usage_error(const char *cmd, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* An implementation option's value looked up in a stage's table
 * (core/registry.h): 0 and *out, or "retex CMD: usage error: OPT: unknown
 * <stage> implementation 'v' (have: ...)" and 2. */
struct rx_registry;
struct rx_impl_entry;
int rx_cli_impl(const char *cmd, const char *opt, const struct rx_registry *r, const char *v,
                const struct rx_impl_entry **out);

/* The whole command line as main() takes it (main.c); returns the exit code. */
int rx_cli_main(int argc, char **argv);
/* When set (the command-line fuzzer, tests/fuzz/fuzz_cli.c), every command
 * returns 0 right after parsing and checking its options, before any work. */
extern int rx_cli_parse_only;

struct cJSON;
/* Adds "cpu" (the model name) and "simd" (the context's level) to a
 * report's devices object. */
void rx_cli_report_cpu(struct rx_ctx *ctx, struct cJSON *devices);

/* The allocator's settings for frames run one after another (glibc;
 * elsewhere nothing): see main.c. arenas > 0 caps glibc's arenas (a server
 * with that many try-ons at once, and one). A process setting, so the
 * program's and not the library's: main() sets it for every command. */
void rx_cli_malloc(int arenas);

/* Option parsing helpers: parse a whole string as a number or fail. */
int rx_cli_parse_long(const char *s, long lo, long hi, long *out);
int rx_cli_parse_double(const char *s, double *out);

#endif
