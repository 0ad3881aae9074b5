/*
 * Benchmarks: `retex bench STAGE [--json]`. Each benchmark runs every
 * implementation of its cases several times after a warm-up and reports the
 * median; with --json one object goes to stdout:
 *   {"bench": STAGE, "device": {"opencl": name, "vulkan": name, "cpus": n,
 *    "cpu": model name, "simd": level (core/simd.h)},
 *    "results": [{"case": str, "impl": str, "median_ms": f, "min_ms": f,
 *    "max_ms": f, "cpu_median_ms": f, "runs": n, ...}]}
 * A benchmark measures and never asserts a speed.
 */
#ifndef RX_BENCH_BENCH_H
#define RX_BENCH_BENCH_H

#include "core/rx.h"

#define RX_BENCH_MAX_METRICS 16

struct rx_bench_result {
	char case_name[64];
	char impl[32];
	double median_ms;
	double min_ms;
	double max_ms; /* the slowest run: on a shared host, the tail's size */
	/* The median run's process CPU time, every thread's: what another
	 * tenant's load (the hypervisor's steal) changes least. */
	double cpu_median_ms;
	int runs;
	int n_metrics;
	char metric_name[RX_BENCH_MAX_METRICS][48];
	double metric[RX_BENCH_MAX_METRICS];
};

struct rx_bench; /* opaque: collects results of one `retex bench` call */

struct rx_bench_opts {
	int runs;   /* timed runs per case (default 5) */
	int warmup; /* untimed runs first (default 1) */
	int json;   /* print JSON instead of a table */
	/* Only the implementation of this name (NULL: all). Not owned; must
	 * outlive the call. */
	const char *impl;
	/* Only the case of this name (NULL: all); the others' set-up may still
	 * run. Not owned, as impl. */
	const char *only_case;
	/* The pipeline stage's method (enum rx_map_method); -1: the paper's
	 * geodesic spline, as docs/benchmarks.md measured it. */
	int method;
};

/* The process's CPU time so far, every thread's, in ms (0 where the clock
 * cannot be read). */
double rx_bench_cpu_ms(void);

/* Whether opts->impl lets implementation impl run. */
int rx_bench_wants(const struct rx_bench *b, const char *impl);
/* Times fn(arg) opts->warmup + opts->runs times; fills r's timing fields.
 * Stops at the first failing call and returns its status. An implementation
 * (r->impl) that rx_bench_wants refuses, or a case (r->case_name) other than
 * opts->only_case, is not run: r->runs stays 0 and rx_bench_add drops it. */
enum rx_status rx_bench_time(struct rx_bench *b, enum rx_status (*fn)(void *arg), void *arg,
                             struct rx_bench_result *r);
/* Adds a named metric to a result (ignored past RX_BENCH_MAX_METRICS). */
void rx_bench_metric(struct rx_bench_result *r, const char *name, double value);
/* Appends a finished result to the report. */
enum rx_status rx_bench_add(struct rx_bench *b, const struct rx_bench_result *r);
struct rx_ctx *rx_bench_ctx(struct rx_bench *b);
const struct rx_bench_opts *rx_bench_options(struct rx_bench *b);

/* One benchmark per stage. */
struct rx_bench_def {
	const char *stage;
	const char *summary;
	enum rx_status (*run)(struct rx_bench *b);
};
/* NULL-terminated, defined in bench/registry.c. */
extern const struct rx_bench_def rx_bench_defs[];

/* Runs the named stage's benchmark and prints its report to stdout. */
enum rx_status rx_bench_main(struct rx_ctx *ctx, const char *stage, const struct rx_bench_opts *o);

/* A torus (R 0.3 m, r 0.1 m) of nu × nv vertices, two triangles a quad
 * (bench geodesic's large single-source case, bench simd's sweep). *m owned
 * by the caller (rx_mesh_free). */
struct rx_mesh;
enum rx_status rx_bench_torus(struct rx_ctx *ctx, uint32_t nu, uint32_t nv, struct rx_mesh *m);

#endif
