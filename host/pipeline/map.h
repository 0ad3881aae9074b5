/*
 * The mapping of a worn garment onto a flat garment photo: for every vertex
 * of the scene's garment mesh (and so every garment pixel), the photo pixel
 * it shows. The method of the paper (sections 3.2-3.3): masks and outer
 * contours (segment), contour registration (register), the depth mesh and
 * geodesic fields from the contour points (mesh, geodesic), the thin-plate
 * spline through the correspondences (tps).
 *
 * The work splits as it is reused: a scene's part (mask, contours, mesh,
 * fields) is made once and serves every garment tried on it; a garment's
 * part (mask, contour) once per garment; correspondences and the spline per
 * pair. Every handle is owned by the caller and destroyed before the context.
 */
#ifndef RX_PIPELINE_MAP_H
#define RX_PIPELINE_MAP_H

#include "io/bundle.h"
#include "mesh/mesh.h"
#include "register/register.h"
#include "tps/tps.h"

enum rx_map_method {
	RX_MAP_GEODESIC = 0, /* the paper: kernel of geodesic distances on the mesh */
	RX_MAP_EUCLIDEAN,    /* the same spline with straight 3D distances */
	RX_MAP_CPD,          /* baseline: non-rigid Coherent Point Drift of the masks */
	RX_MAP_NRICP,        /* baseline: optimal-step non-rigid ICP of a template mesh */
	RX_MAP_REGION,       /* beyond the paper: the Euclidean spline through partners
	                        that CPD of the masks' regions gives (docs/eval.md) */
	RX_MAP_ISOMETRIC,    /* the default: region, then refined by the cloth's
	                        near-isometry, anchored at its own edges (docs/eval.md) */
	RX_MAP_N_METHODS,
};
/* What `retex run`, map, eval and bench do without --method ("default" names
 * it too): the most accurate method measured here (docs/eval.md). */
#define RX_MAP_DEFAULT RX_MAP_ISOMETRIC
/* "geodesic", "euclidean", "cpd", "nricp", "region", "isometric". */
const char *rx_map_method_name(enum rx_map_method m);
/* The method of that name ("default": RX_MAP_DEFAULT) into *m; -1 (and *m
 * untouched) for an unknown one. */
int rx_map_method_parse(const char *name, enum rx_map_method *m);

struct rx_map_opts {
	enum rx_impl impl;     /* geodesic fields and spline: cpu (default) or opencl */
	enum rx_impl reg_impl; /* registration: cpu (default) or opencl */
	/* Geodesic solver by name (rx_geodesic_create_named); NULL: "cpu-sweep"
	 * (the batched CPU solver, ~4x less work than fast marching for 120
	 * sources) when impl is cpu, "opencl" when it is opencl. */
	const char *geodesic;
	int reg_points;     /* contour points for registration (400, the paper) */
	int inner_points;   /* contour points for the spline (120, the paper) */
	double lambda_rel;  /* spline regulariser, relative (docs/tps.md) */
	int use_given_mask; /* 1: a mask.png in a bundle replaces GrabCut (1) */
	int snap_radius;    /* contour pixel to mesh vertex, at most this far (8 px) */
	/* 1 (default): an explicit last step moves every mapped coordinate that
	 * falls outside the flat garment mask onto the mask's nearest pixel; the
	 * share inside before it is rx_map_result.inside_raw (docs/tps.md: the
	 * spline alone keeps 94-98 % inside on synth scenes). 0: raw spline. */
	int project_inside;
	/* 1 (default): rx_map_scene_finish makes the geodesic fields; 0: they are
	 * made on first use (a geodesic pair, rx_map_scene_prepare for it or
	 * rx_map_scene_field), so a method that needs none (region, isometric,
	 * the baselines) never pays for them. */
	int geodesic_fields;
	/* 1: rx_map_scene_finish makes the isometric method's scene part too
	 * (its factored matrix); 0 (default): on first use. */
	int isometric;
	/* 1: rx_map_scene_finish makes the straight-distance tables too (the
	 * euclidean, region and isometric splines'), beside a frame's
	 * registration instead of after it; 0 (default): on first use. */
	int straight_tables;
	struct rx_mesh_params mesh;
	struct rx_register_opts reg;
};
void rx_map_defaults(struct rx_map_opts *o);

struct rx_map_scene; /* opaque: mask, contours, mesh, geodesic table */
enum rx_status rx_map_scene_create(struct rx_ctx *ctx, const struct rx_scene *s,
                                   const struct rx_map_opts *o, struct rx_map_scene **out);
/* rx_map_scene_create in two steps, so that a garment's registration (which
 * needs the scene's contour only: rx_map_register) can run beside the
 * second: begin segments the scene and traces its contours (*out on
 * success, else NULL); finish builds the mesh, the sources and the geodesic
 * table (s and o as given to begin; on error ms stays, for destroy). Until
 * finish succeeds only rx_map_scene_mask and rx_map_scene_contour may be
 * asked. */
enum rx_status rx_map_scene_begin(struct rx_ctx *ctx, const struct rx_scene *s,
                                  const struct rx_map_opts *o, struct rx_map_scene **out);
enum rx_status rx_map_scene_finish(struct rx_ctx *ctx, struct rx_map_scene *ms,
                                   const struct rx_scene *s, const struct rx_map_opts *o);
void rx_map_scene_destroy(struct rx_map_scene *ms); /* NULL is fine */
/* Makes what the scene's part builds on first use for method (the
 * Euclidean distance tables), so that pairs may then run on several
 * threads at once: after it, rx_map_pair and rx_map_baseline only read ms. */
enum rx_status rx_map_scene_prepare(struct rx_map_scene *ms, enum rx_map_method method);
/* Borrowed views, valid while ms lives. */
const struct rx_image *rx_map_scene_mask(const struct rx_map_scene *ms); /* U8, scene size */
const struct rx_mesh *rx_map_scene_mesh(const struct rx_map_scene *ms);
/* The contour used for registration (scene pixels), *n points. */
const double (*rx_map_scene_contour(const struct rx_map_scene *ms, size_t *n))[2];
/* The inner contour points that reached the mesh (the spline's control
 * points, scene pixels, contour order), *n of them. */
const double (*rx_map_scene_sources(const struct rx_map_scene *ms, size_t *n))[2];
/* The geodesic field of contour source j (0 .. n_sources-1) at every mesh
 * vertex, copied into dist (caller-owned, n_vertices floats). */
enum rx_status rx_map_scene_field(struct rx_map_scene *ms, size_t j, float *dist);
/* Time spent, ms: [0] segmentation and contours, [1] mesh, [2] geodesic fields
 * (0 while they are not made). */
const double *rx_map_scene_times(const struct rx_map_scene *ms);

struct rx_map_garment; /* opaque: mask and contours of a flat garment */
enum rx_status rx_map_garment_create(struct rx_ctx *ctx, const struct rx_garment *g,
                                     const struct rx_map_opts *o, struct rx_map_garment **out);
/* The same without the nearest-pixel table (the spline's last step, and
 * the refinement's, need it; nothing before): rx_map_garment_nearest makes
 * it, on any thread, while the garment is otherwise only read (a frame's
 * idle side, tryon.c). */
enum rx_status rx_map_garment_create_deferred(struct rx_ctx *ctx, const struct rx_garment *g,
                                              const struct rx_map_opts *o,
                                              struct rx_map_garment **out);
enum rx_status rx_map_garment_nearest(struct rx_ctx *ctx, struct rx_map_garment *mg);
/* The isometric refinement's outline table (the nearest outline pixel of
 * each photo pixel), made once; without it the refinement makes its own
 * each time. Like rx_map_garment_nearest: any thread, the garment otherwise
 * only read (another thread may make the nearest-pixel table meanwhile). */
enum rx_status rx_map_garment_outline(struct rx_ctx *ctx, struct rx_map_garment *mg);
void rx_map_garment_destroy(struct rx_map_garment *mg); /* NULL is fine */
const struct rx_image *rx_map_garment_mask(const struct rx_map_garment *mg);
const double (*rx_map_garment_contour(const struct rx_map_garment *mg, size_t *n))[2];

struct rx_map_result {
	/* Correspondences used by the spline: n scene contour points (scene
	 * pixels) and their partners on the flat contour (photo pixels). */
	size_t n_corr;
	double (*scene_pts)[2], (*garment_pts)[2];
	size_t n_vertices;
	double *uv;              /* n_vertices × 2: photo pixel of each mesh vertex */
	struct rx_image mapping; /* F32 × 3, scene size: photo x, y, 1 (0,0,0 elsewhere) */
	/* Vertices whose spline value fell outside the flat garment mask, and
	 * the share inside before any projection (rx_eval_inside's test). */
	size_t n_outside;
	double inside_raw;
	struct rx_register_stats reg;
	struct rx_tps_info tps;
	double register_ms, tps_ms;
};
/* Registers the pair's contours and solves and evaluates the spline of
 * method. *out is filled (free with rx_map_result_free); on error empty. */
enum rx_status rx_map_pair(struct rx_ctx *ctx, struct rx_map_scene *ms,
                           const struct rx_map_garment *mg, enum rx_map_method method,
                           const struct rx_map_opts *o, struct rx_map_result *out);
/* rx_map_pair in two steps: the registration (after rx_map_scene_begin;
 * *out owned by the caller, errors on ctx): the pair's contours for the
 * plain splines, CPD of the masks for region and isometric; then with the
 * finished scene the correspondences and the spline of method (the same
 * method; a baseline is refused). */
struct rx_map_warp; /* opaque: a registration's warp */
enum rx_status rx_map_register(struct rx_ctx *ctx, const struct rx_map_scene *ms,
                               const struct rx_map_garment *mg, enum rx_map_method method,
                               const struct rx_map_opts *o, struct rx_map_warp **out);
enum rx_status rx_map_pair_warped(struct rx_ctx *ctx, struct rx_map_scene *ms,
                                  const struct rx_map_garment *mg, enum rx_map_method method,
                                  const struct rx_map_opts *o, const struct rx_map_warp *w,
                                  struct rx_map_result *out);
void rx_map_warp_destroy(struct rx_map_warp *w); /* NULL is fine */
/* The spline part of rx_map_pair alone: garment_pts gives the partners
 * (photo pixels) of the scene's inner contour points (rx_map_scene_sources,
 * same order), e.g. from another registration or the ground truth; out->reg
 * stays zero. */
enum rx_status rx_map_spline(struct rx_ctx *ctx, struct rx_map_scene *ms,
                             const struct rx_map_garment *mg, enum rx_map_method method,
                             const struct rx_map_opts *o, const double (*garment_pts)[2],
                             struct rx_map_result *out);
void rx_map_result_free(struct rx_map_result *r);

/* The garment photo pulled through a mapping (bilinear, no shading) over the
 * scene's colour: *out RGB U8, scene size, allocated. */
enum rx_status rx_map_preview(struct rx_ctx *ctx, const struct rx_scene *s,
                              const struct rx_image *photo, const struct rx_image *mapping,
                              struct rx_image *out);

#endif
