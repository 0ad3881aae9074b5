/*
 * One garment tried on a scene: the per-garment part of `retex run` as a
 * library call, so the command and the pipeline benchmark run the same code.
 * The scene's part (host/pipeline/map.h: rx_map_scene_create) is made once by the
 * caller and reused for every garment; this does the garment's mask and
 * contour, registration and spline (rx_map_pair), then the texture upload,
 * shading, raster and composite (rx_render_mapping).
 */
#ifndef RX_PIPELINE_TRYON_H
#define RX_PIPELINE_TRYON_H

#include "render/render.h"
#include "pipeline/map.h"

/* Stage times of one garment, ms, in this order. */
enum rx_tryon_stage {
	RX_TRYON_SEGMENT_GARMENT = 0, /* garment mask (given or GrabCut) and contours */
	RX_TRYON_REGISTER,            /* contour registration and correspondences */
	RX_TRYON_TPS,                 /* distance tables, spline solve and evaluation */
	RX_TRYON_RENDER,              /* texture upload, shading, raster, composite */
	RX_TRYON_N_STAGES,
};
/* "segment_garment", "register", "tps", "render" (the names report.json uses). */
extern const char *const rx_tryon_stage_names[RX_TRYON_N_STAGES];

/* What one garment gives; every member owned, freed by rx_tryon_free. */
struct rx_tryon {
	struct rx_map_garment *mg; /* the garment's part: owned, or g->prepared (mg_borrowed) */
	int mg_borrowed;
	struct rx_map_result map;
	struct rx_image image; /* RGB U8, scene size: the retextured frame */
	struct rx_render_info info;
	double stages_ms[RX_TRYON_N_STAGES];
};

/* out->mg for garment g: g->prepared borrowed, or made with o (errors on
 * ctx). Every try-on below takes the garment's part this way. */
enum rx_status rx_tryon_garment_part(struct rx_ctx *ctx, const struct rx_garment *g,
                                     const struct rx_map_opts *o, struct rx_tryon *out);

/* Tries garment g on scene s (whose part is ms, made with the same o): rd
 * renders it with params rp (NULL = defaults). On error *out is empty. */
enum rx_status rx_tryon_garment(struct rx_ctx *ctx, struct rx_map_scene *ms,
                                const struct rx_scene *s, const struct rx_garment *g,
                                enum rx_map_method method, const struct rx_map_opts *o,
                                struct rx_render *rd, const struct rx_render_params *rp,
                                struct rx_tryon *out);
void rx_tryon_free(struct rx_tryon *t); /* NULL is fine; zeroes *t */

/* A frame with one garment, as rx_map_scene_create then rx_tryon_garment
 * give it (the same bits), but the garment's contours and registration run
 * beside the scene's mesh and geodesic fields, on another context with half
 * of ctx's threads: the registration needs only the scene's contour. The
 * scene's part goes to *ms (the caller destroys it; NULL on error). With one
 * thread, or a baseline method, the steps run one after the other. Stage
 * times are each part's own, so the scene's and the garment's overlap. On
 * error *garment_failed (if not NULL) says whose part failed: 1 the
 * garment's (its contours, registration, spline, render), 0 the scene's. */
enum rx_status rx_tryon_frame(struct rx_ctx *ctx, const struct rx_scene *s,
                              const struct rx_garment *g, enum rx_map_method method,
                              const struct rx_map_opts *o, struct rx_render *rd,
                              const struct rx_render_params *rp, struct rx_map_scene **ms,
                              struct rx_tryon *out, int *garment_failed);
/* Its two halves: the garment's contours, registration and spline into a
 * fresh *out (errors on ctx), then rendering into that *out with rd (errors
 * on rd's context). Either one empties *out when it fails. */
enum rx_status rx_tryon_map(struct rx_ctx *ctx, struct rx_map_scene *ms, const struct rx_garment *g,
                            enum rx_map_method method, const struct rx_map_opts *o,
                            struct rx_tryon *out);
enum rx_status rx_tryon_render(struct rx_render *rd, const struct rx_map_scene *ms,
                               const struct rx_scene *s, const struct rx_garment *g,
                               const struct rx_render_params *rp, struct rx_tryon *out);

/*
 * A catalogue's garments several at a time (host/pipeline/tryon_pool.c). One
 * garment keeps two CPUs only partly busy (the registration's serial
 * L-BFGS steps, a one-thread raster); garments side by side keep them
 * busy. Each worker has its own context, so its stages split no work of
 * their own (rx_ctx_set_threads) and keep their own errors; the scene's part
 * is shared and only read; the renderer is shared and renders one garment
 * at a time (a second Vulkan device per worker cost ~90 MB each on
 * lavapipe). The results are those of rx_tryon_garment, bit for bit (no
 * stage's result depends on its threads). Compute on the CPU only (o->impl
 * RX_IMPL_CPU): an OpenCL device is one queue, and a GPU is busy with one
 * garment already.
 */
#define RX_TRYON_MAX_WORKERS 16
struct rx_tryon_pool; /* opaque: the workers' contexts, the renderer's lock */

/* n_workers workers (0: one per thread of ctx; at most RX_TRYON_MAX_WORKERS)
 * rendering with rd (borrowed: it must outlive the pool and, while the pool
 * runs, be used by nobody else). Owned by the caller; destroy it before ctx. */
enum rx_status rx_tryon_pool_create(struct rx_ctx *ctx, int n_workers, struct rx_render *rd,
                                    struct rx_tryon_pool **out);
int rx_tryon_pool_workers(const struct rx_tryon_pool *p);
/* Tries the n garments g[0..n) (1 <= n <= workers) at once, garment k on
 * worker k (the workers' threads share the CPUs of ctx), into out[k]. ms is
 * prepared for method first (rx_map_scene_prepare). On error every out[k]
 * is empty, *failed (if not NULL) is the first garment that failed and its
 * message is on ctx. */
enum rx_status rx_tryon_pool_run(struct rx_tryon_pool *p, struct rx_map_scene *ms,
                                 const struct rx_scene *s, const struct rx_garment *const *g,
                                 size_t n, enum rx_map_method method, const struct rx_map_opts *o,
                                 const struct rx_render_params *rp, struct rx_tryon *out,
                                 size_t *failed);
void rx_tryon_pool_destroy(struct rx_tryon_pool *p); /* NULL is fine */

#endif
