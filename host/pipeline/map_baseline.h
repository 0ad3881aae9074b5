/* Private to the mapping (host/pipeline/map*.c): the baselines of the paper's evaluation as mapping
 * methods (map_baseline.c, docs/baselines.md). */
#ifndef RX_PIPELINE_MAP_BASELINE_H
#define RX_PIPELINE_MAP_BASELINE_H

#include "pipeline/map.h"

/* rx_map_pair for RX_MAP_CPD and RX_MAP_NRICP: the masks registered by the
 * method (its default options), then every mesh vertex's photo pixel from the
 * registration. out as for the spline, except n_corr = 0 (no contour
 * correspondences) and reg, tps zeroed; register_ms is the registration's
 * time, tps_ms the mapping's. */
enum rx_status rx_map_baseline(struct rx_ctx *ctx, const struct rx_map_scene *ms,
                               const struct rx_map_garment *mg, enum rx_map_method method,
                               struct rx_map_result *out);

/* CPD's registration alone (it needs the masks and contours only, so it may
 * run beside the scene's mesh: rx_map_scene_begin is enough), at most
 * max_iter EM iterations (0: CPD's own default), then its dense blend at
 * every mesh vertex (finished scene) into uv (n_vertices x 2). */
struct rx_map_cpd {
	double (*y)[2]; /* the flat garment's points, photo pixels */
	double (*t)[2]; /* where CPD moved them, scene pixels */
	size_t m;
	double ms; /* time taken */
};
enum rx_status rx_map_cpd_register(struct rx_ctx *ctx, const struct rx_map_scene *ms,
                                   const struct rx_map_garment *mg, int max_iter,
                                   struct rx_map_cpd *out);
void rx_map_cpd_blend(const struct rx_map_scene *ms, const struct rx_map_cpd *c, double *uv);
/* The blend at one scene pixel (px, py) into uv. */
void rx_map_cpd_at(const struct rx_map_cpd *c, double px, double py, double uv[2]);
void rx_map_cpd_free(struct rx_map_cpd *c);

#endif
