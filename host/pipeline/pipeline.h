/*
 * The try-on pipeline: one scene with N garments gives N results, and the
 * scheduling policy lives here, once, for `retex run`, `retex bench
 * pipeline` and the public API (include/retex.h) alike:
 *  - one garment: its contours and registration beside the scene's mesh and
 *    geodesic fields (rx_tryon_frame, the frame split);
 *  - several garments with the compute on the CPU and more than one thread:
 *    the scene's part once, then the garments side by side on a try-on pool;
 *  - otherwise: the scene's part once, then the garments one by one;
 *  - a Vulkan renderer that does not open falls back to the CPU renderer
 *    with a warning (when asked to); asked for "auto", Vulkan only on a GPU.
 * Every policy gives the same bits as one step after the other (tests 600,
 * 630), so the choice is only about speed.
 *
 * Garments come from a loader callback (so at most one batch is in memory at
 * once) or an array; results go to a sink callback in the order given.
 */
#ifndef RX_PIPELINE_PIPELINE_H
#define RX_PIPELINE_PIPELINE_H

#include "pipeline/tryon.h"

struct rx_pipeline_opts {
	enum rx_impl render; /* RX_IMPL_VULKAN (default) or RX_IMPL_CPU */
	int render_fallback; /* 1 (default): no Vulkan device -> the CPU renderer */
	/* 1: render ignored, Vulkan only on a GPU, else the CPU raster (the
	 * faster of the two there, docs/render.md). 0 (default): as given. */
	int render_auto;
	enum rx_map_method method;  /* RX_MAP_GEODESIC */
	struct rx_map_opts map;     /* rx_map_defaults */
	struct rx_render_params rp; /* rx_render_defaults */
	int workers;                /* try-on pool size: 0 = one per thread of ctx */
};
void rx_pipeline_defaults(struct rx_pipeline_opts *o);

/* Where the garments come from and where the results go. */
struct rx_pipeline_io {
	/* Garment k into *out (the pipeline frees it with rx_garment_free);
	 * errors on ctx. Its time counts in the garment's segment_garment
	 * stage. NULL: garments[k] is used instead (borrowed). */
	enum rx_status (*load)(void *arg, struct rx_ctx *ctx, size_t k, struct rx_garment *out);
	const struct rx_garment *const *garments;
	/* Garment k's result, called for k = 0 .. n-1 in order, each once the
	 * scene's part ms is complete; t is freed by the pipeline after the call
	 * (a sink keeps what it needs by moving members out and zeroing them).
	 * Errors on ctx stop the run. NULL: results are dropped. */
	enum rx_status (*sink)(void *arg, struct rx_ctx *ctx, size_t k, const struct rx_garment *g,
	                       struct rx_map_scene *ms, struct rx_tryon *t);
	void *arg;
};

struct rx_pipeline; /* opaque: the renderer, the try-on pool, the options */

/* The renderer is made here (devices opened: the warm state a server keeps).
 * o NULL: defaults. ctx is borrowed and outlives the pipeline; one run at a
 * time (a pipeline is not for concurrent use). */
enum rx_status rx_pipeline_create(struct rx_ctx *ctx, const struct rx_pipeline_opts *o,
                                  struct rx_pipeline **out);
void rx_pipeline_destroy(struct rx_pipeline *p); /* NULL is fine */
const struct rx_pipeline_opts *rx_pipeline_options(const struct rx_pipeline *p);
/* The renderer in use (borrowed) and the fallback's warning ("" if none). */
struct rx_render *rx_pipeline_renderer(const struct rx_pipeline *p);
const char *rx_pipeline_warning(const struct rx_pipeline *p);
/* Why that renderer, for the report ("auto: a Vulkan GPU", "given", ...):
 * a static string. */
const char *rx_pipeline_render_rule(const struct rx_pipeline *p);
/* Garments tried side by side in the last run (1: one at a time). */
int rx_pipeline_side_by_side(const struct rx_pipeline *p);

/* Makes now what a run of n garments would make on first use (the try-on
 * pool), so that the first run is as fast as the next (a server before it
 * says it is ready, a benchmark before its timing). */
enum rx_status rx_pipeline_prepare(struct rx_pipeline *p, size_t n);

/* Scene s with garments 0 .. n-1 (1 <= n). On error nothing more reaches
 * the sink, the message is on ctx and *failed (if not NULL) is the garment
 * whose part failed, or SIZE_MAX for the scene's. */
enum rx_status rx_pipeline_run(struct rx_pipeline *p, const struct rx_scene *s, size_t n,
                               const struct rx_pipeline_io *io, size_t *failed);
/* As rx_pipeline_run on a scene part made already (rx_map_scene_create with
 * the pipeline's map options), for a catalogue tried on one scene again. */
enum rx_status rx_pipeline_run_on(struct rx_pipeline *p, struct rx_map_scene *ms,
                                  const struct rx_scene *s, size_t n,
                                  const struct rx_pipeline_io *io, size_t *failed);

#endif
