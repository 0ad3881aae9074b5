/*
 * Non-rigid Coherent Point Drift (Myronenko & Song, TPAMI 2010) in 2D: a
 * baseline of the paper's evaluation (docs/baselines.md).
 *
 * The moving set Y (m points) is a Gaussian mixture whose centroids move by a
 * smooth displacement field v(y) = sum_j G(y, y_j) w_j with Gaussian kernel
 * G(a, b) = exp(-|a - b|^2 / (2 beta^2)); EM fits it to the fixed set X (n
 * points): the E-step gives the posterior P of centroid m for point n (with a
 * uniform outlier component of weight w), the M-step solves
 * (G + lambda sigma^2 d(P1)^-1) W = d(P1)^-1 P X - Y and updates sigma^2.
 * Both sets are first normalised to zero mean and unit root-mean-square
 * radius each, as in the authors' code, so beta and lambda are in those units.
 *
 * The M-step uses the k largest eigenpairs of G (G ~ Q L Q^T, LAPACKE
 * dsyevr once per run) and the Woodbury identity, so each iteration costs
 * O(m k^2) instead of an m x m solve (the authors' "lowrank" option).
 */
#ifndef RX_REGISTER_CPD_H
#define RX_REGISTER_CPD_H

#include "core/rx.h"

#define RX_CPD_MIN_POINTS 8
#define RX_CPD_MAX_MOVING 5000 /* G is m × m doubles */
#define RX_CPD_MAX_FIXED  200000

struct rx_cpd_opts {
	double beta;   /* kernel width, normalised units (2, the authors' default) */
	double lambda; /* smoothness weight (3, the authors' default) */
	double w;      /* outlier weight, 0 <= w < 1 (0.1) */
	int max_iter;  /* EM iterations at most (150, the authors' default) */
	double tol;    /* stop when the relative change of the negative
	                  log-likelihood is below this (1e-5) */
	int rank;      /* eigenpairs of G kept at most (60; those under 1e-8 of
	                  the largest are dropped: beta = 2 leaves about 25) */
};
void rx_cpd_defaults(struct rx_cpd_opts *o);

struct rx_cpd_stats {
	int iterations; /* EM iterations run */
	int converged;  /* 1: tol reached (0: max_iter hit, which is allowed) */
	int rank;       /* eigenpairs used */
	double sigma2;  /* final variance, normalised units */
	double ms;      /* time spent */
};

/* Registers y (m points, moving) onto x (n points, fixed), both in any common
 * units (pixels): t (caller-owned, m entries) gets the moved y in x's units.
 * RX_ERR_INVALID_ARG for fewer than RX_CPD_MIN_POINTS points in a set, more
 * than RX_CPD_MAX_MOVING / RX_CPD_MAX_FIXED, non-finite coordinates, a set without extent or
 * options out of range; RX_ERR_SINGULAR when EM degenerates (sigma^2 or the
 * solution not finite). stats may be NULL. */
enum rx_status rx_cpd_run(struct rx_ctx *ctx, const double (*x)[2], size_t n, const double (*y)[2],
                          size_t m, const struct rx_cpd_opts *o, double (*t)[2],
                          struct rx_cpd_stats *stats);

#endif
