/* Growable arrays and helpers the PLY and OBJ readers share (host/mesh only). */
#ifndef RX_MESH_MESH_IO_IMPL_H
#define RX_MESH_MESH_IO_IMPL_H

#include "mesh/mesh.h"

struct rx_u32vec {
	uint32_t *v; /* malloc'd; the owner frees */
	size_t n, cap;
};
struct rx_f32vec {
	float *v;
	size_t n, cap;
};

enum rx_status rx_u32vec_push(struct rx_ctx *ctx, struct rx_u32vec *a, uint32_t x);
enum rx_status rx_f32vec_push(struct rx_ctx *ctx, struct rx_f32vec *a, float x);
/* Appends polygon poly[0..n) as a fan of n − 2 triangles; n < 3 is an error,
 * and so is going past RX_MESH_MAX_TRIANGLES. */
enum rx_status rx_mesh_push_polygon(struct rx_ctx *ctx, const char *what, struct rx_u32vec *tri,
                                    const uint32_t *poly, size_t n);
/* Moves xyz (3 floats a vertex) and tri into a new *out, checking indices;
 * the vectors are left empty. */
enum rx_status rx_mesh_take(struct rx_ctx *ctx, const char *what, struct rx_f32vec *xyz,
                            struct rx_u32vec *tri, struct rx_mesh *out);

#endif
