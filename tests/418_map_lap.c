/* The refinement's fine-level solves (host/pipeline/map_lap.c): on a
 * synthetic scene's depth mesh, the two-grid conjugate gradients against
 * the same matrix factored by CHOLMOD, the same result on one thread and
 * on two, a warm start that is already the solution left as it is, an odd
 * column count and a direct solve on the unfactored matrix refused. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pipeline/map_impl.h"
#include "rxtest.h"
#include "synth/synth.h"

/* Relative distance of x to y over n values. */
static double rel(const double *x, const double *y, size_t n)
{
	double d = 0, s = 0;

	for (size_t i = 0; i < n; i++) {
		d += (x[i] - y[i]) * (x[i] - y[i]);
		s += y[i] * y[i];
	}
	return sqrt(d / (s > 0 ? s : 1));
}

static int check_scene(struct rx_ctx *ctx, enum rx_garment_type type, int seed)
{
	struct rx_synth_params p;
	struct rx_synth_out so;
	struct rx_map_opts o;
	struct rx_map_scene *ms = NULL;
	struct rx_map_lap *direct = NULL;
	const struct rx_map_iso *iso;
	const struct rx_map_iso_level *f;
	double *b = NULL, *xd = NULL, *x1 = NULL, *x2 = NULL, err;
	size_t n;
	uint64_t s = 0x2545f4914f6cdd1dull + (uint64_t)seed;

	rx_synth_defaults(&p, type, (uint64_t)seed);
	RXT_OK(ctx, rx_synth_generate(ctx, &p, &so));
	rx_map_defaults(&o);
	o.isometric = 1;
	RXT_OK(ctx, rx_map_scene_create(ctx, &so.scene, &o, &ms));
	RXT_REQUIRE(ms && ms->iso && ms->iso->co, "seed %d: a scene with a coarse level", seed);
	iso = ms->iso;
	f = &iso->fine;
	n = f->nv;
	RXT_OK(ctx, rx_map_lap_create(ctx, n, f->tri, f->keep, f->nt, f->w, 1, &direct));
	b = malloc(4 * n * sizeof(*b));
	xd = malloc(4 * n * sizeof(*xd));
	x1 = calloc(4 * n, sizeof(*x1));
	x2 = calloc(4 * n, sizeof(*x2));
	RXT_REQUIRE(b && xd && x1 && x2 && direct, "buffers");
	/* right-hand sides of the refinement's scales: data pulls (weight
	 * times photo pixels) and sums of sides (metres) */
	for (size_t i = 0; i < 4 * n; i++) {
		s = s * 6364136223846793005ull + 1442695040888963407ull;
		b[i] = ((double)(s >> 11) / 9007199254740992.0 - 0.5) *
		       (i < 2 * n ? f->w[i % n] * 500 : 0.01);
	}
	RXT_OK(ctx, rx_map_lap_solve(ctx, direct, b, 4, xd));
	rx_ctx_set_threads(ctx, 1);
	RXT_OK(ctx, rx_map_lap_solve_2grid(ctx, f->lap, iso->coarse.lap,
	                                   (const uint32_t(*)[3])iso->co->pv,
	                                   (const float(*)[3])iso->co->pw, b, 4, x1));
	rx_ctx_set_threads(ctx, 2);
	RXT_OK(ctx, rx_map_lap_solve_2grid(ctx, f->lap, iso->coarse.lap,
	                                   (const uint32_t(*)[3])iso->co->pv,
	                                   (const float(*)[3])iso->co->pw, b, 4, x2));
	RXT_CHECK(!memcmp(x1, x2, 4 * n * sizeof(*x1)), "seed %d: one thread and two differ", seed);
	/* Measured up to 6.7e-6 (tolerance 1e-5 on the residual; t-shirt and
	 * pants seeds 1-2); the bound 15x over the worst. */
	for (int c = 0; c < 4; c++) {
		err = rel(x1 + c * n, xd + c * n, n);
		fprintf(stderr, "%s seed %d column %d: %zu vertices, relative error %.2g\n",
		        type == RX_GARMENT_PANTS ? "pants" : "tshirt", seed, c, n, err);
		RXT_CHECK(err < 1e-4, "seed %d column %d: two-grid %.3g from the factor's", seed, c,
		          err);
	}
	/* started at the factor's solution: nothing to do, nothing moved */
	memcpy(x1, xd, 4 * n * sizeof(*x1));
	RXT_OK(ctx, rx_map_lap_solve_2grid(ctx, f->lap, iso->coarse.lap,
	                                   (const uint32_t(*)[3])iso->co->pv,
	                                   (const float(*)[3])iso->co->pw, b, 4, x1));
	RXT_CHECK(rel(x1, xd, 4 * n) < 1e-6, "seed %d: a converged start moved", seed);
	RXT_CHECK(rx_map_lap_solve_2grid(
	                  ctx, f->lap, iso->coarse.lap, (const uint32_t(*)[3])iso->co->pv,
	                  (const float(*)[3])iso->co->pw, b, 3, x1) == RX_ERR_INVALID_ARG,
	          "three columns refused");
	RXT_CHECK(rx_map_lap_solve(ctx, f->lap, b, 4, x2) == RX_ERR_INVALID_ARG,
	          "a direct solve on the unfactored fine matrix refused");
	rx_map_lap_destroy(direct);
	free(b);
	free(xd);
	free(x1);
	free(x2);
	rx_map_scene_destroy(ms);
	rx_synth_free(&so);
	return 0;
}

int main(void)
{
	struct rx_ctx *ctx = NULL;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	for (int seed = 1; seed <= 2; seed++) {
		if (check_scene(ctx, RX_GARMENT_TSHIRT, seed) ||
		    check_scene(ctx, RX_GARMENT_PANTS, seed))
			break; /* a RXT_REQUIRE failed */
	}
	rx_ctx_destroy(ctx);
	return rxt_done();
}
