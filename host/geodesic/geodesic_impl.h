/* What an implementation of rx_geodesic provides, and the mesh topology the
 * implementations share (host/geodesic only). */
#ifndef RX_GEODESIC_GEODESIC_IMPL_H
#define RX_GEODESIC_GEODESIC_IMPL_H

#include "geodesic/geodesic.h"

/* Corner lists: the triangles around vertex v are entries off[v]..off[v+1]−1
 * of opp, each the other two vertices (a, b) of one triangle. Triangles that
 * repeat a vertex are left out (they add no edge a triangle does not). */
struct rx_geo_topo {
	uint32_t n_vertices;
	uint32_t *off;    /* n_vertices + 1 */
	uint32_t *opp;    /* 2 × off[n_vertices] */
	double *geo;      /* NULL, or rx_geo_topo_geometry's 9 doubles a triangle */
	uint32_t *corner; /* with geo: entry → 4 × triangle + the vertex's corner */
};

enum rx_status rx_geo_topo_build(struct rx_ctx *ctx, const struct rx_mesh *m,
                                 struct rx_geo_topo *t);
void rx_geo_topo_free(struct rx_geo_topo *t);
/* Adds each corner entry's edge lengths and products, so fast marching from
 * many sources does not recompute them per update (same results). */
enum rx_status rx_geo_topo_geometry(struct rx_ctx *ctx, const struct rx_mesh *m,
                                    struct rx_geo_topo *t);

/* The local update at C from A, B with values ua, ub (double precision):
 * the planar-front solve when the front comes through the triangle, else the
 * smaller edge update. */
double rx_geo_update(const float *C, const float *A, const float *B, double ua, double ub);

/* Fast marching from one source into u (n_vertices doubles, written);
 * scratch is reused between calls. dijkstra: edge updates only. rings: the
 * start ball (RX_GEODESIC_INIT_RINGS; 0 for none). */
struct rx_geo_fmm;
enum rx_status rx_geo_fmm_create(struct rx_ctx *ctx, uint32_t n_vertices, struct rx_geo_fmm **out);
void rx_geo_fmm_destroy(struct rx_geo_fmm *f);
void rx_geo_fmm_run(struct rx_geo_fmm *f, const struct rx_mesh *m, const struct rx_geo_topo *t,
                    uint32_t source, int dijkstra, int rings, double *u);
/* The vertices within rings edge steps of source, source first; returns the
 * count, the list is rx_geo_ball_list's (valid until the next call). */
uint32_t rx_geo_ball(struct rx_geo_fmm *f, const struct rx_geo_topo *t, uint32_t source, int rings);
const uint32_t *rx_geo_ball_list(const struct rx_geo_fmm *f);

/* One triangle corner C with the others A, B in the form the float update
 * needs: l1 = |A − C|, l2 = |B − C|, g11, g12, g22 (Gram matrix), det,
 * p = g22 − g12, q = g11 − g12, qa = g11 + g22 − 2 g12, 1/qa (NaN where
 * rx_geo_update takes the edge updates only). Shared by cpu-sweep and opencl. */
void rx_geo_corner(float g[10], const float *C, const float *A, const float *B);
/* The mesh's two widest coordinate axes (a depth mesh's image plane), for
 * vertex orders. */
void rx_geo_plane_axes(const struct rx_mesh *m, int *ax, int *ay);
/* Stable LSD radix sort of n keys, 8 bits a pass (a pass whose byte is the
 * same in every key is skipped), each key's val (uint32) moved with it
 * unless val is NULL; tk, tv: n scratch each (tv unused without val). Keys
 * that come in rank order keep it where equal: the order qsort by (key,
 * rank) gives, without its comparator calls. */
void rx_geo_radix(uint64_t *key, uint32_t *val, uint64_t *tk, uint32_t *tv, uint32_t n);
/* The vertices in Morton order of their (x, y) over those axes, quantised to
 * 16 bits each: key[r] = code << 32 | vertex, sorted (n_vertices entries). */
void rx_geo_morton(const struct rx_mesh *m, uint64_t *key);

/* One corner of a triangle around vertex C, the other corners A and B, in the
 * form the update needs (rx_geo_update's quadratic times det, floats). */
struct rx_geo_entry {
	uint32_t a, b;       /* internal vertex ids */
	float l1, l2;        /* |A − C|, |B − C| */
	float g11, g12, g22; /* Gram matrix of A − C, B − C */
	float det, p, q;     /* g11 g22 − g12², g22 − g12, g11 − g12 */
	float qa, inv_qa;    /* g11 + g22 − 2 g12 and its inverse; NaN: edges only */
};

/* A sweep order: vertices vert[0..n) (internal ids) with their entries
 * ent[off[i]..off[i+1]) stored in that order, so a sweep streams them. */
struct rx_geo_order {
	uint32_t *vert, *off;
	struct rx_geo_entry *ent;
};

/* The sweep orders sort the vertices by s1 = x + y and by s2 = x − y over the
 * mesh's two widest coordinate axes; forward and backward over both: the four
 * quadrants of front directions. Internal ids (the field's rows) are a Morton
 * order, so both orders walk through nearby rows: a large mesh's sweep stays
 * in cache whichever diagonal it follows. */
struct rx_geo_sweep {
	uint32_t nv;
	uint32_t *orig; /* internal id → mesh vertex */
	uint32_t *rank; /* mesh vertex → internal id */
	struct rx_geo_order ord[2];
};

enum rx_status rx_geo_sweep_build(struct rx_ctx *ctx, const struct rx_mesh *m,
                                  const struct rx_geo_topo *t, struct rx_geo_sweep *s);
void rx_geo_sweep_free(struct rx_geo_sweep *s);

/* Tiles for the OpenCL block Gauss–Seidel (kernels/geodesic.cl has the
 * layout): vertices cut into runs of a Morton order, each with its halo and
 * its corner entries in local indices; tiles coloured so that adjacent ones
 * differ. */
struct rx_geo_tiles {
	uint32_t n_tiles, n_colours, max_loc, n_loc, n_ent;
	uint32_t *loc_off, *own, *loc, *ent_off; /* n_tiles + 1, n_tiles, n_loc, n_loc + 1 */
	float *ent;                              /* 12 × n_ent */
	uint32_t *adj_off, *adj;                 /* n_tiles + 1, adj_off[n_tiles] */
	uint32_t *by_colour, *colour_off;        /* n_tiles, n_colours + 1 */
};
enum rx_status rx_geo_tiles_build(struct rx_ctx *ctx, const struct rx_mesh *m,
                                  const struct rx_geo_topo *t, uint32_t tile_size,
                                  struct rx_geo_tiles *out);
void rx_geo_tiles_free(struct rx_geo_tiles *t);

struct rx_geodesic_ops {
	const char *name;
	enum rx_status (*init)(struct rx_geodesic *g);
	enum rx_status (*fields)(struct rx_geodesic *g, const struct rx_mesh *m,
	                         const struct rx_geo_topo *t, const uint32_t *sources, size_t n,
	                         float *dist);
	void (*fini)(struct rx_geodesic *g); /* also after a failed init */
};

struct rx_geodesic {
	struct rx_ctx *ctx; /* borrowed */
	const struct rx_geodesic_ops *ops;
	void *priv;
	double rel_tol;
	int max_iter; /* 0: the default for the mesh */
	int iterations;
};

extern const struct rx_geodesic_ops rx_geodesic_cl_ops;
extern const struct rx_geodesic_ops rx_geodesic_cl_tiles_ops;
extern const struct rx_geodesic_ops rx_geodesic_sweep_ops;

#endif
