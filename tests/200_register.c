/* Registration on the CPU reference: the analytic gradient against finite
 * differences, the warp evaluation against the basis, recovery of a known
 * smooth warp, and degenerate inputs. */
#include <string.h>

#include "bench/reg_shapes.h"
#include "register/register.h"
#include "rxtest.h"

/* For void helpers: count the failure and return. */
#define RXT_REQUIRE_VOID(cond)                                                                     \
	do {                                                                                       \
		RXT_CHECK(cond, "required");                                                       \
		if (!(cond))                                                                       \
			return;                                                                    \
	} while (0)

#define NM 400
#define NT 397

static double model[NM][2], target[NT][2];

/* Central differences on a parameter vector away from the identity, with
 * lambda > 0 so the bending gradient is checked too. */
static void check_gradient(struct rx_ctx *ctx, struct rx_register *r, double sigma)
{
	const struct rx_register_level lv = {sigma, 0.05, 1};
	size_t np;
	double *p, *g, f, fp, fm, worst = 0, gmax = 0;

	RXT_OK(ctx, rx_register_prepare(r, (const double(*)[2])model, 60,
	                                (const double(*)[2])target, 50, RX_REGISTER_NORM_PER_AXIS));
	np = rx_register_n_params(r);
	RXT_REQUIRE_VOID(np == 120);
	p = calloc(np, sizeof(*p));
	g = calloc(np, sizeof(*g));
	RXT_REQUIRE_VOID(p && g);
	rx_register_identity(r, p);
	for (size_t i = 0; i < np; i++)
		p[i] += 0.02 * sin(1.7 * (double)i + 0.3) * (i < 6 ? 1.0 : 0.5);
	RXT_OK(ctx, rx_register_cost(r, p, &lv, &f, g));
	for (size_t i = 0; i < np; i++) {
		const double h = 1e-6, keep = p[i];
		p[i] = keep + h;
		RXT_OK(ctx, rx_register_cost(r, p, &lv, &fp, NULL));
		p[i] = keep - h;
		RXT_OK(ctx, rx_register_cost(r, p, &lv, &fm, NULL));
		p[i] = keep;
		worst = fmax(worst, fabs((fp - fm) / (2 * h) - g[i]));
		gmax = fmax(gmax, fabs(g[i]));
	}
	fprintf(stderr, "gradient sigma %.2f: f %.6g, max |g| %.3g, max |g - fd| %.3g\n", sigma, f,
	        gmax, worst);
	RXT_CHECK(gmax > 1e-4, "the gradient is not trivially 0: %g", gmax);
	RXT_CHECK(worst <= 1e-6 * gmax, "gradient vs central differences: %g of %g", worst, gmax);
	free(p);
	free(g);
}

/* stop_delta: the default (cost-flat test) and 0 (only the caps: level 2
 * then uses all its 500 evaluations); both must recover the warp. */
static void check_recovery(struct rx_ctx *ctx, struct rx_register *r, enum rx_register_norm norm,
                           double stop_delta)
{
	struct rx_register_opts o;
	struct rx_register_stats s;
	static double got[NM][2];
	double mean = 0, worst = 0, t0 = rx_now_ms(), t1;

	rx_register_defaults(&o);
	o.norm = norm;
	o.stop_delta = stop_delta;
	RXT_OK(ctx, rx_register_run(r, (const double(*)[2])model, NM, (const double(*)[2])target,
	                            NT, &o, &s));
	t1 = rx_now_ms();
	RXT_OK(ctx, rx_register_warp(r, (const double(*)[2])model, NM, got));
	for (size_t i = 0; i < NM; i++) {
		double want[2];
		known_warp(model[i], want);
		double e = hypot(got[i][0] - want[0], got[i][1] - want[1]);
		mean += e / NM;
		worst = fmax(worst, e);
	}
	for (int l = 0; l < s.n_levels; l++)
		fprintf(stderr, "level %d: %d evals, lbfgs %d, cost %.6g\n", l, s.evals[l],
		        s.lbfgs_code[l], s.cost[l]);
	fprintf(stderr, "known warp (%s, stop_delta %g): mean err %.5f, max err %.5f, %.0f ms\n",
	        norm == RX_REGISTER_NORM_PER_AXIS ? "per-axis" : "isotropic", stop_delta, mean,
	        worst, t1 - t0);
	RXT_CHECK(s.n_levels == 2 && s.evals[1] > 0, "both levels ran");
	RXT_CHECK(stop_delta > 0 || s.evals[1] >= 500,
	          "without stop_delta level 2 uses its cap: %d", s.evals[1]);
	RXT_CHECK(mean <= 0.001, "mean error %.5f (<= 0.001)", mean);
	RXT_CHECK(worst <= 0.005, "max error %.5f (<= 0.005)", worst);
}

/* A translated copy of the model (same sampling) must register to exactly
 * that translation: the identity start is already the optimum, and warp
 * must undo both normalisations. */
static void check_translation(struct rx_ctx *ctx, struct rx_register *r)
{
	struct rx_register_opts o;
	double(*pts)[2] = calloc(NM, sizeof(*pts));
	double worst = 0;

	RXT_REQUIRE_VOID(pts);
	rx_register_defaults(&o);
	for (size_t i = 0; i < NM; i++) {
		pts[i][0] = model[i][0] + 3.0;
		pts[i][1] = model[i][1] - 2.0;
	}
	RXT_OK(ctx, rx_register_run(r, (const double(*)[2])model, NM, (const double(*)[2])pts, NM,
	                            &o, NULL));
	RXT_OK(ctx, rx_register_warp(r, (const double(*)[2])model, NM, pts));
	for (size_t i = 0; i < NM; i++)
		worst = fmax(worst,
		             hypot(pts[i][0] - model[i][0] - 3.0, pts[i][1] - model[i][1] + 2.0));
	fprintf(stderr, "translated copy: max err %.3g\n", worst);
	RXT_CHECK(worst < 1e-6, "a translated copy registers to the translation: %g", worst);
	free(pts);
}

static void check_bad(struct rx_ctx *ctx, struct rx_register *r)
{
	static double few[7][2], same[20][2], line[20][2], nan_pts[NM][2];
	struct rx_register_opts o;
	double out[1][2];
	enum rx_status st;

	for (int i = 0; i < 7; i++)
		few[i][0] = i, few[i][1] = i * i;
	st = rx_register_run(r, (const double(*)[2])few, 7, (const double(*)[2])target, NT, NULL,
	                     NULL);
	RXT_CHECK(st == RX_ERR_INVALID_ARG && strstr(rx_ctx_errmsg(ctx), "at least 8"),
	          "7 points: %s", rx_ctx_errmsg(ctx));
	for (int i = 0; i < 20; i++)
		same[i][0] = 5, same[i][1] = 7;
	st = rx_register_run(r, (const double(*)[2])model, NM, (const double(*)[2])same, 20, NULL,
	                     NULL);
	RXT_CHECK(st == RX_ERR_INVALID_ARG &&
	                  strstr(rx_ctx_errmsg(ctx), "target: all points are equal"),
	          "equal points: %s", rx_ctx_errmsg(ctx));
	memcpy(nan_pts, model, sizeof(nan_pts));
	nan_pts[123][1] = NAN;
	st = rx_register_run(r, (const double(*)[2])nan_pts, NM, (const double(*)[2])target, NT,
	                     NULL, NULL);
	RXT_CHECK(st == RX_ERR_INVALID_ARG && strstr(rx_ctx_errmsg(ctx), "point 123 is not finite"),
	          "NaN: %s", rx_ctx_errmsg(ctx));
	nan_pts[123][1] = INFINITY;
	st = rx_register_run(r, (const double(*)[2])nan_pts, NM, (const double(*)[2])target, NT,
	                     NULL, NULL);
	RXT_CHECK(st == RX_ERR_INVALID_ARG, "inf: %s", rx_ctx_errmsg(ctx));
	for (int i = 0; i < 20; i++)
		line[i][0] = i, line[i][1] = 2 * i + 1;
	rx_register_defaults(&o);
	o.norm = RX_REGISTER_NORM_ISOTROPIC;
	st = rx_register_run(r, (const double(*)[2])line, 20, (const double(*)[2])target, NT, &o,
	                     NULL);
	RXT_CHECK(st == RX_ERR_SINGULAR && strstr(rx_ctx_errmsg(ctx), "one line"), "collinear: %s",
	          rx_ctx_errmsg(ctx));
	for (int i = 0; i < 20; i++)
		line[i][0] = i, line[i][1] = 4;
	st = rx_register_run(r, (const double(*)[2])line, 20, (const double(*)[2])target, NT, NULL,
	                     NULL);
	RXT_CHECK(st == RX_ERR_INVALID_ARG && strstr(rx_ctx_errmsg(ctx), "span no area"),
	          "horizontal line: %s", rx_ctx_errmsg(ctx));
	st = rx_register_run(r, NULL, NM, (const double(*)[2])target, NT, NULL, NULL);
	RXT_CHECK(st == RX_ERR_INVALID_ARG, "NULL model");
	RXT_CHECK(rx_register_warp(r, (const double(*)[2])model, 1, out) == RX_ERR_INVALID_ARG,
	          "no warp after a failed run: %s", rx_ctx_errmsg(ctx));
	rx_register_defaults(&o);
	o.level[1].sigma = 0;
	st = rx_register_run(r, (const double(*)[2])model, NM, (const double(*)[2])target, NT, &o,
	                     NULL);
	RXT_CHECK(st == RX_ERR_INVALID_ARG && strstr(rx_ctx_errmsg(ctx), "level 1: sigma"),
	          "sigma 0: %s", rx_ctx_errmsg(ctx));
	rx_register_defaults(&o);
	o.level[0].lambda = -1;
	RXT_CHECK(rx_register_run(r, (const double(*)[2])model, NM, (const double(*)[2])target, NT,
	                          &o, NULL) == RX_ERR_INVALID_ARG,
	          "lambda < 0");
	rx_register_defaults(&o);
	o.n_levels = 0;
	RXT_CHECK(rx_register_run(r, (const double(*)[2])model, NM, (const double(*)[2])target, NT,
	                          &o, NULL) == RX_ERR_INVALID_ARG,
	          "0 levels");
	rx_register_defaults(&o);
	o.stop_delta = -1;
	st = rx_register_run(r, (const double(*)[2])model, NM, (const double(*)[2])target, NT, &o,
	                     NULL);
	RXT_CHECK(st == RX_ERR_INVALID_ARG && strstr(rx_ctx_errmsg(ctx), "stop_delta"),
	          "stop_delta -1: %s", rx_ctx_errmsg(ctx));
	rx_register_defaults(&o);
	o.level[0].max_evals = 0;
	RXT_CHECK(rx_register_run(r, (const double(*)[2])model, NM, (const double(*)[2])target, NT,
	                          &o, NULL) == RX_ERR_INVALID_ARG,
	          "0 evaluations");
}

int main(void)
{
	struct rx_ctx *ctx = NULL;
	struct rx_register *r = NULL, *bad = NULL;
	double out[1][2];

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	/* The model and the warped target sample the outline at different arc
	 * lengths and in different numbers. */
	shirt_sample(NM, 0.0, model);
	shirt_sample(NT, 0.37, target);
	for (size_t j = 0; j < NT; j++)
		known_warp(target[j], target[j]);
	RXT_CHECK(rx_register_create(ctx, RX_IMPL_VULKAN, &bad) == RX_ERR_INVALID_ARG,
	          "no vulkan implementation");
	RXT_OK(ctx, rx_register_create(ctx, RX_IMPL_CPU, &r));
	RXT_REQUIRE(r != NULL, "cpu");
	RXT_CHECK(!strcmp(rx_register_name(r), "cpu"), "name");
	RXT_CHECK(rx_register_warp(r, (const double(*)[2])model, 1, out) == RX_ERR_INVALID_ARG,
	          "warp before a run");
	check_gradient(ctx, r, 0.2);
	check_gradient(ctx, r, 0.05);
	check_bad(ctx, r);
	check_translation(ctx, r);
	{
		struct rx_register_opts d;
		rx_register_defaults(&d);
		check_recovery(ctx, r, RX_REGISTER_NORM_PER_AXIS, d.stop_delta);
		check_recovery(ctx, r, RX_REGISTER_NORM_ISOTROPIC, d.stop_delta);
	}
	check_recovery(ctx, r, RX_REGISTER_NORM_PER_AXIS, 0);
	rx_register_destroy(r);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
