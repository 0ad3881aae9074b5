/* The benchmark runner: timing, medians, and the report (a table, or one
 * JSON object with --json). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "bench/bench.h"
#include "core/cl.h"
#include "core/simd.h"
#include "core/vk.h"

struct rx_bench {
	struct rx_ctx *ctx;
	struct rx_bench_opts opts;
	struct rx_bench_result *results;
	size_t n, cap;
};

struct rx_ctx *rx_bench_ctx(struct rx_bench *b)
{
	return b->ctx;
}

const struct rx_bench_opts *rx_bench_options(struct rx_bench *b)
{
	return &b->opts;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y;
}

int rx_bench_wants(const struct rx_bench *b, const char *impl)
{
	return !b->opts.impl || !strcmp(b->opts.impl, impl);
}

/* Whether result r's case and implementation are the ones asked for. */
static int wanted(const struct rx_bench *b, const struct rx_bench_result *r)
{
	return rx_bench_wants(b, r->impl) &&
	       (!b->opts.only_case || !strcmp(b->opts.only_case, r->case_name));
}

double rx_bench_cpu_ms(void)
{
	struct timespec ts;

	if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts))
		return 0;
	return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

static double median_of(double *t, int n)
{
	qsort(t, (size_t)n, sizeof(double), cmp_double);
	return n % 2 ? t[n / 2] : 0.5 * (t[n / 2 - 1] + t[n / 2]);
}

enum rx_status rx_bench_time(struct rx_bench *b, enum rx_status (*fn)(void *arg), void *arg,
                             struct rx_bench_result *r)
{
	int runs = b->opts.runs > 0 ? b->opts.runs : 5;
	double *t = rx_alloc_array(2 * (size_t)runs, sizeof(double)), *cpu = t + runs;
	enum rx_status st = RX_OK;

	if (!wanted(b, r)) {
		free(t);
		r->runs = 0;
		return RX_OK;
	}
	if (!t)
		return rx_error(b->ctx, RX_ERR_NOMEM, "bench: out of memory");
	for (int i = 0; i < b->opts.warmup && st == RX_OK; i++)
		st = fn(arg);
	for (int i = 0; i < runs && st == RX_OK; i++) {
		double c0 = rx_bench_cpu_ms(), t0 = rx_now_ms();
		st = fn(arg);
		t[i] = rx_now_ms() - t0;
		cpu[i] = rx_bench_cpu_ms() - c0;
	}
	if (st == RX_OK) {
		r->runs = runs;
		r->median_ms = median_of(t, runs);
		r->min_ms = t[0];
		r->max_ms = t[runs - 1];
		r->cpu_median_ms = median_of(cpu, runs);
	}
	free(t);
	return st;
}

void rx_bench_metric(struct rx_bench_result *r, const char *name, double value)
{
	if (r->n_metrics >= RX_BENCH_MAX_METRICS)
		return;
	snprintf(r->metric_name[r->n_metrics], sizeof(r->metric_name[0]), "%s", name);
	r->metric[r->n_metrics++] = value;
}

enum rx_status rx_bench_add(struct rx_bench *b, const struct rx_bench_result *r)
{
	if (!r->runs && !wanted(b, r))
		return RX_OK;
	if (b->n == b->cap) {
		size_t cap = b->cap ? 2 * b->cap : 16;
		struct rx_bench_result *p = rx_realloc_array(b->results, cap, sizeof(*p));
		if (!p)
			return rx_error(b->ctx, RX_ERR_NOMEM, "bench: out of memory");
		b->results = p;
		b->cap = cap;
	}
	b->results[b->n++] = *r;
	if (!b->opts.json) {
		printf("  %-16s %-10s median %10.3f ms  min %10.3f ms  max %10.3f ms  (%d runs)  "
		       "cpu %.3f ms",
		       r->case_name, r->impl, r->median_ms, r->min_ms, r->max_ms, r->runs,
		       r->cpu_median_ms);
		for (int i = 0; i < r->n_metrics; i++)
			printf("  %s=%g", r->metric_name[i], r->metric[i]);
		printf("\n");
		fflush(stdout);
	}
	return RX_OK;
}

/* Device names for the report; "none" (with the reason on stderr when
 * asked for a table) where a device cannot be opened. */
static void device_names(struct rx_ctx *ctx, char *cl, size_t ncl, char *vk, size_t nvk)
{
	struct rx_cl *c;
	struct rx_vk *v;

	if (rx_cl_get(ctx, &c) == RX_OK)
		snprintf(cl, ncl, "%s", rx_cl_info(c)->name);
	else
		snprintf(cl, ncl, "none");
	if (rx_vk_get(ctx, &v) == RX_OK)
		snprintf(vk, nvk, "%s", rx_vk_info(v)->name);
	else
		snprintf(vk, nvk, "none");
	rx_ctx_clear_error(ctx);
}

/* A metric named "group.key" goes into the object "group" ("stages_ms.tps":
 * {"stages_ms": {"tps": ...}}); any other name is a plain key. */
static void add_metric(cJSON *o, const char *name, double v)
{
	const char *dot = strchr(name, '.');
	char group[48];
	cJSON *g;

	if (!dot || dot == name || !dot[1] || (size_t)(dot - name) >= sizeof(group)) {
		cJSON_AddNumberToObject(o, name, v);
		return;
	}
	snprintf(group, sizeof(group), "%.*s", (int)(dot - name), name);
	g = cJSON_GetObjectItemCaseSensitive(o, group);
	if (!g)
		g = cJSON_AddObjectToObject(o, group);
	if (cJSON_IsObject(g))
		cJSON_AddNumberToObject(g, dot + 1, v);
}

static enum rx_status print_json(struct rx_bench *b, const char *stage, const char *cl,
                                 const char *vk)
{
	cJSON *root = cJSON_CreateObject(), *dev, *res;
	char *text;

	if (!root)
		return rx_error(b->ctx, RX_ERR_NOMEM, "bench: out of memory");
	cJSON_AddStringToObject(root, "bench", stage);
	dev = cJSON_AddObjectToObject(root, "device");
	cJSON_AddStringToObject(dev, "opencl", cl);
	cJSON_AddStringToObject(dev, "vulkan", vk);
	cJSON_AddNumberToObject(dev, "cpus", (double)sysconf(_SC_NPROCESSORS_ONLN));
	{
		char cpu[128];
		rx_simd_cpu_model(cpu, sizeof(cpu));
		cJSON_AddStringToObject(dev, "cpu", cpu);
		/* The level the context ran (RETEX_SIMD, --simd; bench simd sets
		 * each in turn and puts it back). */
		cJSON_AddStringToObject(dev, "simd", rx_simd_name(rx_ctx_simd(b->ctx)));
	}
	res = cJSON_AddArrayToObject(root, "results");
	for (size_t i = 0; i < b->n; i++) {
		const struct rx_bench_result *r = &b->results[i];
		cJSON *o = cJSON_CreateObject();
		cJSON_AddStringToObject(o, "case", r->case_name);
		cJSON_AddStringToObject(o, "impl", r->impl);
		cJSON_AddNumberToObject(o, "median_ms", r->median_ms);
		cJSON_AddNumberToObject(o, "min_ms", r->min_ms);
		cJSON_AddNumberToObject(o, "max_ms", r->max_ms);
		cJSON_AddNumberToObject(o, "cpu_median_ms", r->cpu_median_ms);
		cJSON_AddNumberToObject(o, "runs", r->runs);
		for (int m = 0; m < r->n_metrics; m++)
			add_metric(o, r->metric_name[m], r->metric[m]);
		cJSON_AddItemToArray(res, o);
	}
	text = cJSON_PrintUnformatted(root);
	cJSON_Delete(root);
	if (!text)
		return rx_error(b->ctx, RX_ERR_NOMEM, "bench: out of memory");
	printf("%s\n", text);
	free(text);
	return RX_OK;
}

enum rx_status rx_bench_main(struct rx_ctx *ctx, const char *stage, const struct rx_bench_opts *o)
{
	struct rx_bench b = {ctx, *o, NULL, 0, 0};
	const struct rx_bench_def *def = NULL;
	char cl[256], vk[256];
	enum rx_status st;

	for (const struct rx_bench_def *d = rx_bench_defs; d->stage; d++)
		if (!strcmp(d->stage, stage))
			def = d;
	if (!def)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "bench: no benchmark '%s' (see 'retex bench --help')", stage);
	device_names(ctx, cl, sizeof(cl), vk, sizeof(vk));
	if (!b.opts.json) {
		char cpu[128];
		rx_simd_cpu_model(cpu, sizeof(cpu));
		printf("bench %s (OpenCL: %s; Vulkan: %s; %ld CPUs: %s, SIMD %s)\n", stage, cl, vk,
		       sysconf(_SC_NPROCESSORS_ONLN), cpu, rx_simd_name(rx_ctx_simd(ctx)));
	}
	st = def->run(&b);
	/* Not an error: an implementation this machine lacks (opencl without
	 * a device) gives an empty report, so that scripts can ask for it. */
	if (st == RX_OK && (b.opts.impl || b.opts.only_case) && !b.n)
		fprintf(stderr, "retex bench %s: no case ran (--impl %s, --case %s)\n", stage,
		        b.opts.impl ? b.opts.impl : "any",
		        b.opts.only_case ? b.opts.only_case : "any");
	if (st == RX_OK && b.opts.json)
		st = print_json(&b, stage, cl, vk);
	free(b.results);
	return st;
}
