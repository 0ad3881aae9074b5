/* retex bench pipeline: the whole pipeline as `retex run` does it (the
 * library's pipeline call, host/pipeline/pipeline.h), on
 * one synthetic 512x424 t-shirt scene, on a warm context (devices opened,
 * kernels built and the renderer made before the timing).
 *
 * Segmentation is out: scene and garment use their bundles' given masks
 * (rx_map_opts.use_given_mask), so no GrabCut runs; tracing and resampling
 * the contours of those masks is in (stages "segment", "segment_garment").
 * Generating the scene and reading or writing files are out.
 *
 * case frame: one frame end to end, per run: the scene's part (contours,
 * mesh, geodesic fields) and one garment (contours, registration, spline,
 * texture upload, shading, raster, composite); stages_ms.* are per-stage
 * medians over the runs.
 * case catalogue20: the same scene with 20 flat garments of other seeds;
 * the scene's part is made once outside the timing (scene_ms), each run
 * tries all 20 (rx_pipeline_run_on: side by side on CPU compute, as run
 * does): garments_per_s = 20 / median.
 * peak_rss_mb is the peak resident size during the case (the kernel's
 * high-water mark, reset at the case's start; frame: from opening the
 * devices on, so building kernels is in it): the inputs held for all cases
 * (resident_before_mb) plus what the case uses; where the mark cannot be
 * reset, the process's whole peak. setup_peak_rss_mb is the peak of
 * generating the inputs (before the first case; the reset also resets
 * getrusage's figure).
 *
 * impls: cpu (geodesic, spline and render on the CPU: run --device cpu
 * --render cpu), cpu+vulkan (render on Vulkan: run's default), opencl+vulkan
 * (geodesic fields and spline on OpenCL: run --device opencl). Registration
 * is on the CPU in all three, as in run. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

#include "bench/bench.h"
#include "pipeline/pipeline.h"
#include "synth/synth.h"

#define N_CATALOGUE  20
#define N_FRAME_STG  (3 + RX_TRYON_N_STAGES)
#define MAX_RECORDED 1200

static const char *const frame_stage_names[N_FRAME_STG] = {
        "stages_ms.segment",  "stages_ms.mesh", "stages_ms.geodesic", "stages_ms.segment_garment",
        "stages_ms.register", "stages_ms.tps",  "stages_ms.render"};

struct pipe_case {
	struct rx_ctx *ctx;
	const struct rx_scene *scene;
	const struct rx_garment *garments;
	size_t n_garments;
	struct rx_map_opts opts;
	enum rx_map_method method;     /* --method; the paper's without it */
	struct rx_pipeline *pl;        /* as `retex run` schedules it */
	const struct rx_garment **gp;  /* garments[k], for the pipeline */
	struct rx_map_scene *ms;       /* catalogue: made once */
	double (*stages)[N_FRAME_STG]; /* frame: per call, warm-up included */
	size_t calls;
	size_t vertices;
	double setup_rss_mb; /* peak after generating the inputs */
};

/* The frame case's record of one call. */
static enum rx_status record_frame(void *arg, struct rx_ctx *ctx, size_t k,
                                   const struct rx_garment *g, struct rx_map_scene *ms,
                                   struct rx_tryon *t)
{
	struct pipe_case *c = arg;

	(void)ctx, (void)k, (void)g;
	if (c->calls < MAX_RECORDED) {
		double *s = c->stages[c->calls++];
		memcpy(s, rx_map_scene_times(ms), 3 * sizeof(double));
		memcpy(s + 3, t->stages_ms, RX_TRYON_N_STAGES * sizeof(double));
		c->vertices = rx_map_scene_mesh(ms)->n_vertices;
	}
	return RX_OK;
}

static enum rx_status run_frame(void *arg)
{
	struct pipe_case *c = arg;
	struct rx_pipeline_io io = {NULL, c->gp, record_frame, c};

	return rx_pipeline_run(c->pl, c->scene, 1, &io, NULL);
}

static enum rx_status run_catalogue(void *arg)
{
	struct pipe_case *c = arg;
	struct rx_pipeline_io io = {NULL, c->gp, NULL, NULL};

	return rx_pipeline_run_on(c->pl, c->ms, c->scene, c->n_garments, &io, NULL);
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y;
}

/* Median of stage j over the timed calls (the last runs of calls). */
static double stage_median(const struct pipe_case *c, int runs, int j)
{
	double v[MAX_RECORDED];
	size_t n = 0;

	for (size_t i = c->calls > (size_t)runs ? c->calls - (size_t)runs : 0; i < c->calls; i++)
		v[n++] = c->stages[i][j];
	if (!n)
		return 0;
	qsort(v, n, sizeof(double), cmp_double);
	return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static double peak_rss_mb(void)
{
	struct rusage ru;
	return getrusage(RUSAGE_SELF, &ru) == 0 ? (double)ru.ru_maxrss / 1024.0 : 0; /* KiB */
}

/* A field of /proc/self/status in MiB ("VmHWM", "VmRSS"); -1 where there is
 * none (not Linux). */
static double proc_status_mb(const char *field)
{
	FILE *f = fopen("/proc/self/status", "r");
	char line[256];
	size_t n = strlen(field);
	double kb = -1;

	if (!f)
		return -1;
	while (fgets(line, sizeof(line), f))
		if (!strncmp(line, field, n) && line[n] == ':') {
			kb = strtod(line + n + 1, NULL);
			break;
		}
	fclose(f);
	return kb < 0 ? -1 : kb / 1024.0;
}

/* Starts a case's peak: the kernel's high-water mark of the resident size
 * goes back to the current size (Linux >= 4.0: "5" to clear_refs), so the
 * case's peak is not hidden by generating the inputs, which peaks higher
 * than most cases. Returns 0 when reset. */
static int peak_reset(void)
{
	FILE *f = fopen("/proc/self/clear_refs", "w");
	int bad;

	if (!f)
		return -1;
	bad = fputs("5", f) < 0;
	bad |= fclose(f) != 0;
	return bad ? -1 : 0;
}

/* The memory metrics of a case begun with peak_reset (reset: its result):
 * peak_rss_mb and resident_before_mb, the resident size at its start
 * (inputs, earlier cases' leftovers). */
static void memory_metrics(struct rx_bench_result *r, int reset, double before_mb)
{
	double hwm = proc_status_mb("VmHWM");

	rx_bench_metric(r, "peak_rss_mb", reset == 0 && hwm > 0 ? hwm : peak_rss_mb());
	rx_bench_metric(r, "resident_before_mb", before_mb);
}

struct pipe_impl {
	const char *name;
	enum rx_impl compute, render;
};

/* Both cases on one implementation; a device that does not open skips it. */
static enum rx_status run_impl(struct rx_bench *b, const struct pipe_impl *im, struct pipe_case *c)
{
	struct rx_ctx *ctx = rx_bench_ctx(b);
	int runs = rx_bench_options(b)->runs > 0 ? rx_bench_options(b)->runs : 5;
	struct rx_bench_result r;
	struct rx_pipeline_opts po;
	enum rx_status st;
	double t0, before_mb;
	int reset;

	if (!rx_bench_wants(b, im->name))
		return RX_OK;
	c->opts.impl = im->compute;
	c->calls = 0;
	/* The frame case's peak includes opening the devices and building the
	 * kernels (PoCL compiles with LLVM where its cache is cold). */
	before_mb = proc_status_mb("VmRSS");
	reset = peak_reset();
	rx_pipeline_defaults(&po);
	po.render = im->render;
	po.render_fallback = 0; /* a missing device skips the impl instead */
	po.map = c->opts;
	po.method = c->method;
	st = rx_pipeline_create(ctx, &po, &c->pl);
	if (st == RX_OK && im->compute == RX_IMPL_OPENCL) {
		struct rx_tps *tps = NULL; /* the device opens here, not in the first run */
		st = rx_tps_create(ctx, RX_IMPL_OPENCL, &tps);
		rx_tps_destroy(tps);
	}
	if (st == RX_ERR_NO_DEVICE || st == RX_ERR_OPENCL || st == RX_ERR_VULKAN) {
		fprintf(stderr, "retex bench pipeline: %s skipped: %s\n", im->name,
		        rx_ctx_errmsg(ctx));
		rx_ctx_clear_error(ctx);
		st = RX_OK;
		goto out;
	}
	if (st != RX_OK)
		goto out;

	memset(&r, 0, sizeof(r));
	snprintf(r.case_name, sizeof(r.case_name), "frame");
	snprintf(r.impl, sizeof(r.impl), "%s", im->name);
	if ((st = rx_bench_time(b, run_frame, c, &r)) != RX_OK)
		goto out;
	for (int j = 0; j < N_FRAME_STG; j++)
		rx_bench_metric(&r, frame_stage_names[j], stage_median(c, runs, j));
	rx_bench_metric(&r, "vertices", (double)c->vertices);
	memory_metrics(&r, reset, before_mb);
	rx_bench_metric(&r, "setup_peak_rss_mb", c->setup_rss_mb);
	if ((st = rx_bench_add(b, &r)) != RX_OK)
		goto out;

	memset(&r, 0, sizeof(r));
	snprintf(r.case_name, sizeof(r.case_name), "catalogue%d", N_CATALOGUE);
	snprintf(r.impl, sizeof(r.impl), "%s", im->name);
	before_mb = proc_status_mb("VmRSS");
	reset = peak_reset();
	/* As `retex run` does with several garments: side by side where the
	 * compute is on the CPU. */
	if ((st = rx_pipeline_prepare(c->pl, c->n_garments)) != RX_OK)
		goto out;
	t0 = rx_now_ms();
	if ((st = rx_map_scene_create(ctx, c->scene, &c->opts, &c->ms)) != RX_OK)
		goto out;
	rx_bench_metric(&r, "scene_ms", rx_now_ms() - t0);
	if ((st = rx_bench_time(b, run_catalogue, c, &r)) != RX_OK)
		goto out;
	rx_bench_metric(&r, "garments", (double)c->n_garments);
	rx_bench_metric(&r, "side_by_side", rx_pipeline_side_by_side(c->pl));
	rx_bench_metric(&r, "garments_per_s", (double)c->n_garments / (r.median_ms / 1000.0));
	memory_metrics(&r, reset, before_mb);
	rx_bench_metric(&r, "setup_peak_rss_mb", c->setup_rss_mb);
	st = rx_bench_add(b, &r);
out:
	rx_map_scene_destroy(c->ms);
	c->ms = NULL;
	rx_pipeline_destroy(c->pl);
	c->pl = NULL;
	return st;
}

enum rx_status rx_bench_pipeline(struct rx_bench *b)
{
	static const struct pipe_impl impls[] = {
	        {"cpu", RX_IMPL_CPU, RX_IMPL_CPU},
	        {"cpu+vulkan", RX_IMPL_CPU, RX_IMPL_VULKAN},
	        {"opencl+vulkan", RX_IMPL_OPENCL, RX_IMPL_VULKAN},
	};
	struct rx_ctx *ctx = rx_bench_ctx(b);
	struct rx_synth_params p;
	struct rx_synth_out so;
	struct rx_garment *garments = NULL;
	struct pipe_case c;
	enum rx_status st;

	memset(&so, 0, sizeof(so));
	memset(&c, 0, sizeof(c));
	garments = rx_alloc_array(N_CATALOGUE, sizeof(*garments));
	c.stages = rx_alloc_array(MAX_RECORDED, sizeof(*c.stages));
	c.gp = rx_alloc_array(N_CATALOGUE, sizeof(*c.gp));
	if (!garments || !c.stages || !c.gp) {
		st = rx_error(ctx, RX_ERR_NOMEM, "bench pipeline: out of memory");
		goto done;
	}
	/* The catalogue: flat garments of other seeds, the rest of each
	 * generated scene dropped at once. Garment 0 is the scene's own. */
	rx_synth_defaults(&p, RX_GARMENT_TSHIRT, 1);
	if ((st = rx_synth_generate(ctx, &p, &so)) != RX_OK)
		goto done;
	garments[0] = so.garment;
	memset(&so.garment, 0, sizeof(so.garment));
	for (int k = 1; k < N_CATALOGUE && st == RX_OK; k++) {
		struct rx_synth_out g;
		rx_synth_defaults(&p, RX_GARMENT_TSHIRT, (uint64_t)(100 + k));
		if ((st = rx_synth_generate(ctx, &p, &g)) != RX_OK)
			break;
		garments[k] = g.garment;
		memset(&g.garment, 0, sizeof(g.garment));
		rx_synth_free(&g);
	}
	c.ctx = ctx;
	c.scene = &so.scene;
	c.garments = garments;
	for (int k = 0; k < N_CATALOGUE; k++)
		c.gp[k] = &garments[k];
	c.n_garments = N_CATALOGUE;
	rx_map_defaults(&c.opts);
	c.opts.use_given_mask = 1;
	c.method = rx_bench_options(b)->method >= 0
	                   ? (enum rx_map_method)rx_bench_options(b)->method
	                   : RX_MAP_GEODESIC;
	c.setup_rss_mb = peak_rss_mb();
	for (size_t i = 0; i < sizeof(impls) / sizeof(impls[0]) && st == RX_OK; i++)
		st = run_impl(b, &impls[i], &c);
done:
	for (int k = 0; garments && k < N_CATALOGUE; k++)
		rx_garment_free(&garments[k]);
	free(garments);
	free(c.stages);
	free(c.gp);
	rx_synth_free(&so);
	return st;
}
