/*
 * Thin-plate spline mapping from the body surface to the flat garment image
 * (paper, section "Inner contour matching": the ω system is its equation 3,
 * \label{eq:tps}, the evaluation equation 4; equation 1 is the Euclidean
 * form, equation 2 the geodesic distance).
 *
 * Solve: n contour points with 3D positions C_R (metres) and partners C_F
 * (garment-image pixels) give the coefficients ω of
 *	[K̇ + λI  P] ω = [C_F]      K̇_ij = κ(Γ(C_R_i, C_R_j)),  P = [1 | C_R],
 *	[Pᵀ      0]     [ 0 ]      κ(d) = d² log d,  κ(0) = 0.
 * Evaluate: W = [K̈ | 1 | X] ω, K̈_ij = κ(Γ(X_i, C_R_j)), for N vertices X.
 * Γ is the geodesic distance on the surface (the paper's method) or the
 * straight 3D distance (the Euclidean TPS it is compared with); the caller
 * passes the tables, and rx_tps_dist_table builds the Euclidean ones.
 *
 * Units and λ. Lengths are divided by L = mean Γ(C_R_i, C_R_j) over i ≠ j
 * before κ is applied, and the affine columns use C_R centred and scaled
 * along its principal axes; so a scene in millimetres gives the same mapping
 * as one in metres, and P is well scaled. (For the Euclidean TPS with λ = 0
 * the rescaling changes nothing at all: the d² log L term it adds lies in the
 * affine span.) The regulariser is λ = λ_rel · mean |K̇_ij| (i ≠ j, in those
 * units). λ_rel = 0 interpolates; λ_rel > 0 smooths toward the affine map
 * (with Euclidean distances κ is conditionally positive definite, so the
 * bending energy ωᵀK̇ω is positive; geodesic tables carry no such
 * guarantee: on garment scenes K̇ has negative eigenvalues on the null space
 * of Pᵀ, and K̇ + λI turns singular where λ meets one of them, so for
 * λ_rel > 0 on such a kernel λ moves, within a factor 2, to where the
 * nearest crossing is farthest: see RX_TPS_LAMBDA_MARGIN and info.lambda_abs);
 * λ_rel < 0 is accepted because the paper uses λ = −1000, in
 * units it does not give: with millimetres and a garment ~300 mm across,
 * mean |K̇| is ~5·10⁵ mm², so −1000 is roughly λ_rel ≈ −0.002, nearly
 * interpolation (and closer to singular: the condition estimate grows).
 *
 * A contour that lies in a plane (rank-2 spread) keeps a 2D affine part in
 * that plane: the paper's 4-column P would be singular there, and a flat
 * patch is a legitimate (if unlikely) scene. Collinear or coincident control
 * points, two control points at distance 0, and systems whose condition
 * estimate exceeds RX_TPS_COND_MAX are RX_ERR_SINGULAR with a message,
 * never NaN coefficients; NaN or infinite inputs are RX_ERR_INVALID_ARG.
 *
 * Implementations: "cpu" (the reference, double throughout) and "opencl"
 * (kernels/tps_eval.cl; double where the device has fp64, else float; within
 * 1e-5 of the reference relative to the largest |W|; RETEX_TPS_FP32=1 forces
 * float, for testing that path on fp64 devices). The solve is the same
 * LAPACK call for both; the OpenCL one keeps ω on the device for evaluation.
 */
#ifndef RX_TPS_TPS_H
#define RX_TPS_TPS_H

#include <stddef.h>

#include "core/rx.h"

#define RX_TPS_MIN_POINTS 4    /* fewer cannot fix a 3D affine map */
#define RX_TPS_MAX_POINTS 4096 /* the dense (n+4)² solve stays small */
#define RX_TPS_COND_MAX   1e12 /* 1/rcond beyond this is singular */
#define RX_TPS_PLANE_TOL  1e-7 /* spread along an axis below this × the largest: flat */
/* λ > 0 on an indefinite kernel: min |eigenvalue + λ| ≥ this × λ is kept,
 * else λ moves within a factor RX_TPS_LAMBDA_SPAN to where it is largest. */
#define RX_TPS_LAMBDA_MARGIN 0.5
#define RX_TPS_LAMBDA_SPAN   2.0

struct rx_tps; /* opaque: the solved spline and the device buffers */

/* What one solve found. */
struct rx_tps_info {
	int n;              /* control points */
	int affine_rank;    /* 3, or 2 for a planar contour */
	double length_unit; /* L: mean Γ over i ≠ j, in the caller's unit */
	double kernel_mean; /* mean |K̇_ij| over i ≠ j, lengths in units of L */
	double lambda_abs;  /* λ added to K̇'s diagonal: lambda_rel · kernel_mean, or
	                       within a factor 2 of it off the kernel's crossings */
	double eig_min;     /* smallest eigenvalue of K̇ on the null space of Pᵀ (units
	                       of L; NAN when lambda_rel <= 0, where it is not needed) */
	double rcond;       /* LAPACK's reciprocal condition estimate (1-norm) */
	double cond;        /* 1 / rcond */
	double fit_max_px;  /* max |W(C_R_i) − C_F_i|: 0 up to rounding when λ = 0 */
	double solve_ms;
};

/* Creates a spline on impl ("cpu" or "opencl"; a missing OpenCL device is
 * RX_ERR_NO_DEVICE). *out is owned by the caller: free with rx_tps_destroy,
 * before the context. */
enum rx_status rx_tps_create(struct rx_ctx *ctx, enum rx_impl impl, struct rx_tps **out);

/* Solves for ω. c_r: n×3 positions, c_f: n×2 garment pixels, gamma_nn: n×n
 * distances Γ(C_R_i, C_R_j), rows packed (row i = from point i), ≥ 0, zero
 * diagonal, symmetric within 2% + 1% of L (fast marching gives slightly
 * different values from each end; the mean of Γ_ij and Γ_ji is used). lambda_rel:
 * finite, see above. info may be NULL. All inputs are borrowed for the call.
 * On error the spline is left unsolved (rx_tps_eval refuses it). */
enum rx_status rx_tps_solve(struct rx_tps *t, int n, const double *c_r, const double *c_f,
                            const float *gamma_nn, double lambda_rel, struct rx_tps_info *info);

/* A solve in two halves, so that the garments on one scene factorise once:
 * the scene's (rx_tps_system_create: the checks of c_r, Γ and lambda_rel,
 * the kernel, λ, the factorised system and its condition; the errors of
 * rx_tps_solve that depend on these alone, on ctx) and the garment's
 * (rx_tps_solve_system: c_f, the back-substitution, the model and info).
 * rx_tps_solve is the two in one call: the same spline to the bit. A system
 * is read-only once made, so solves on several threads may share it; the
 * inputs are copied. *out is owned by the caller: rx_tps_system_destroy. */
struct rx_tps_system;
enum rx_status rx_tps_system_create(struct rx_ctx *ctx, int n, const double *c_r,
                                    const float *gamma_nn, double lambda_rel,
                                    struct rx_tps_system **out);
int rx_tps_system_points(const struct rx_tps_system *s); /* n; 0 for NULL */
void rx_tps_system_destroy(struct rx_tps_system *s);     /* NULL is fine */
/* info->solve_ms: this half's time only. */
enum rx_status rx_tps_solve_system(struct rx_tps *t, const struct rx_tps_system *s,
                                   const double *c_f, struct rx_tps_info *info);

/* Evaluates the solved spline at n_x vertices. x: n_x×3 positions, gamma:
 * n_x×n distances Γ(X_i, C_R_j) (row i = vertex i), out_uv: n_x×2 garment
 * pixels, caller-owned, overwritten. Inputs are borrowed for the call; on
 * error out_uv is unspecified. A NaN, infinite or negative Γ or a
 * non-finite position is RX_ERR_INVALID_ARG; a W that overflows (float
 * devices, absurd distances) is RX_ERR_LIMIT. */
enum rx_status rx_tps_eval(struct rx_tps *t, size_t n_x, const double *x, const float *gamma,
                           double *out_uv);

/* "cpu" or "opencl"; static string. */
const char *rx_tps_name(const struct rx_tps *t);

void rx_tps_destroy(struct rx_tps *t); /* NULL is fine */

/* The Euclidean tables: out[i·n_b + j] = |a_i − b_j| for a: n_a×3 and
 * b: n_b×3 (pass a = b for the n×n table). out is caller-owned, n_a×n_b. */
enum rx_status rx_tps_dist_table(struct rx_ctx *ctx, size_t n_a, const double *a, size_t n_b,
                                 const double *b, float *out);

#endif
