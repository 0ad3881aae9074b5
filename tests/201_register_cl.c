/* Registration on OpenCL against the CPU reference: a whole default run
 * (the same warp within rounding drift), then cost and gradient after a
 * smaller second prepare that reuses the device's buffers (relative 1e-9,
 * the sums are in double). Cost and gradient on the full sets at every
 * implementation: test 013, op "gmm-cost-grad". */
#include <string.h>

#include "bench/reg_shapes.h"
#include "register/register.h"
#include "rxtest.h"

#define NM 400
#define NT 397

static double model[NM][2], target[NT][2];

/* Largest relative difference of a against the reference b, scaled by b's
 * largest magnitude (gradient entries near 0 are not compared alone). */
static double rel_diff(const double *a, const double *b, size_t n)
{
	double d = 0, s = 0;

	for (size_t i = 0; i < n; i++) {
		d = fmax(d, fabs(a[i] - b[i]));
		s = fmax(s, fabs(b[i]));
	}
	return isfinite(d) && s > 0 ? d / s : INFINITY;
}

static void compare_costs(struct rx_ctx *ctx, struct rx_register *cpu, struct rx_register *dev,
                          size_t m, size_t n, enum rx_register_norm norm)
{
	const size_t np = 2 * m;
	double *p = calloc(np, sizeof(*p)), *gc = calloc(np, sizeof(*gc)),
	       *gd = calloc(np, sizeof(*gd));
	const double sigmas[] = {0.2, 0.1, 0.02};

	RXT_CHECK(p && gc && gd, "memory");
	if (!p || !gc || !gd)
		goto done;
	RXT_OK(ctx, rx_register_prepare(cpu, (const double(*)[2])model, m,
	                                (const double(*)[2])target, n, norm));
	RXT_OK(ctx, rx_register_prepare(dev, (const double(*)[2])model, m,
	                                (const double(*)[2])target, n, norm));
	for (size_t s = 0; s < sizeof(sigmas) / sizeof(sigmas[0]); s++)
		for (int trial = 0; trial < 2; trial++) {
			const struct rx_register_level lv = {sigmas[s], 0.01, 1};
			double fc = 0, fd = 0, ef, eg;
			rx_register_identity(cpu, p);
			for (size_t i = 0; trial && i < np; i++)
				p[i] += 0.01 * sin(0.9 * (double)i);
			RXT_OK(ctx, rx_register_cost(cpu, p, &lv, &fc, gc));
			RXT_OK(ctx, rx_register_cost(dev, p, &lv, &fd, gd));
			ef = fabs(fd - fc) / fabs(fc);
			eg = rel_diff(gd, gc, np);
			fprintf(stderr,
			        "%s %zu+%zu sigma %.2f trial %d: cost %.12g vs %.12g, rel %.2g, "
			        "grad rel "
			        "%.2g\n",
			        rx_register_name(dev), m, n, sigmas[s], trial, fd, fc, ef, eg);
			RXT_CHECK(ef <= 1e-9, "cost: relative %g", ef);
			RXT_CHECK(eg <= 1e-9, "gradient: relative %g", eg);
		}
done:
	free(p);
	free(gc);
	free(gd);
}

static void compare_runs(struct rx_ctx *ctx, struct rx_register *cpu, struct rx_register *dev)
{
	static double a[NM][2], b[NM][2];
	struct rx_register_stats sc, sd;
	double worst = 0, t0, t1, t2;

	t0 = rx_now_ms();
	RXT_OK(ctx, rx_register_run(cpu, (const double(*)[2])model, NM, (const double(*)[2])target,
	                            NT, NULL, &sc));
	t1 = rx_now_ms();
	RXT_OK(ctx, rx_register_run(dev, (const double(*)[2])model, NM, (const double(*)[2])target,
	                            NT, NULL, &sd));
	t2 = rx_now_ms();
	RXT_OK(ctx, rx_register_warp(cpu, (const double(*)[2])model, NM, a));
	RXT_OK(ctx, rx_register_warp(dev, (const double(*)[2])model, NM, b));
	for (size_t i = 0; i < NM; i++)
		worst = fmax(worst, hypot(a[i][0] - b[i][0], a[i][1] - b[i][1]));
	fprintf(stderr,
	        "whole run: cpu %.0f ms cost %.9g, %s %.0f ms cost %.9g, max point diff %.3g\n",
	        t1 - t0, sc.final_cost, rx_register_name(dev), t2 - t1, sd.final_cost, worst);
	/* L-BFGS amplifies last-bit differences over hundreds of steps; the two
	 * must still land on the same warp, inside half the recovery tolerance. */
	RXT_CHECK(worst <= 5e-4, "cpu and %s warps differ by %g", rx_register_name(dev), worst);
	RXT_CHECK(fabs(sd.final_cost - sc.final_cost) <= 1e-3 * sc.final_cost + 1e-12,
	          "final costs %g vs %g", sd.final_cost, sc.final_cost);
}

int main(void)
{
	struct rx_ctx *ctx = NULL;
	struct rx_register *cpu = NULL, *dev = NULL;
	enum rx_status st;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	shirt_sample(NM, 0.0, model);
	shirt_sample(NT, 0.37, target);
	for (size_t j = 0; j < NT; j++)
		known_warp(target[j], target[j]);
	RXT_OK(ctx, rx_register_create(ctx, RX_IMPL_CPU, &cpu));
	RXT_REQUIRE(cpu != NULL, "cpu");
	st = rx_register_create(ctx, RX_IMPL_OPENCL, &dev);
	if (st == RX_ERR_NO_DEVICE || st == RX_ERR_UNSUPPORTED) {
		fprintf(stderr, "SKIP opencl: %s\n", rx_ctx_errmsg(ctx));
		rx_register_destroy(cpu);
		rx_ctx_destroy(ctx);
		if (rxt_failures)
			return rxt_done();
		RXT_SKIP("no device implementation ran (see SKIP lines above)");
	}
	RXT_CHECK(st == RX_OK, "opencl: create: %s", rx_ctx_errmsg(ctx));
	if (st == RX_OK) {
		RXT_CHECK(!strcmp(rx_register_name(dev), "opencl"), "name");
		compare_runs(ctx, cpu, dev);
		/* The device keeps its buffers: a smaller second prepare reuses them. */
		compare_costs(ctx, cpu, dev, 100, 90, RX_REGISTER_NORM_ISOTROPIC);
	}
	rx_register_destroy(dev);
	rx_register_destroy(cpu);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
