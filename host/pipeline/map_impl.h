/* Shared inside the mapping pipeline (host/pipeline/map*.c only). */
#ifndef RX_PIPELINE_MAP_IMPL_H
#define RX_PIPELINE_MAP_IMPL_H

#include "geodesic/geodesic.h"
#include "segment/contour.h"
#include "pipeline/map.h"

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
	/* Per mesh vertex: 0 inside, 1 on a cloth edge (boundary, facing the
	 * camera, nothing in front), 2 other boundary (wrap or occlusion). */
	uint8_t *rim;
	char geodesic[32];      /* the fields' solver (rx_map_opts.geodesic) */
	struct rx_map_iso *iso; /* the isometric refinement's scene part, on use */
	/* The splines' scene half (rx_tps_system) on the geodesic (0) and the
	 * straight (1) tables at lambda_rel (the scene's options'): made once,
	 * by rx_map_scene_prepare or on first use like the tables. Where it
	 * failed it stays NULL and each solve makes its own, to say why. */
	struct rx_tps_system *sys[2];
	int sys_tried[2];
	double lambda_rel;
	double times[3];
};

/* The geodesic fields, made once, on ms->ctx (map.c). */
enum rx_status rx_map_scene_fields(struct rx_map_scene *ms);

struct rx_map_garment {
	struct rx_image mask;
	struct rx_segment_contour full; /* every boundary pixel: the partners' polyline */
	struct rx_segment_contour reg;  /* reg_points */
	int32_t *nearest;               /* nearest mask pixel of each pixel (projection) */
	/* the mask as bits (pixel y*w + x at bit i & 63 of word i >> 6): the
	 * refinement's inside test for every vertex each round, which on
	 * nearest (4 bytes a pixel) missed the cache on most of them */
	uint64_t *inside;
	/* the nearest outline pixel of each pixel (y*w + x; the isometric
	 * refinement's partners for the scene's rim): made once with the part
	 * where the engine maps isometric, or by a frame's idle side
	 * (rx_map_garment_outline), else NULL and the refinement makes its own
	 * each time (~3 ms a frame) */
	int32_t *outline;
};

/* mg's parts made from its mask (inside): rx_map_garment_create's last
 * step, and that of a part read back from a file (host/api/part_cache.c). */
enum rx_status rx_map_garment_derive(struct rx_ctx *ctx, struct rx_map_garment *mg);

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

struct rx_map_cpd;
/* CPD's EM iterations for the isometric method, whose refinement moves
 * every vertex after it (CPD's own 150 for cpd and region): retex eval
 * (docs/eval.md) measured 70 as accurate on the procedural sets and more
 * so on the photos, 50 worse on long sleeves in varied poses. */
#define RX_MAP_ISO_CPD_ITERATIONS 70
static inline int rx_map_cpd_iterations(enum rx_map_method method)
{
	return method == RX_MAP_ISOMETRIC ? RX_MAP_ISO_CPD_ITERATIONS : 0;
}
/* rx_map_pair for RX_MAP_REGION and RX_MAP_ISOMETRIC (map_region.c); the
 * same from CPD's registration made already (rx_map_cpd_register). */
enum rx_status rx_map_region_warped(struct rx_ctx *ctx, struct rx_map_scene *ms,
                                    const struct rx_map_garment *mg, enum rx_map_method method,
                                    const struct rx_map_opts *o, const struct rx_map_cpd *c,
                                    struct rx_map_result *out);
enum rx_status rx_map_region(struct rx_ctx *ctx, struct rx_map_scene *ms,
                             const struct rx_map_garment *mg, enum rx_map_method method,
                             const struct rx_map_opts *o, struct rx_map_result *out);

/* Refines uv (n_vertices x 2, photo pixels) of ms's mesh in place by an
 * as-rigid-as-possible flattening held to it (map_refine.c). */
enum rx_status rx_map_refine(struct rx_ctx *ctx, struct rx_map_scene *ms,
                             const struct rx_map_garment *mg, double *uv);
/* The armholes of a flat top (map_hinge.c): up to two segments x0, y0, x1, y1
 * in photo pixels, from the underarm notch across the sleeve's root; *n = 0
 * for a photo without notches beside the body. */
enum rx_status rx_map_hinges(struct rx_ctx *ctx, const struct rx_map_garment *mg, double seg[2][4],
                             int *n);
/* Its scene part, made once on ms->ctx (map_iso.c; rx_map_refine makes it
 * when it is missing): per level (the fine mesh, its coarse level) the flat
 * triangles, the data weights and the factored matrix. */
struct rx_map_iso_level {
	size_t nv, nt;
	const uint32_t *tri; /* the level's mesh's */
	const uint8_t *rim;  /* ms->rim, or the coarse level's */
	double wt[3];        /* the data weights (initial, edge, inside) */
	double (*p)[3][2];   /* each triangle's own flat shape, metres */
	unsigned char *keep; /* triangles with an extent */
	double *w;           /* the data weight per vertex */
	struct rx_map_lap *lap;
};

struct rx_map_iso {
	struct rx_map_iso_level fine, coarse;
	struct rx_map_coarse *co; /* NULL: no coarse level (too few vertices) */
};

enum rx_status rx_map_scene_isometric(struct rx_map_scene *ms);
void rx_map_iso_free(struct rx_map_iso *iso); /* NULL is fine */
/* The refinement's coarse level (map_coarse.c): the depth mesh m on every
 * second pixel each way, never across a gap of m's; and the way back, each
 * fine vertex's coarse triangle (or nearest coarse vertex) and weights. */
struct rx_map_coarse {
	struct rx_mesh mesh; /* xyz, tri only; vertices m's at even pixels */
	uint32_t *fine;      /* fine vertex of each coarse one */
	uint32_t (*pv)[3];   /* per fine vertex: coarse vertices */
	float (*pw)[3];      /* and their weights (all 0: none near) */
	uint8_t *rim;        /* per coarse vertex, as ms->rim (a neighbour's on the outline) */
};
enum rx_status rx_map_coarse_create(struct rx_ctx *ctx, const struct rx_mesh *m, const uint8_t *rim,
                                    struct rx_map_coarse **out);
void rx_map_coarse_destroy(struct rx_map_coarse *c); /* NULL is fine */
/* uv (nv fine vertices x 2) moved by the coarse level's displacement cu - cu0. */
void rx_map_coarse_prolong(const struct rx_map_coarse *c, size_t nv, const double *cu,
                           const double *cu0, double *uv);
/* x (nv fine values) interpolated from cx (one per coarse vertex); 0 where
 * no coarse vertex is near. */
void rx_map_coarse_interp(const struct rx_map_coarse *c, size_t nv, const double *cx, double *x);
/* ms->rim from the scene's depth and mask (map_rim.c). */
enum rx_status rx_map_rim(struct rx_ctx *ctx, struct rx_map_scene *ms, const struct rx_scene *s);

/* A = the graph Laplacian of a mesh's kept triangles (weight 1 a side) plus
 * diag(w), w > 0 per vertex: factored by create when factor != 0
 * (map_lap.c); solve solves A x = b for nrhs columns of n (b and x
 * column-major, n x nrhs) on a factored one (RX_ERR_INVALID_ARG on another),
 * and may run on several threads at once on one factor. solve_2grid solves a fine level's A x = b
 * iteratively from x, with the coarse level's factored matrix and the way
 * between them (rx_map_coarse's pv, pw); RX_ERR_SINGULAR when it does not
 * converge. */
struct rx_map_lap;
enum rx_status rx_map_lap_create(struct rx_ctx *ctx, size_t nv, const uint32_t *tri,
                                 const unsigned char *keep, size_t nt, const double *w, int factor,
                                 struct rx_map_lap **out);
enum rx_status rx_map_lap_solve(struct rx_ctx *ctx, struct rx_map_lap *lp, const double *b,
                                int nrhs, double *x);
enum rx_status rx_map_lap_solve_2grid(struct rx_ctx *ctx, const struct rx_map_lap *fine,
                                      const struct rx_map_lap *coarse, const uint32_t (*pv)[3],
                                      const float (*pw)[3], const double *b, int nrhs, double *x);
void rx_map_lap_destroy(struct rx_map_lap *lp); /* NULL is fine */

#endif
