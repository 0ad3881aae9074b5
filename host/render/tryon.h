/*
 * One garment tried on a scene: the per-garment part of `retex run` as a
 * library call, so the command and the pipeline benchmark run the same code.
 * The scene's part (host/tps/map.h: rx_map_scene_create) is made once by the
 * caller and reused for every garment; this does the garment's mask and
 * contour, registration and spline (rx_map_pair), then the texture upload,
 * shading, raster and composite (rx_render_mapping).
 */
#ifndef RX_RENDER_TRYON_H
#define RX_RENDER_TRYON_H

#include "render/render.h"
#include "tps/map.h"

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
	struct rx_map_garment *mg;
	struct rx_map_result map;
	struct rx_image image; /* RGB U8, scene size: the retextured frame */
	struct rx_render_info info;
	double stages_ms[RX_TRYON_N_STAGES];
};

/* Tries garment g on scene s (whose part is ms, made with the same o): rd
 * renders it with params rp (NULL = defaults). On error *out is empty. */
enum rx_status rx_tryon_garment(struct rx_ctx *ctx, struct rx_map_scene *ms,
                                const struct rx_scene *s, const struct rx_garment *g,
                                enum rx_map_method method, const struct rx_map_opts *o,
                                struct rx_render *rd, const struct rx_render_params *rp,
                                struct rx_tryon *out);
void rx_tryon_free(struct rx_tryon *t); /* NULL is fine; zeroes *t */

#endif
