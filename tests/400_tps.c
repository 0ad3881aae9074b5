/* TPS solve and reference evaluation: an affine correspondence is
 * reproduced exactly (plane and curved contours, both variants, any length
 * unit); on a cylinder the geodesic TPS unrolls far better than the
 * Euclidean one; degenerate and malformed inputs are refused. */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "rxtest.h"
#include "tps/tps.h"
#include "tps_fixtures.h"

/* uv = M (s, t) + b in the plane's own orthonormal coordinates (s, t). */
static void plane_point(double s, double t, double *p, double *uv)
{
	/* Orthonormal e1, e2 of the tilted plane through (0.1, -0.2, 1.3). */
	static const double e1[3] = {0.8, 0.0, 0.6}, e2[3] = {0.36, 0.8, -0.48};
	for (int c = 0; c < 3; c++)
		p[c] = (c == 0 ? 0.1 : c == 1 ? -0.2 : 1.3) + s * e1[c] + t * e2[c];
	uv[0] = 240 + 1100 * s + 180 * t;
	uv[1] = 310 - 90 * s + 950 * t;
}

static double max_err(size_t n, const double *a, const double *b)
{
	double m = 0, mean;
	uv_error(n, a, b, &mean, &m);
	return m;
}

/* A planar contour (an ellipse) and interior vertices, geodesic = Euclidean
 * built analytically from (s, t), and the 3D Euclidean tables. */
static void check_plane(struct rx_ctx *ctx)
{
	enum { N = 48, NX = 400 };
	double st[N][2], xs[NX][2], c_r[N * 3], c_f[N * 2], x[NX * 3], truth[NX * 2], uv[NX * 2];
	float geo_nn[N * N], geo_xn[NX * N], euc_nn[N * N], euc_xn[NX * N];
	struct rx_tps *t = NULL;
	struct rx_tps_info info;

	for (int i = 0; i < N; i++) {
		double a = 2 * M_PI * i / N;
		st[i][0] = 0.2 * cos(a);
		st[i][1] = 0.13 * sin(a) + 0.02 * sin(3 * a);
		plane_point(st[i][0], st[i][1], c_r + 3 * i, c_f + 2 * i);
	}
	for (int i = 0; i < NX; i++) {
		double a = 2 * M_PI * (i % 20) / 20, rr = 0.9 * (i / 20 + 0.5) / 20;
		xs[i][0] = 0.2 * rr * cos(a);
		xs[i][1] = 0.13 * rr * sin(a);
		plane_point(xs[i][0], xs[i][1], x + 3 * i, truth + 2 * i);
	}
	for (int i = 0; i < N; i++)
		for (int j = 0; j < N; j++)
			geo_nn[i * N + j] = (float)hypot(st[i][0] - st[j][0], st[i][1] - st[j][1]);
	for (int i = 0; i < NX; i++)
		for (int j = 0; j < N; j++)
			geo_xn[i * N + j] = (float)hypot(xs[i][0] - st[j][0], xs[i][1] - st[j][1]);
	RXT_OK(ctx, rx_tps_dist_table(ctx, N, c_r, N, c_r, euc_nn));
	RXT_OK(ctx, rx_tps_dist_table(ctx, NX, x, N, c_r, euc_xn));
	RXT_OK(ctx, rx_tps_create(ctx, RX_IMPL_CPU, &t));
	if (!t)
		return;
	for (int variant = 0; variant < 2; variant++) {
		const float *gnn = variant ? euc_nn : geo_nn, *gxn = variant ? euc_xn : geo_xn;
		const char *name = variant ? "euclidean" : "geodesic";
		for (int l = 0; l < 2; l++) {
			double lam = l ? 0.1 : 0.0, e;
			RXT_OK(ctx, rx_tps_solve(t, N, c_r, c_f, gnn, lam, &info));
			RXT_OK(ctx, rx_tps_eval(t, NX, x, gxn, uv));
			e = max_err(NX, uv, truth);
			fprintf(stderr,
			        "plane %s lambda_rel %g: max err %.3g px, fit %.3g px, rank %d, "
			        "cond %.3g\n",
			        name, lam, e, info.fit_max_px, info.affine_rank, info.cond);
			RXT_CHECK(e < 1e-9 * 1000, "plane %s lambda %g: max error %.3g px", name,
			          lam, e);
			RXT_CHECK(info.affine_rank == 2, "plane: affine rank %d", info.affine_rank);
			RXT_CHECK(info.fit_max_px < 1e-6, "plane: fit %.3g", info.fit_max_px);
			RXT_CHECK(info.cond >= 1 && info.cond < 1e12, "cond %g", info.cond);
		}
	}
	rx_tps_destroy(t);
}

/* A curved contour, an affine map of 3D position, and the same scene in
 * millimetres: the same mapping both times. */
static void check_curved_affine(struct rx_ctx *ctx)
{
	struct cyl c = {.r = 0.12, .theta_max = 1.2, .height = 0.35, .px_per_m = 1, .u0 = 0};
	struct rx_tps *t = NULL;
	struct rx_tps_info info, info_mm;
	double *uv, *uv_mm, *c_r_mm, *x_mm;
	float *g_mm_nn, *g_mm_xn;

	int made = cyl_make(&c, 60, 20, 20) == 0;

	RXT_CHECK(made, "fixture");
	uv = calloc((size_t)c.n_x * 2, sizeof(double));
	uv_mm = calloc((size_t)c.n_x * 2, sizeof(double));
	c_r_mm = calloc((size_t)c.n * 3, sizeof(double));
	x_mm = calloc((size_t)c.n_x * 3, sizeof(double));
	g_mm_nn = calloc((size_t)c.n * c.n, sizeof(float));
	g_mm_xn = calloc((size_t)c.n_x * c.n, sizeof(float));
	RXT_OK(ctx, rx_tps_create(ctx, RX_IMPL_CPU, &t));
	if (!made || !uv || !uv_mm || !c_r_mm || !x_mm || !g_mm_nn || !g_mm_xn || !t)
		goto done;
	/* Replace the unrolling by a genuinely 3D affine map. */
	for (int i = 0; i < c.n; i++) {
		const double *p = c.c_r + 3 * i;
		c.c_f[2 * i] = 100 + 800 * p[0] - 300 * p[1] + 200 * p[2];
		c.c_f[2 * i + 1] = 50 + 100 * p[0] + 700 * p[1] + 900 * p[2];
	}
	for (int i = 0; i < c.n_x; i++) {
		const double *p = c.x + 3 * i;
		c.truth[2 * i] = 100 + 800 * p[0] - 300 * p[1] + 200 * p[2];
		c.truth[2 * i + 1] = 50 + 100 * p[0] + 700 * p[1] + 900 * p[2];
	}
	for (size_t i = 0; i < (size_t)c.n * 3; i++)
		c_r_mm[i] = 1000 * c.c_r[i];
	for (size_t i = 0; i < (size_t)c.n_x * 3; i++)
		x_mm[i] = 1000 * c.x[i];
	for (size_t i = 0; i < (size_t)c.n * c.n; i++)
		g_mm_nn[i] = 1000 * c.geo_nn[i];
	for (size_t i = 0; i < (size_t)c.n_x * c.n; i++)
		g_mm_xn[i] = 1000 * c.geo_xn[i];
	RXT_OK(ctx, rx_tps_solve(t, c.n, c.c_r, c.c_f, c.geo_nn, 0.05, &info));
	RXT_OK(ctx, rx_tps_eval(t, (size_t)c.n_x, c.x, c.geo_xn, uv));
	RXT_OK(ctx, rx_tps_solve(t, c.n, c_r_mm, c.c_f, g_mm_nn, 0.05, &info_mm));
	RXT_OK(ctx, rx_tps_eval(t, (size_t)c.n_x, x_mm, g_mm_xn, uv_mm));
	fprintf(stderr, "curved affine: max err %.3g px (m), %.3g px (mm); rank %d, cond %.3g\n",
	        max_err((size_t)c.n_x, uv, c.truth), max_err((size_t)c.n_x, uv_mm, c.truth),
	        info.affine_rank, info.cond);
	RXT_CHECK(info.affine_rank == 3, "rank %d", info.affine_rank);
	RXT_CHECK(max_err((size_t)c.n_x, uv, c.truth) < 1e-8, "curved affine, metres");
	RXT_CHECK(max_err((size_t)c.n_x, uv_mm, c.truth) < 1e-8, "curved affine, millimetres");
	RXT_CHECK(fabs(info_mm.length_unit / info.length_unit - 1000) < 1e-3, "L scales");
	RXT_CHECK(fabs(info_mm.lambda_abs / info.lambda_abs - 1) < 1e-6,
	          "lambda_abs does not depend on the unit: %g vs %g", info.lambda_abs,
	          info_mm.lambda_abs);
done:
	rx_tps_destroy(t);
	free(uv);
	free(uv_mm);
	free(c_r_mm);
	free(x_mm);
	free(g_mm_nn);
	free(g_mm_xn);
	cyl_free(&c);
}

/* The paper's Figure 3: a patch that wraps 286° around a cylinder (a
 * sleeve), unrolled isometrically onto the garment image. The Euclidean TPS
 * sees chords across the gap and folds the two edges onto each other; the
 * geodesic one sees the flat distances. A milder patch (115°) is reported
 * too: there the 3D affine part of the paper's W cannot follow the
 * unrolling either, and both variants err by a few pixels. */
static void cylinder_case(struct rx_ctx *ctx, double theta_max, double scale, double e[2][2])
{
	struct cyl c = {.r = 0.11 * scale,
	                .theta_max = theta_max,
	                .height = 0.4 * scale,
	                .px_per_m = 1000 / scale,
	                .u0 = 40,
	                .v0 = 30};
	struct rx_tps *t = NULL;
	struct rx_tps_info info;
	double *uv = NULL;
	float *euc_nn = NULL, *euc_xn = NULL;
	int made = cyl_make(&c, 120, 50, 60) == 0;

	e[0][0] = e[0][1] = e[1][0] = e[1][1] = INFINITY;
	RXT_CHECK(made, "fixture");
	uv = calloc((size_t)c.n_x * 2, sizeof(double));
	euc_nn = calloc((size_t)c.n * c.n, sizeof(float));
	euc_xn = calloc((size_t)c.n_x * c.n, sizeof(float));
	RXT_OK(ctx, rx_tps_create(ctx, RX_IMPL_CPU, &t));
	if (!made || !uv || !euc_nn || !euc_xn || !t)
		goto done;
	RXT_OK(ctx, rx_tps_dist_table(ctx, (size_t)c.n, c.c_r, (size_t)c.n, c.c_r, euc_nn));
	RXT_OK(ctx, rx_tps_dist_table(ctx, (size_t)c.n_x, c.x, (size_t)c.n, c.c_r, euc_xn));
	for (int v = 0; v < 2; v++) {
		RXT_OK(ctx, rx_tps_solve(t, c.n, c.c_r, c.c_f, v ? euc_nn : c.geo_nn, 0.0, &info));
		RXT_OK(ctx, rx_tps_eval(t, (size_t)c.n_x, c.x, v ? euc_xn : c.geo_xn, uv));
		uv_error((size_t)c.n_x, uv, c.truth, &e[v][0], &e[v][1]);
		fprintf(stderr,
		        "cylinder r %.3g m, %.0f deg, %.0f x %.0f px, n %d, N %d, %s: mean err "
		        "%.3f px, max %.3f px; cond %.3g, fit %.2g px\n",
		        c.r, 2 * theta_max * 180 / M_PI, 2 * c.r * c.theta_max * c.px_per_m,
		        c.height * c.px_per_m, c.n, c.n_x, v ? "euclidean" : "geodesic", e[v][0],
		        e[v][1], info.cond, info.fit_max_px);
		RXT_CHECK(info.fit_max_px < 1e-6, "interpolates the contour: %g px",
		          info.fit_max_px);
	}
done:
	rx_tps_destroy(t);
	free(uv);
	free(euc_nn);
	free(euc_xn);
	cyl_free(&c);
}

static void check_cylinder(struct rx_ctx *ctx)
{
	double e[2][2]; /* [geodesic, euclidean][mean, max] px */

	cylinder_case(ctx, 2.5, 1.0, e);
	RXT_CHECK(e[0][0] < 0.2 * e[1][0], "wrapped: geodesic mean %.3f px vs euclidean %.3f px",
	          e[0][0], e[1][0]);
	RXT_CHECK(e[0][1] < 0.2 * e[1][1], "wrapped: geodesic max %.3f px vs euclidean %.3f px",
	          e[0][1], e[1][1]);
	RXT_CHECK(e[0][0] < 5.0 && e[0][1] < 10.0, "wrapped: geodesic mean %.3f, max %.3f px",
	          e[0][0], e[0][1]);
	/* The same scene in other length units: the same pixels (up to the float
	 * rounding of Γ), and each fit exact, over a range of magnitudes that
	 * puts every κ far from the unit (the reference's ln and the solve's
	 * differ in how they get there). */
	for (int k = 0; k < 4; k++) {
		static const double scales[] = {1e-12, 1e-3, 1e3, 1e15};
		double es[2][2];
		cylinder_case(ctx, 2.5, scales[k], es);
		for (int v = 0; v < 2; v++)
			RXT_CHECK(
			        fabs(es[v][0] - e[v][0]) < 1e-3 && fabs(es[v][1] - e[v][1]) < 1e-3,
			        "scale %g, %s: mean %.6f vs %.6f px, max %.6f vs %.6f", scales[k],
			        v ? "euclidean" : "geodesic", es[v][0], e[v][0], es[v][1], e[v][1]);
	}
	cylinder_case(ctx, 1.0, 1.0, e);
	RXT_CHECK(e[0][0] < 6.0 && e[1][0] < 6.0, "mild: mean %.3f (geodesic), %.3f px", e[0][0],
	          e[1][0]);
}

/* A small valid scene to break one way at a time. */
enum { BN = 8 };
struct bad {
	double c_r[BN * 3], c_f[BN * 2];
	float g[BN * BN];
};

static void bad_make(struct rx_ctx *ctx, struct bad *b)
{
	for (int i = 0; i < BN; i++) {
		b->c_r[3 * i] = (i & 1) * 0.3 + 0.01 * i;
		b->c_r[3 * i + 1] = (i >> 1 & 1) * 0.2;
		b->c_r[3 * i + 2] = (i >> 2 & 1) * 0.25 + 0.02 * i * i;
		b->c_f[2 * i] = 10 * i;
		b->c_f[2 * i + 1] = 7 * i * i;
	}
	rx_tps_dist_table(ctx, BN, b->c_r, BN, b->c_r, b->g);
}

static void expect(struct rx_ctx *ctx, enum rx_status got, enum rx_status want, const char *word,
                   const char *what)
{
	RXT_CHECK(got == want, "%s: %s, want %s (%s)", what, rx_status_str(got),
	          rx_status_str(want), rx_ctx_errmsg(ctx));
	RXT_CHECK(!word || strstr(rx_ctx_errmsg(ctx), word), "%s: message '%s' lacks '%s'", what,
	          rx_ctx_errmsg(ctx), word);
}

static void check_refusals(struct rx_ctx *ctx)
{
	struct rx_tps *t = NULL;
	struct bad b;
	double uv[2 * BN], x[3] = {0.1, 0.1, 0.1};
	float gx[BN];
	struct rx_tps_info info;

	RXT_CHECK(rx_tps_create(ctx, RX_IMPL_VULKAN, &t) == RX_ERR_INVALID_ARG, "vulkan tps");
	RXT_OK(ctx, rx_tps_create(ctx, RX_IMPL_CPU, &t));
	if (!t)
		return;
	bad_make(ctx, &b);
	for (int j = 0; j < BN; j++)
		gx[j] = b.g[j];
	expect(ctx, rx_tps_eval(t, 1, x, gx, uv), RX_ERR_INVALID_ARG, "not solved", "unsolved");
	RXT_OK(ctx, rx_tps_solve(t, BN, b.c_r, b.c_f, b.g, 0.0, &info));
	RXT_CHECK(info.affine_rank == 3 && info.fit_max_px < 1e-9, "valid small: rank %d fit %g",
	          info.affine_rank, info.fit_max_px);
	RXT_OK(ctx, rx_tps_eval(t, 1, b.c_r, gx, uv));
	RXT_CHECK(hypot(uv[0] - b.c_f[0], uv[1] - b.c_f[1]) < 1e-6, "control point 0 maps home");
	gx[3] = NAN;
	expect(ctx, rx_tps_eval(t, 1, x, gx, uv), RX_ERR_INVALID_ARG, "finite", "NaN Γ in eval");
	gx[3] = -1;
	expect(ctx, rx_tps_eval(t, 1, x, gx, uv), RX_ERR_INVALID_ARG, ">= 0", "negative Γ eval");
	gx[3] = b.g[3];
	x[1] = NAN;
	expect(ctx, rx_tps_eval(t, 1, x, gx, uv), RX_ERR_INVALID_ARG, "finite", "NaN X in eval");

	/* n = 5: the check's tail, past its 8-wide blocks. */
	{
		float g5[25], gx5[5];
		RXT_OK(ctx, rx_tps_dist_table(ctx, 5, b.c_r, 5, b.c_r, g5));
		RXT_OK(ctx, rx_tps_solve(t, 5, b.c_r, b.c_f, g5, 0.0, NULL));
		for (int j = 0; j < 5; j++)
			gx5[j] = g5[5 + j];
		RXT_OK(ctx, rx_tps_eval(t, 1, b.c_r + 3, gx5, uv));
		RXT_CHECK(hypot(uv[0] - b.c_f[2], uv[1] - b.c_f[3]) < 1e-6,
		          "n 5: point 1 maps home");
		gx5[4] = NAN;
		expect(ctx, rx_tps_eval(t, 1, b.c_r + 3, gx5, uv), RX_ERR_INVALID_ARG, "Γ(0, 4)",
		       "NaN Γ in the tail");
		gx5[4] = -0.0f;
		RXT_OK(ctx, rx_tps_eval(t, 1, b.c_r + 3, gx5, uv));
	}
	expect(ctx, rx_tps_solve(t, 3, b.c_r, b.c_f, b.g, 0.0, NULL), RX_ERR_INVALID_ARG,
	       "at least 4", "n = 3");
	expect(ctx, rx_tps_eval(t, 1, b.c_r, gx, uv), RX_ERR_INVALID_ARG, "not solved",
	       "eval after a failed solve");
	expect(ctx, rx_tps_solve(t, BN, NULL, b.c_f, b.g, 0.0, NULL), RX_ERR_INVALID_ARG, "NULL",
	       "NULL C_R");
	expect(ctx, rx_tps_solve(t, BN, b.c_r, b.c_f, b.g, NAN, NULL), RX_ERR_INVALID_ARG, "lambda",
	       "NaN lambda");
	b.c_r[7] = NAN;
	expect(ctx, rx_tps_solve(t, BN, b.c_r, b.c_f, b.g, 0.0, NULL), RX_ERR_INVALID_ARG,
	       "position", "NaN C_R");
	bad_make(ctx, &b);
	b.c_f[3] = INFINITY;
	expect(ctx, rx_tps_solve(t, BN, b.c_r, b.c_f, b.g, 0.0, NULL), RX_ERR_INVALID_ARG,
	       "garment pixel", "inf C_F");
	bad_make(ctx, &b);
	b.g[1 * BN + 5] = NAN;
	expect(ctx, rx_tps_solve(t, BN, b.c_r, b.c_f, b.g, 0.0, NULL), RX_ERR_INVALID_ARG, "Γ(",
	       "NaN Γ");
	bad_make(ctx, &b);
	b.g[1 * BN + 5] *= 1.2f;
	expect(ctx, rx_tps_solve(t, BN, b.c_r, b.c_f, b.g, 0.0, NULL), RX_ERR_INVALID_ARG,
	       "symmetric", "asymmetric Γ");
	bad_make(ctx, &b);
	b.g[1 * BN + 5] *= 1.005f; /* fast-marching-like: accepted */
	RXT_OK(ctx, rx_tps_solve(t, BN, b.c_r, b.c_f, b.g, 0.0, NULL));
	bad_make(ctx, &b);
	b.g[2 * BN + 2] = 0.1f;
	expect(ctx, rx_tps_solve(t, BN, b.c_r, b.c_f, b.g, 0.0, NULL), RX_ERR_INVALID_ARG,
	       "diagonal", "nonzero diagonal");

	/* Duplicate control points: exactly, and one part in 10⁹ apart. */
	bad_make(ctx, &b);
	for (int c = 0; c < 3; c++)
		b.c_r[3 * 6 + c] = b.c_r[3 * 2 + c];
	rx_tps_dist_table(ctx, BN, b.c_r, BN, b.c_r, b.g);
	expect(ctx, rx_tps_solve(t, BN, b.c_r, b.c_f, b.g, 0.0, NULL), RX_ERR_SINGULAR,
	       "distance 0", "duplicate points");
	b.c_r[3 * 6] += 3e-9;
	rx_tps_dist_table(ctx, BN, b.c_r, BN, b.c_r, b.g);
	expect(ctx, rx_tps_solve(t, BN, b.c_r, b.c_f, b.g, 0.0, NULL), RX_ERR_SINGULAR, NULL,
	       "nearly duplicate points");
	fprintf(stderr, "nearly duplicate: %s\n", rx_ctx_errmsg(ctx));

	/* Collinear: the affine part is undetermined. */
	for (int i = 0; i < BN; i++)
		for (int c = 0; c < 3; c++)
			b.c_r[3 * i + c] = (c + 1) * 0.1 * i * (1 + 0.1 * i);
	rx_tps_dist_table(ctx, BN, b.c_r, BN, b.c_r, b.g);
	expect(ctx, rx_tps_solve(t, BN, b.c_r, b.c_f, b.g, 0.0, NULL), RX_ERR_SINGULAR, "collinear",
	       "collinear points");
	for (int i = 0; i < BN * 3; i++)
		b.c_r[i] = 0.5;
	memset(b.g, 0, sizeof(b.g));
	expect(ctx, rx_tps_solve(t, BN, b.c_r, b.c_f, b.g, 0.0, NULL), RX_ERR_SINGULAR, "coincide",
	       "all points equal");

	rx_tps_destroy(t);
}

/* The straight tables are the plain formula to the bit, at block edges
 * (the table transposes 64 points at a time) and with a zero distance. */
static void check_dist_table(struct rx_ctx *ctx)
{
	static const size_t nb[] = {1, 3, 63, 64, 65, 130};
	double a[3 * 37], b[3 * 130];
	float out[37 * 130];
	long diff = 0;

	for (int i = 0; i < 3 * 130; i++)
		b[i] = sin(1.7 * i) * (i % 3 == 2 ? 0.3 : 1.1) + (i % 3 == 2 ? 1.4 : 0.0);
	for (int i = 0; i < 3 * 37; i++)
		a[i] = cos(0.9 * i) * 0.8 + (i % 3 == 2 ? 1.2 : 0.0);
	memcpy(a + 3 * 5, b + 3 * 2, 3 * sizeof(double)); /* a_5 = b_2: distance 0 */
	for (size_t c = 0; c < sizeof(nb) / sizeof(nb[0]); c++) {
		RXT_OK(ctx, rx_tps_dist_table(ctx, 37, a, nb[c], b, out));
		for (size_t i = 0; i < 37; i++)
			for (size_t j = 0; j < nb[c]; j++) {
				double dx = a[3 * i] - b[3 * j], dy = a[3 * i + 1] - b[3 * j + 1],
				       dz = a[3 * i + 2] - b[3 * j + 2];
				float want = (float)sqrt(dx * dx + dy * dy + dz * dz);
				diff += memcmp(&want, &out[i * nb[c] + j], sizeof(float)) != 0;
			}
	}
	RXT_CHECK(diff == 0, "distance tables: %ld entries differ from the formula", diff);
	RXT_CHECK(out[5 * 130 + 2] == 0.0f, "a point's distance to itself is 0");
	RXT_CHECK(rx_tps_dist_table(ctx, 1, NULL, 1, b, out) == RX_ERR_INVALID_ARG,
	          "NULL points refused");
}

/* One garment's half of a split solve on a thread of its own. */
struct garment_job {
	const struct rx_tps_system *sys;
	const struct cyl *c;
	const double *c_f;
	double *uv;
	enum rx_status st;
};

static void *garment_run(void *arg)
{
	struct garment_job *j = arg;
	struct rx_ctx *ctx = NULL;
	struct rx_tps *t = NULL;

	j->st = rx_ctx_create(&ctx);
	if (j->st == RX_OK)
		j->st = rx_tps_create(ctx, RX_IMPL_CPU, &t);
	if (j->st == RX_OK)
		j->st = rx_tps_solve_system(t, j->sys, j->c_f, NULL);
	if (j->st == RX_OK)
		j->st = rx_tps_eval(t, (size_t)j->c->n_x, j->c->x, j->c->geo_xn, j->uv);
	rx_tps_destroy(t);
	rx_ctx_destroy(ctx);
	return NULL;
}

/* The solve in two halves is the one-call solve to the bit (an indefinite
 * geodesic kernel, so λ is chosen from the eigenvalues too); one system
 * serves two garments at once on two threads, and holds copies of its
 * inputs; each half refuses what it checks. */
static void check_system(struct rx_ctx *ctx)
{
	struct cyl c = {
	        .r = 0.11, .theta_max = 5.0, .height = 0.4, .px_per_m = 1000, .u0 = 40, .v0 = 30};
	struct rx_tps *t = NULL;
	struct rx_tps_system *sys = NULL, *bad = NULL;
	struct rx_tps_info one, two;
	struct garment_job jobs[2];
	pthread_t tid[2];
	int started[2];
	double *uv[4] = {NULL}, *c_f2 = NULL, *c_r = NULL;
	int made = cyl_make(&c, 120, 30, 30) == 0;

	RXT_CHECK(made, "fixture");
	for (int k = 0; k < 4; k++)
		uv[k] = calloc((size_t)c.n_x * 2, sizeof(double));
	c_f2 = calloc((size_t)c.n * 2, sizeof(double));
	c_r = calloc((size_t)c.n * 3, sizeof(double));
	RXT_OK(ctx, rx_tps_create(ctx, RX_IMPL_CPU, &t));
	if (!made || !uv[0] || !uv[1] || !uv[2] || !uv[3] || !c_f2 || !c_r || !t)
		goto done;
	for (int i = 0; i < 2 * c.n; i++)
		c_f2[i] = c.c_f[i] + 7.0 * sin(0.3 * i);
	memcpy(c_r, c.c_r, (size_t)c.n * 3 * sizeof(double));
	/* the one-call solves: both garments */
	RXT_OK(ctx, rx_tps_solve(t, c.n, c_r, c.c_f, c.geo_nn, 2.0, &one));
	RXT_OK(ctx, rx_tps_eval(t, (size_t)c.n_x, c.x, c.geo_xn, uv[0]));
	RXT_OK(ctx, rx_tps_solve(t, c.n, c_r, c_f2, c.geo_nn, 2.0, NULL));
	RXT_OK(ctx, rx_tps_eval(t, (size_t)c.n_x, c.x, c.geo_xn, uv[1]));
	RXT_OK(ctx, rx_tps_system_create(ctx, c.n, c_r, c.geo_nn, 2.0, &sys));
	if (!sys)
		goto done;
	RXT_CHECK(rx_tps_system_points(sys) == c.n && rx_tps_system_points(NULL) == 0, "points");
	for (int i = 0; i < 3 * c.n; i++)
		c_r[i] = NAN; /* the system holds its own copy */
	RXT_OK(ctx, rx_tps_solve_system(t, sys, c.c_f, &two));
	RXT_OK(ctx, rx_tps_eval(t, (size_t)c.n_x, c.x, c.geo_xn, uv[2]));
	RXT_CHECK(!memcmp(uv[0], uv[2], (size_t)c.n_x * 2 * sizeof(double)),
	          "split solve: the same mapping to the bit");
	RXT_CHECK(one.lambda_abs == two.lambda_abs && one.eig_min == two.eig_min &&
	                  one.rcond == two.rcond && one.fit_max_px == two.fit_max_px &&
	                  one.affine_rank == two.affine_rank && one.n == two.n,
	          "split solve: the same report (lambda %g/%g, rcond %g/%g, fit %g/%g)",
	          one.lambda_abs, two.lambda_abs, one.rcond, two.rcond, one.fit_max_px,
	          two.fit_max_px);
	RXT_CHECK(one.eig_min < 0, "the kernel is indefinite here (eig_min %g)", one.eig_min);
	/* two garments at once on the one system */
	for (int k = 0; k < 2; k++) {
		jobs[k] =
		        (struct garment_job){sys, &c, k ? c_f2 : c.c_f, uv[2 + k], RX_ERR_INTERNAL};
		memset(uv[2 + k], 0, (size_t)c.n_x * 2 * sizeof(double));
		started[k] = pthread_create(&tid[k], NULL, garment_run, &jobs[k]) == 0;
		if (!started[k])
			garment_run(&jobs[k]);
	}
	for (int k = 0; k < 2; k++) {
		if (started[k])
			pthread_join(tid[k], NULL);
		RXT_CHECK(jobs[k].st == RX_OK, "garment %d on its thread: %s", k,
		          rx_status_str(jobs[k].st));
		RXT_CHECK(!memcmp(uv[k], uv[2 + k], (size_t)c.n_x * 2 * sizeof(double)),
		          "garment %d on a shared system: the same mapping to the bit", k);
	}
	/* refusals */
	c_f2[5] = NAN;
	expect(ctx, rx_tps_solve_system(t, sys, c_f2, NULL), RX_ERR_INVALID_ARG, "garment pixel",
	       "system: NaN C_F");
	expect(ctx, rx_tps_eval(t, 1, c.x, c.geo_xn, uv[3]), RX_ERR_INVALID_ARG, "not solved",
	       "system: eval after a failed solve");
	expect(ctx, rx_tps_solve_system(t, NULL, c.c_f, NULL), RX_ERR_INVALID_ARG, "NULL",
	       "system: NULL system");
	expect(ctx, rx_tps_solve_system(t, sys, NULL, NULL), RX_ERR_INVALID_ARG, "NULL",
	       "system: NULL C_F");
	expect(ctx, rx_tps_system_create(ctx, 3, c.c_r, c.geo_nn, 2.0, &bad), RX_ERR_INVALID_ARG,
	       "at least 4", "system: n = 3");
	RXT_CHECK(bad == NULL, "no system on error");
	expect(ctx, rx_tps_system_create(ctx, c.n, c_r, c.geo_nn, 2.0, &bad), RX_ERR_INVALID_ARG,
	       "position", "system: NaN C_R");
	expect(ctx, rx_tps_system_create(ctx, c.n, c.c_r, c.geo_nn, NAN, &bad), RX_ERR_INVALID_ARG,
	       "lambda", "system: NaN lambda");
	expect(ctx, rx_tps_system_create(ctx, c.n, c.c_r, NULL, 2.0, &bad), RX_ERR_INVALID_ARG,
	       "NULL", "system: NULL Γ");
	for (int i = 0; i < c.n; i++)
		for (int k = 0; k < 3; k++)
			c_r[3 * i + k] = (k + 1) * 0.01 * i;
	{
		float *g = calloc((size_t)c.n * c.n, sizeof(float));
		if (g && rx_tps_dist_table(ctx, (size_t)c.n, c_r, (size_t)c.n, c_r, g) == RX_OK)
			expect(ctx, rx_tps_system_create(ctx, c.n, c_r, g, 2.0, &bad),
			       RX_ERR_SINGULAR, "collinear", "system: collinear points");
		free(g);
	}
	RXT_CHECK(bad == NULL, "still no system");
done:
	rx_tps_system_destroy(sys);
	rx_tps_destroy(t);
	for (int k = 0; k < 4; k++)
		free(uv[k]);
	free(c_f2);
	free(c_r);
	cyl_free(&c);
}

int main(void)
{
	struct rx_ctx *ctx = NULL;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	check_plane(ctx);
	check_curved_affine(ctx);
	check_cylinder(ctx);
	check_refusals(ctx);
	check_system(ctx);
	check_dist_table(ctx);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
