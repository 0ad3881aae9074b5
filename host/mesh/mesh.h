/*
 * Triangle meshes: the garment surface made from a depth frame (the input of
 * the geodesic stage), components, the pixel <-> vertex map, and PLY / OBJ
 * files so the geodesic solver also serves any triangle mesh.
 *
 * A mesh is a plain struct; every array in it is owned by the mesh and freed
 * by rx_mesh_free. Vertices are 3D points in metres (camera coordinates for a
 * depth mesh: x right, y down, z forward); triangles are vertex index triples.
 */
#ifndef RX_MESH_MESH_H
#define RX_MESH_MESH_H

#include "io/bundle.h"
#include "mesh/smooth.h"

/* Limits enforced by the readers before allocating: RX_MESH_MAX_VERTICES,
 * RX_MESH_MAX_TRIANGLES, RX_MESH_FILE_MAX_BYTES, RX_MESH_MAX_POLYGON in
 * core/limits.h. */

struct rx_mesh {
	uint32_t n_vertices, n_triangles;
	float *xyz;    /* n_vertices × 3 */
	uint32_t *tri; /* n_triangles × 3, each < n_vertices */
	/* Depth meshes only (else width = height = 0 and both NULL): */
	int width, height;      /* the depth frame */
	int32_t *pixel_vertex;  /* width × height: vertex of pixel y·width + x, or -1 */
	uint32_t *vertex_pixel; /* n_vertices: pixel index of each vertex */
};

struct rx_mesh_params {
	float sigma_px;        /* depth smoothing inside the mask (1.5); 0 = none */
	double max_rel_spread; /* a 2×2 block is meshed when (max z − min z) / mean z
	                          of its corners is below this (0.03: 6 cm at 2 m) */
};
void rx_mesh_params_default(struct rx_mesh_params *p);

/* The depth mesh of the masked region of scene: depth smoothed inside the
 * mask with smoother (any implementation; holes are not bled into), one vertex
 * per valid pixel (in mask, depth != 0) back-projected with the intrinsics,
 * two triangles per 2×2 block of valid pixels whose depth spread is below the
 * threshold, split along the diagonal whose worse triangle is better (larger
 * minimum of 4√3·area / Σ edge²). Vertices no triangle uses are dropped.
 * mask: U8 × 1 of the scene's size (NULL: scene->mask). *out is overwritten
 * and owned by the caller (rx_mesh_free); empty on error. A mask with no
 * meshable block gives RX_ERR_INVALID_ARG. */
enum rx_status rx_mesh_from_depth(struct rx_ctx *ctx, struct rx_smooth *smoother,
                                  const struct rx_scene *scene, const struct rx_image *mask,
                                  const struct rx_mesh_params *p, struct rx_mesh *out);

/* Connected components (vertices sharing a triangle are connected; a vertex
 * in no triangle is its own component). label: caller-owned n_vertices array
 * (NULL allowed), components numbered 0.. by decreasing vertex count (ties:
 * smallest vertex first). *n_components gets the count. */
enum rx_status rx_mesh_components(struct rx_ctx *ctx, const struct rx_mesh *m, uint32_t *label,
                                  uint32_t *n_components);

/* A new mesh of the component that holds vertex v (e.g. the vertex under a
 * contour point), vertex order kept; pixel maps follow. *out owned by the
 * caller. */
enum rx_status rx_mesh_keep_component(struct rx_ctx *ctx, const struct rx_mesh *m, uint32_t v,
                                      struct rx_mesh *out);

/* The vertex of depth pixel (x, y), or when that pixel has none the nearest
 * vertex in pixel distance within max_radius pixels (ties: first in row
 * order). RX_ERR_INVALID_ARG when m is not a depth mesh or nothing is near. */
enum rx_status rx_mesh_pixel_to_vertex(struct rx_ctx *ctx, const struct rx_mesh *m, double x,
                                       double y, int max_radius, uint32_t *v);

/* Files. Readers accept PLY (ascii or binary_little_endian 1.0: a vertex
 * element with float/double x, y, z among any scalar properties, a face
 * element whose vertex_indices / vertex_index list is read, polygons split
 * into fans) and OBJ ("v x y z", "f" with i, i/t, i//n, i/t/n and negative
 * indices, fans; other records ignored). They check sizes against the limits
 * above, indices against the vertex count and coordinates for finiteness
 * (RX_ERR_FORMAT, RX_ERR_LIMIT). The format comes from the extension (.ply,
 * .obj). *out owned by the caller; empty on error. */
enum rx_status rx_mesh_read(struct rx_ctx *ctx, const char *path, struct rx_mesh *out);
/* Writes .ply (binary little endian, or ascii when ascii != 0) or .obj (always
 * text), atomically. */
enum rx_status rx_mesh_write(struct rx_ctx *ctx, const char *path, const struct rx_mesh *m,
                             int ascii);
/* The same from and into memory; *buf is malloc'd, caller frees. */
enum rx_status rx_mesh_parse_ply(struct rx_ctx *ctx, const char *what, const void *buf, size_t len,
                                 struct rx_mesh *out);
enum rx_status rx_mesh_parse_obj(struct rx_ctx *ctx, const char *what, const void *buf, size_t len,
                                 struct rx_mesh *out);
enum rx_status rx_mesh_format_ply(struct rx_ctx *ctx, const struct rx_mesh *m, int ascii,
                                  void **buf, size_t *len);
enum rx_status rx_mesh_format_obj(struct rx_ctx *ctx, const struct rx_mesh *m, void **buf,
                                  size_t *len);

/* Checks indices and coordinates (what the readers check); RX_ERR_FORMAT. */
enum rx_status rx_mesh_validate(struct rx_ctx *ctx, const struct rx_mesh *m);

/* Allocates n_v vertices and n_t triangles (zeroed; no pixel maps). */
enum rx_status rx_mesh_alloc(struct rx_ctx *ctx, struct rx_mesh *m, uint32_t n_v, uint32_t n_t);
void rx_mesh_free(struct rx_mesh *m); /* frees every array, zeroes the struct */

/* 4√3·area / Σ edge² of the 3D triangle a, b, c: 1 for an equilateral
 * triangle, 0 for a degenerate one (the depth mesh's diagonal rule). */
double rx_mesh_triangle_quality(const float *a, const float *b, const float *c);

/* Mean length of the triangles' edges (each edge once per triangle side);
 * 0 for a mesh without triangles. */
double rx_mesh_mean_edge(const struct rx_mesh *m);

#endif
