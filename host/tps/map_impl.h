/* Shared inside the mapping pipeline (host/tps/map*.c only). */
#ifndef RX_TPS_MAP_IMPL_H
#define RX_TPS_MAP_IMPL_H

#include "geodesic/geodesic.h"
#include "segment/contour.h"
#include "tps/map.h"

/* The scene's and the garment's parts (map.c), read by the pair (map_pair.c). */
struct rx_map_scene {
	struct rx_ctx *ctx;
	struct rx_image mask;
	struct rx_segment_contour reg;   /* reg_points, scene pixels */
	struct rx_segment_contour inner; /* inner_points, from begin until finish */
	int finished;                    /* rx_map_scene_finish done */
	struct rx_mesh mesh;             /* the component the contour lies on */
	size_t n_src;                    /* inner contour points kept (distinct vertices) */
	double (*src_px)[2];             /* their pixel positions, contour order */
	uint32_t *src;                   /* their vertices */
	double *x;                       /* mesh positions as doubles, n_vertices × 3 */
	double *c_r;                     /* n_src × 3 */
	struct rx_geodesic_table *table; /* geodesic fields from the sources */
	float *euclid_nn, *euclid_nx;    /* straight distances, made on first use */
	double times[3];
};

struct rx_map_garment {
	struct rx_image mask;
	struct rx_segment_contour full; /* every boundary pixel: the partners' polyline */
	struct rx_segment_contour reg;  /* reg_points */
	int32_t *nearest;               /* nearest mask pixel of each pixel (projection) */
};

/* For every pixel of mask (U8 × 1), the index y·w + x of its nearest set
 * pixel (itself when set). *out malloc'd, caller frees. An empty mask is
 * RX_ERR_INVALID_ARG. */
enum rx_status rx_map_nearest_inside(struct rx_ctx *ctx, const struct rx_image *mask,
                                     int32_t **out);

/* Counts the n coordinates in uv (n × 2, photo pixels) that fall outside
 * mask (rounded pixel unset or off the image) into *n_outside and, when
 * move != 0, moves each onto the nearest set pixel (nearest from
 * rx_map_nearest_inside). */
void rx_map_project_inside(const struct rx_image *mask, const int32_t *nearest, size_t n,
                           double *uv, int move, size_t *n_outside);

/* out->mapping (allocated here, scene size, F32 × 3) from out->uv of mesh m:
 * photo x, y, 1 at each vertex's pixel, 0 elsewhere. */
enum rx_status rx_map_result_image(struct rx_ctx *ctx, const struct rx_mesh *m,
                                   struct rx_map_result *out);

/* rx_map_pair for RX_MAP_REGION (map_region.c). */
enum rx_status rx_map_region(struct rx_ctx *ctx, struct rx_map_scene *ms,
                             const struct rx_map_garment *mg, const struct rx_map_opts *o,
                             struct rx_map_result *out);

#endif
