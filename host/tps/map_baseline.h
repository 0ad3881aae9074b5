/* Private to host/tps: the baselines of the paper's evaluation as mapping
 * methods (map_baseline.c, docs/baselines.md). */
#ifndef RX_TPS_MAP_BASELINE_H
#define RX_TPS_MAP_BASELINE_H

#include "tps/map.h"

/* rx_map_pair for RX_MAP_CPD and RX_MAP_NRICP: the masks registered by the
 * method (its default options), then every mesh vertex's photo pixel from the
 * registration. out as for the spline, except n_corr = 0 (no contour
 * correspondences) and reg, tps zeroed; register_ms is the registration's
 * time, tps_ms the mapping's. */
enum rx_status rx_map_baseline(struct rx_ctx *ctx, const struct rx_map_scene *ms,
                               const struct rx_map_garment *mg, enum rx_map_method method,
                               struct rx_map_result *out);

#endif
