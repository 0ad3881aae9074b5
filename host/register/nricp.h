/*
 * Optimal-step non-rigid ICP (Amberg, Romdhani & Vetter, CVPR 2007) in 2D: a
 * baseline of the paper's evaluation (docs/baselines.md).
 *
 * A template triangle mesh over the flat garment's mask (a regular grid of
 * nodes, two triangles per cell whose centroid is in the mask) is deformed
 * onto a target mask. Each node i carries an affine map X_i (3 × 2: the node
 * moves to [x y 1] X_i); for a fixed set of closest-point targets U with
 * weights W the cost
 *     E(X) = || alpha (M kron G) X ||^2 + || W (D X - U) ||^2
 * (M the node-arc incidence matrix of the mesh edges, G = diag(1, 1, gamma),
 * D the template positions) is minimised exactly through its normal
 * equations, which are banded when nodes are numbered along the grid's
 * shorter side (LAPACKE_dpbsv, banded Cholesky). Targets: every template
 * outline node goes to the nearest target outline pixel; an inner node
 * outside the target mask to the nearest target pixel (on its outline); an
 * inner node inside the mask has no data term (its distance to the mask is
 * zero, with zero gradient). The stiffness alpha falls geometrically from
 * alpha_max to alpha_min; at each alpha, targets and solve alternate until no
 * node moves more than eps_px or max_inner solves were made.
 *
 * Coordinates are normalised as for CPD (template nodes and target mask
 * pixels each to zero mean, unit root-mean-square radius), so the first,
 * stiffest step starts from the template placed at the mask's centroid and
 * scale and the alphas are in those units.
 */
#ifndef RX_REGISTER_NRICP_H
#define RX_REGISTER_NRICP_H

#include "core/image.h"

#define RX_NRICP_MIN_NODES 16
#define RX_NRICP_MAX_NODES 20000

struct rx_nricp_template {
	uint32_t n_nodes, n_tri, n_edges;
	double (*node)[2];      /* node positions, mask pixels */
	uint32_t (*tri)[3];     /* n_tri node triples */
	uint32_t (*edge)[2];    /* n_edges, each a < b */
	unsigned char *outline; /* n_nodes: 1 on the mesh's boundary */
	double spacing;         /* grid step, pixels */
	uint32_t band;          /* max b - a over edges */
};
/* The template of mask (U8 × 1, non-zero = in), about `nodes` nodes: grid
 * step sqrt(area / nodes), the largest connected piece kept. Every array is
 * owned by *out (rx_nricp_template_free). RX_ERR_INVALID_ARG for an empty or
 * tiny mask (fewer than RX_NRICP_MIN_NODES nodes) or nodes out of range. */
enum rx_status rx_nricp_template(struct rx_ctx *ctx, const struct rx_image *mask, int nodes,
                                 struct rx_nricp_template *out);
void rx_nricp_template_free(struct rx_nricp_template *t); /* NULL is fine */

struct rx_nricp_opts {
	int nodes;        /* template nodes asked for (400) */
	double alpha_max; /* first stiffness (50) */
	double alpha_min; /* last stiffness (0.5) */
	int n_alpha;      /* steps, geometric from alpha_max to alpha_min (10) */
	int max_inner;    /* solves per step at most (15) */
	double eps_px;    /* a step ends when no node moves more (0.1 px) */
	double gamma;     /* weight of the translation in G (1) */
};
void rx_nricp_defaults(struct rx_nricp_opts *o);

struct rx_nricp_stats {
	int solves;        /* banded solves made, all steps */
	int capped;        /* steps that hit max_inner */
	double outline_px; /* mean distance of outline nodes to the target outline */
	double ms;
};

/* Deforms t onto target (U8 × 1 mask, any size): moved (caller-owned,
 * t->n_nodes entries) gets each node's final position in target pixels.
 * RX_ERR_INVALID_ARG for an empty target or options out of range,
 * RX_ERR_SINGULAR when a system is not positive definite or a result not
 * finite. stats may be NULL. */
enum rx_status rx_nricp_run(struct rx_ctx *ctx, const struct rx_nricp_template *t,
                            const struct rx_image *target, const struct rx_nricp_opts *o,
                            double (*moved)[2], struct rx_nricp_stats *stats);

#endif
