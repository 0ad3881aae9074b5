/*
 * Contour registration (paper section 3.2): the TPS-L2 method of Jian &
 * Vemuri, "Robust Point Set Registration Using Gaussian Mixture Models"
 * (TPAMI 2011). A model point set (the person's contour C_R) is moved by a 2D
 * thin-plate spline T onto a target point set (the flat garment's contour C_F)
 * by minimising the L2 distance between the two Gaussian mixtures.
 *
 * Normalisation: each set is mapped to [0,1] by its own bounding box, per axis
 * (the paper's choice; RX_REGISTER_NORM_PER_AXIS) or isotropically by the
 * larger side, centred (RX_REGISTER_NORM_ISOTROPIC: keeps aspect ratios, for
 * contours whose shapes differ in proportion). All sigmas are in these units.
 *
 * The warp, in normalised model coordinates x̂, with the m model points as
 * the control points c_k:
 *	T(x̂) = [1 x̂] A + Σ_k U(|x̂ − c_k|) w_k,   U(r) = r² log r,
 * with A 3×2 (translation + linear part) and w = Q2 t (m×2), where Q2 spans
 * the null space of [1 c]ᵀ (QR of [1 c]); so the TPS side conditions
 * Σ w_k = 0, Σ w_k c_kᵀ = 0 hold for any t ((m−3)×2). The parameters are
 * (A, t): 2m numbers, starting at A = identity, t = 0. T maps into the
 * normalised target frame; rx_register_warp undoes that normalisation.
 *
 * Cost of one level (sigma σ, lambda λ), with G_σ(a, b) = exp(−|a − b|²/σ²)
 * (the Gauss transform of the reference code), T_i = T(c_i), the n
 * normalised target points y_j:
 *	f = 1/m² ΣΣ G(T_i, T_k) − 2/(mn) ΣΣ G(T_i, y_j) + 1/n² ΣΣ G(y_j, y_l)
 *	    + λ tr(tᵀ Q2ᵀ K Q2 t)
 * The last Gaussian term is constant; it makes the L2 part the squared
 * distance of the two mixture embeddings (≥ 0, 0 at a perfect match).
 * K_ik = U(|c_i − c_k|) is the bending kernel.
 *
 * Levels: a list of (sigma, lambda, max evaluations), each minimised by
 * L-BFGS (liblbfgs, history of 30 pairs) from where the previous one stopped.
 * A level stops at its first iteration end with at least max evaluations
 * used, when the cost has stopped falling (stop_delta), or when L-BFGS
 * converges or can make no more progress.
 *
 * Implementations of the O(m·n) Gaussian sums: "cpu" (the reference, on a
 * pool of the online CPUs) and "opencl" (double precision; the device needs
 * cl_khr_fp64). Both sum in double and skip the same pairs (|a − b|²/σ² >
 * 40, terms below 4e-18), each in its own fixed order (the CPU's vector
 * paths with an inlined exp, register_simd.c; kernels/gmm.cl in double8),
 * so costs and gradients agree to ~1e-14 relative. docs/register.md: the
 * stopping rule's measurements and where the time goes.
 */
#ifndef RX_REGISTER_REGISTER_H
#define RX_REGISTER_REGISTER_H

#include <stddef.h>

#include "core/rx.h"

#define RX_REGISTER_MIN_POINTS 8    /* fewer points cannot pin a TPS down */
#define RX_REGISTER_MAX_POINTS 4096 /* K is dense: m² doubles (128 MiB at most) */
#define RX_REGISTER_MAX_LEVELS 8

enum rx_register_norm {
	RX_REGISTER_NORM_PER_AXIS = 0, /* x and y each to [0,1] (the paper) */
	RX_REGISTER_NORM_ISOTROPIC,    /* one scale, larger side to [0,1] */
};

struct rx_register_level {
	double sigma;  /* Gaussian scale, normalised units, > 0 */
	double lambda; /* bending weight, >= 0 */
	int max_evals; /* >= 1 */
};

struct rx_register_opts {
	int n_levels; /* 1..RX_REGISTER_MAX_LEVELS */
	struct rx_register_level level[RX_REGISTER_MAX_LEVELS];
	enum rx_register_norm norm;
	/* A level also ends when its cost fell by less than this fraction over
	 * the last 5 iterations (liblbfgs's delta test); 0 = only max_evals.
	 * The default, 1e-3, ends the two levels after 150-240 of their 550
	 * evaluations on synth scenes' contours with the same landmark error
	 * over 40 scenes as the caps alone, and after 144 on the benchmark's
	 * warp (docs/register.md: the remaining evaluations lower the cost by
	 * little and move the partners by less than their error). */
	double stop_delta;
};

/* The default schedule: the paper's sigma 0.2 then 0.1 with 50 and 500
 * evaluations (caps); the paper gives no lambda, ours are 0.01 then 0.001
 * (small enough to recover a known warp, large enough to keep the warp
 * fold-free); stop_delta 1e-3. */
void rx_register_defaults(struct rx_register_opts *o);

/* Per-level outcome of the last run. */
struct rx_register_stats {
	int n_levels;
	int evals[RX_REGISTER_MAX_LEVELS];      /* cost evaluations used */
	int lbfgs_code[RX_REGISTER_MAX_LEVELS]; /* liblbfgs's return value */
	double cost[RX_REGISTER_MAX_LEVELS];    /* f at the level's end */
	double final_cost;                      /* f of the last level */
};

struct rx_register; /* opaque: the implementation's device buffers and kernels,
                     * the current warp, K and the QR of the model */

/* Creates a registration on impl, opening the context's device if needed (a
 * missing device is RX_ERR_NO_DEVICE; an OpenCL device without fp64 is
 * RX_ERR_UNSUPPORTED). *out is owned by the caller: free it with
 * rx_register_destroy, before the context. */
enum rx_status rx_register_create(struct rx_ctx *ctx, enum rx_impl impl, struct rx_register **out);

/* Registers model (n_model points) onto target (n_target points), both in
 * any common units (pixels), with opts (NULL = defaults). Both counts must be
 * RX_REGISTER_MIN_POINTS..RX_REGISTER_MAX_POINTS, every coordinate finite,
 * and each set must span some area (not all points equal or on one line).
 * The arrays are only read during the call. The warp found stays in r (it
 * replaces the previous one) for rx_register_warp; stats (NULL = not wanted)
 * gets the per-level outcome. */
enum rx_status rx_register_run(struct rx_register *r, const double (*model)[2], size_t n_model,
                               const double (*target)[2], size_t n_target,
                               const struct rx_register_opts *opts,
                               struct rx_register_stats *stats);

/* Applies the last run's warp to n points given in model units, writing the
 * results in target units to out (caller-owned, n entries; may alias pts).
 * RX_ERR_INVALID_ARG before a successful run. */
enum rx_status rx_register_warp(struct rx_register *r, const double (*pts)[2], size_t n,
                                double (*out)[2]);

/* The pieces of a run, for tests and tools. rx_register_prepare normalises
 * both sets and builds K and the QR (checks as rx_register_run; no warp is kept
 * until a run). rx_register_cost evaluates f and, if grad is not NULL, its
 * gradient for param (2·n_model numbers: rows of (A; t) as in the header
 * comment, x then y), with level (sigma, lambda); max_evals is ignored. */
enum rx_status rx_register_prepare(struct rx_register *r, const double (*model)[2], size_t n_model,
                                   const double (*target)[2], size_t n_target,
                                   enum rx_register_norm norm);
enum rx_status rx_register_cost(struct rx_register *r, const double *param,
                                const struct rx_register_level *level, double *cost, double *grad);
/* Number of parameters after rx_register_prepare (2·n_model; 0 before). */
size_t rx_register_n_params(const struct rx_register *r);
/* The identity warp's parameters (A = identity, t = 0) into param. */
void rx_register_identity(const struct rx_register *r, double *param);

/* "cpu" or "opencl"; static string. */
const char *rx_register_name(const struct rx_register *r);

void rx_register_destroy(struct rx_register *r); /* NULL is fine */

/*
 * Correspondences: for each of the k points pts (model units, in contour
 * order), its partner on the closed target polyline (n_target vertices in
 * order, target units): the closest point of the polyline to T(pts_j), then
 * made cyclic monotone along the polyline (isotonic fit of the arc-length
 * positions, in whichever direction the majority of steps go), so no two
 * partners cross. partners (k entries) and, if not NULL, pos (k arc-length
 * positions in [0, polyline length)) are caller-owned.
 */
enum rx_status rx_register_correspond(struct rx_register *r, const double (*pts)[2], size_t k,
                                      const double (*target)[2], size_t n_target,
                                      double (*partners)[2], double *pos);

/* The building blocks of rx_register_correspond, for tests and tools:
 * closest point of the closed polyline poly (n >= 2 vertices) to q; returns
 * its arc-length position and writes the point to out. */
double rx_register_closest_on_polyline(const double (*poly)[2], size_t n, const double q[2],
                                       double out[2]);
/* The same for many queries: the polyline (borrowed; n >= 2) made once
 * into blocks of segments with boxes, so a query skips the blocks that
 * cannot hold a nearer point. Each query returns what
 * rx_register_closest_on_polyline does, to the bit (the same operations
 * per segment, the first least distance). Read-only after create: queries
 * may run on any threads. */
struct rx_register_polyline;
enum rx_status rx_register_polyline_create(struct rx_ctx *ctx, const double (*poly)[2], size_t n,
                                           struct rx_register_polyline **out);
double rx_register_polyline_closest(const struct rx_register_polyline *pl, const double q[2],
                                    double out[2]);
void rx_register_polyline_destroy(struct rx_register_polyline *pl); /* NULL is fine */
/* Makes k positions on a closed curve of length len cyclic monotone in place
 * (least-squares isotonic fit along the majority direction). Returns 0, or -1
 * when out of memory (pos then unchanged: not monotone). */
int rx_register_monotone(double *pos, size_t k, double len);

/*
 * Files (host/register/register_io.c). A contour file is the segmentation
 * stage's contour.json: {"points": [[x, y], ...]} in pixel coordinates, a
 * closed polygon in order, at most RX_REGISTER_MAX_CONTOUR points.
 * rx_register_load_contour gives *pts (caller-owned, free()) and *n; a
 * malformed file is RX_ERR_FORMAT naming the field.
 */
#define RX_REGISTER_MAX_CONTOUR 100000
enum rx_status rx_register_load_contour(struct rx_ctx *ctx, const char *path, double (**pts)[2],
                                        size_t *n);
/* Writes {"scene": [[x, y], ...], "garment": [[x, y], ...]} (k pairs)
 * atomically to path. */
enum rx_status rx_register_save_correspondences(struct rx_ctx *ctx, const char *path,
                                                const double (*scene)[2],
                                                const double (*garment)[2], size_t k);

#endif
