/* The spline alone (rx_map_spline), with the ground-truth partners of the
 * scene's contour points instead of the registration's: what the geodesic
 * and the Euclidean kernels make of the same, correct correspondences on
 * long sleeves (the paper's Figure 3 argument, free of registration
 * errors). The true partner of a contour pixel is truth/uv there (the
 * nearest garment pixel's within 3 px); it lies inside the flat outline
 * wherever the worn garment hides cloth (shoulder tops, sides, the tuck).
 * RX411_SEEDS explores more scenes. */
#include <math.h>
#include <string.h>

#include "eval/eval.h"
#include "rxtest.h"
#include "synth/synth.h"
#include "pipeline/map.h"

static int truth_at(const struct rx_truth *t, double x, double y, double out[2])
{
	double best = INFINITY;

	for (int dy = -3; dy <= 3; dy++)
		for (int dx = -3; dx <= 3; dx++) {
			int X = (int)lround(x) + dx, Y = (int)lround(y) + dy;
			const float *u;
			if (X < 0 || Y < 0 || X >= t->uv.width || Y >= t->uv.height)
				continue;
			u = rx_image_f32(&t->uv, X, Y);
			if (u[2] == 1.0f && hypot(X - x, Y - y) < best) {
				best = hypot(X - x, Y - y);
				out[0] = u[0];
				out[1] = u[1];
			}
		}
	return isfinite(best);
}

int main(void)
{
	struct rx_ctx *ctx = NULL;
	int seeds = getenv("RX411_SEEDS") ? atoi(getenv("RX411_SEEDS")) : 2;
	double lm_sum[2] = {0, 0}, dense_sum[2] = {0, 0};
	int count = 0;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	for (int seed = 1; seed <= seeds; seed++) {
		struct rx_synth_params sp;
		struct rx_synth_out so;
		struct rx_map_opts o;
		struct rx_map_scene *ms = NULL;
		struct rx_map_garment *mg = NULL;
		double(*partners)[2] = NULL;
		const double(*src)[2];
		size_t n = 0, missing = 0;
		double dense[2] = {0, 0};

		rx_synth_defaults(&sp, RX_GARMENT_LONGSLEEVE, (uint64_t)seed);
		RXT_OK(ctx, rx_synth_generate(ctx, &sp, &so));
		rx_map_defaults(&o);
		RXT_OK(ctx, rx_map_scene_create(ctx, &so.scene, &o, &ms));
		RXT_OK(ctx, rx_map_garment_create(ctx, &so.garment, &o, &mg));
		if (!ms || !mg)
			goto next;
		src = rx_map_scene_sources(ms, &n);
		partners = calloc(n, sizeof(*partners));
		RXT_REQUIRE(partners != NULL, "memory");
		for (size_t i = 0; i < n; i++)
			missing += !truth_at(&so.truth, src[i][0], src[i][1], partners[i]);
		RXT_CHECK(missing == 0, "seed %d: %zu contour points without truth", seed, missing);
		for (int m = 0; m < 2; m++) {
			struct rx_map_result r;
			struct rx_eval_landmarks lm;
			size_t nd;
			RXT_OK(ctx, rx_map_spline(ctx, ms, mg, (enum rx_map_method)m, &o,
			                          (const double(*)[2])partners, &r));
			if (!r.uv)
				continue;
			RXT_OK(ctx,
			       rx_eval_landmarks(ctx, &r.mapping, &so.garment, &so.truth, 20, &lm));
			RXT_OK(ctx, rx_eval_dense(ctx, &r.mapping, &so.truth, &dense[m], &nd));
			fprintf(stderr,
			        "longsleeve seed %d %s, true partners: landmarks %zu mean %.2f px, "
			        "dense %.2f px, inside before projection %.4f\n",
			        seed, rx_map_method_name((enum rx_map_method)m), lm.n, lm.mean_px,
			        dense[m], r.inside_raw);
			RXT_CHECK(r.reg.final_cost == 0 && r.n_corr == n, "no registration ran");
			/* Registration partners give 30-40 px (test 410). */
			RXT_CHECK(lm.n >= 10 && lm.mean_px < 10 && dense[m] < 25,
			          "true partners: landmarks %zu mean %.2f, dense %.2f px", lm.n,
			          lm.mean_px, dense[m]);
			RXT_CHECK(r.inside_raw > 0.90, "inside before projection %.4f",
			          r.inside_raw);
			lm_sum[m] += lm.mean_px;
			dense_sum[m] += dense[m];
			rx_map_result_free(&r);
		}
		/* Measured (λ_rel 2, seeds 1-3): 17.1 / 21.9, 17.7 / 19.5, 15.0 / 18.6. */
		RXT_CHECK(dense[0] < dense[1], "seed %d: geodesic dense %.2f px vs euclidean %.2f",
		          seed, dense[0], dense[1]);
		count++;
	next:
		free(partners);
		rx_map_scene_destroy(ms);
		rx_map_garment_destroy(mg);
		rx_synth_free(&so);
	}
	if (count) {
		fprintf(stderr,
		        "longsleeve, true partners, %d scenes: landmark mean geodesic %.2f, "
		        "euclidean %.2f px; dense %.2f / %.2f px\n",
		        count, lm_sum[0] / count, lm_sum[1] / count, dense_sum[0] / count,
		        dense_sum[1] / count);
		RXT_CHECK(lm_sum[0] < lm_sum[1], "geodesic ahead on landmarks: %.2f vs %.2f",
		          lm_sum[0] / count, lm_sum[1] / count);
	}
	rx_ctx_destroy(ctx);
	return rxt_done();
}
