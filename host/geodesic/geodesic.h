/*
 * Geodesic distance fields on triangle meshes: for each source vertex, the
 * distance along the surface to every vertex (the Eikonal equation |∇u| = 1
 * with u = 0 at the source), for the TPS of the inner contour matching.
 *
 * Implementations (rx_geodesic_create):
 *  - "cpu": fast marching (Kimmel–Sethian), one source at a time per thread
 *    (the sources split over the online CPUs; results do not depend on it),
 *    heap-based, the reference. The local update solves for a planar front
 *    over a triangle with two known vertices; where the front's direction
 *    falls outside the triangle (obtuse corners, mostly) or the triangle is
 *    degenerate, it falls back to the two edge updates u(A) + |AC|,
 *    u(B) + |BC|: an upper bound that keeps the march monotone, at
 *    first-order cost in accuracy there.
 *  - "opencl": the batch on the device, no host round trip per sweep. On a
 *    CPU device (PoCL) cpu-sweep's algorithm in one launch (16 sources a
 *    work-item as float16); on a GPU a block Gauss–Seidel over coloured
 *    tiles of 64 vertices in local memory, a source a work-item (sources the
 *    fast dimension), the counts of changed tiles read every 4 rounds
 *    (kernels/geodesic.cl). Same tolerance rule; hitting the cap is
 *    RX_ERR_NOT_CONVERGED. Two runs give the same bits (chunks, and tiles of
 *    one colour, never read what another one writes in the same launch).
 *    "opencl-tiles" (rx_geodesic_create_named) forces the GPU's tile solver
 *    on any device, exactly as a GPU runs it.
 *  - "cpu-sweep" (rx_geodesic_create_named): the batched CPU solver. The same
 *    local update in float, as Gauss–Seidel sweeps over all vertices in four
 *    alternating orders, 16 sources at a time as the lanes of a vector, chunks
 *    of sources over the online CPUs; same tolerance, cap and error as
 *    "opencl", and the same bits whatever the thread count. Built for
 *    batches (a single source costs as much as 16); fast marching stays the
 *    reference every backend is tested against.
 *
 * All start from a ball around the source: the vertices within
 * RX_GEODESIC_INIT_RINGS edge steps get their straight-line distance to the
 * source and are not updated. The first-order update's error comes mostly
 * from the front's curvature near a point source and spreads over the whole
 * field; the ball removes most of it (plane: 0.81% -> 0.41% mean relative
 * error at Kinect resolution, sphere cap 1.8% -> 0.83%), while the chord
 * differs from the geodesic by only about r³κ²/24 inside it (κ the surface's
 * curvature). A fold tighter than the ball (about 5 cm on a garment at 2 m)
 * would be cut across; the contour points it serves lie on smooth garment.
 *
 * Vertices that no path of triangles joins to a source get +INFINITY in that
 * source's field (other components, isolated vertices): that is the status of
 * "the rest", and the call itself still succeeds.
 *
 * Reuse: the fields depend only on the scene (its mesh and its contour
 * points), so a scene's table (rx_geodesic_table) is made once and then only
 * read, by every garment tried on that scene.
 */
#ifndef RX_GEODESIC_GEODESIC_H
#define RX_GEODESIC_GEODESIC_H

#include "mesh/mesh.h"

#define RX_GEODESIC_MAX_SOURCES 4096
#define RX_GEODESIC_INIT_RINGS  8

struct rx_geodesic; /* opaque: a solver with its device state */

/* *out owned by the caller (rx_geodesic_destroy, before the context). A
 * missing device is RX_ERR_NO_DEVICE. */
enum rx_status rx_geodesic_create(struct rx_ctx *ctx, enum rx_impl impl, struct rx_geodesic **out);
/* By name: "cpu" (fast marching), "cpu-sweep", "opencl", "opencl-tiles";
 * another name is RX_ERR_INVALID_ARG (core/registry.h). */
enum rx_status rx_geodesic_create_named(struct rx_ctx *ctx, const char *name,
                                        struct rx_geodesic **out);
void rx_geodesic_destroy(struct rx_geodesic *g);           /* NULL is fine */
const char *rx_geodesic_name(const struct rx_geodesic *g); /* as created */

/* Iterative implementations (cpu-sweep, opencl): stop when no value changes
 * by more than rel_tol times itself in a sweep (default 1e-5: about 0.0001%
 * from the CPU's fields), fail after max_iter sweeps (rounds over the tiles
 * for opencl-tiles; default 4 · n_vertices + 64, never reached by a
 * convergent run) with RX_ERR_NOT_CONVERGED. Fast marching ignores them. */
enum rx_status rx_geodesic_set_tolerance(struct rx_geodesic *g, double rel_tol, int max_iter);
/* Sweeps the last rx_geodesic_fields call needed (the most any chunk of
 * sources needed; 0 for fast marching). */
int rx_geodesic_iterations(const struct rx_geodesic *g);

/* The fields of n sources (vertex indices, 1..RX_GEODESIC_MAX_SOURCES) on m.
 * dist: caller-owned, n_vertices × n floats, dist[v · n + j] = distance from
 * sources[j] to vertex v (metres for a depth mesh), +INFINITY when
 * unreachable. */
enum rx_status rx_geodesic_fields(struct rx_geodesic *g, const struct rx_mesh *m,
                                  const uint32_t *sources, size_t n, float *dist);

/* Dijkstra along edges from one source, for comparison (its paths are
 * staircases: an overestimate that refinement does not remove). dist:
 * caller-owned n_vertices floats. */
enum rx_status rx_geodesic_dijkstra(struct rx_ctx *ctx, const struct rx_mesh *m, uint32_t source,
                                    float *dist);

/* One scene's table. */
struct rx_geodesic_table; /* opaque, immutable once made */

/* Computes the fields of sources on m with g and keeps them with the n × n
 * table between the sources. The table copies what it needs: m and sources
 * may be freed after. *out owned by the caller (rx_geodesic_table_destroy). */
enum rx_status rx_geodesic_table_create(struct rx_geodesic *g, const struct rx_mesh *m,
                                        const uint32_t *sources, size_t n,
                                        struct rx_geodesic_table **out);
void rx_geodesic_table_destroy(struct rx_geodesic_table *t); /* NULL is fine */
/* N × n: Γ(x_i, C_j) at [i · n + j]. Owned by the table. */
const float *rx_geodesic_table_field(const struct rx_geodesic_table *t, uint32_t *n_vertices,
                                     uint32_t *n_sources);
/* n × n, symmetric with a zero diagonal: Γ(C_i, C_j) at [i · n + j], the mean
 * of the two fields' values (they differ by the discretisation error only).
 * Owned by the table. */
const float *rx_geodesic_table_sources(const struct rx_geodesic_table *t);
/* 1 when t was made for this mesh (same vertex and triangle counts and a hash
 * of the arrays) and these sources: the check a caller reusing a scene's
 * table makes. */
int rx_geodesic_table_matches(const struct rx_geodesic_table *t, const struct rx_mesh *m,
                              const uint32_t *sources, size_t n);

#endif
