/* The mapping pipeline on synthetic scenes: segmentation, registration,
 * mesh, geodesic fields and the spline end to end; landmark and dense errors
 * against the ground truth for the geodesic and the Euclidean spline.
 *
 * Issue 6's targets: >= 99 % of garment pixels map inside the flat garment
 * (after the pipeline's explicit projection step; the spline alone is held
 * to 93 %, docs/tps.md says why), and the geodesic spline has the lower mean
 * landmark error on the long-sleeve set. RX410_SEEDS (3), RX410_LAMBDA,
 * RX410_GIVEN=0 (GrabCut instead of the scene's mask) explore outside CI. */
#include <math.h>
#include <string.h>

#include "eval/eval.h"
#include "rxtest.h"
#include "synth/synth.h"
#include "pipeline/map.h"

int main(void)
{
	static const enum rx_garment_type types[] = {RX_GARMENT_TSHIRT, RX_GARMENT_LONGSLEEVE};
	struct rx_ctx *ctx = NULL;
	int seeds = getenv("RX410_SEEDS") ? atoi(getenv("RX410_SEEDS")) : 3;
	int given = getenv("RX410_GIVEN") ? atoi(getenv("RX410_GIVEN")) : 1;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	for (size_t t = 0; t < 2; t++) {
		double lm_sum[2] = {0, 0}, dense_sum[2] = {0, 0};
		int count = 0;
		for (int seed = 1; seed <= seeds; seed++) {
			struct rx_synth_params sp;
			struct rx_synth_out so;
			struct rx_map_opts o;
			struct rx_map_scene *ms = NULL;
			struct rx_map_garment *mg = NULL;
			rx_synth_defaults(&sp, types[t], (uint64_t)seed);
			RXT_OK(ctx, rx_synth_generate(ctx, &sp, &so));
			size_t truth_px = 0;
			for (size_t k = 0; k < (size_t)so.truth.uv.width * so.truth.uv.height; k++)
				truth_px += ((const float *)so.truth.uv.data)[3 * k + 2] == 1.0f;
			rx_map_defaults(&o);
			o.use_given_mask = given;
			if (getenv("RX410_LAMBDA"))
				o.lambda_rel = atof(getenv("RX410_LAMBDA"));
			RXT_OK(ctx, rx_map_scene_create(ctx, &so.scene, &o, &ms));
			RXT_OK(ctx, rx_map_garment_create(ctx, &so.garment, &o, &mg));
			if (!ms || !mg) {
				rx_synth_free(&so);
				continue;
			}
			for (int m = 0; m < 2; m++) {
				struct rx_map_result r;
				struct rx_eval_landmarks lm;
				double dense, inside;
				size_t nd;
				RXT_OK(ctx,
				       rx_map_pair(ctx, ms, mg, (enum rx_map_method)m, &o, &r));
				if (!r.uv)
					continue;
				RXT_OK(ctx, rx_eval_landmarks(ctx, &r.mapping, &so.garment,
				                              &so.truth, 20, &lm));
				RXT_OK(ctx, rx_eval_dense(ctx, &r.mapping, &so.truth, &dense, &nd));
				inside = rx_eval_inside(&r.mapping, rx_map_garment_mask(mg));
				fprintf(stderr,
				        "%s seed %d %s: landmarks %zu mean %.2f px, dense %.2f px, "
				        "inside %.4f (spline alone %.4f), cond %.3g, reg %.0f ms "
				        "(cost "
				        "%.3g), tps %.0f ms\n",
				        rx_garment_type_name(types[t]), seed,
				        rx_map_method_name((enum rx_map_method)m), lm.n, lm.mean_px,
				        dense, inside, r.inside_raw, r.tps.cond, r.register_ms,
				        r.reg.final_cost, r.tps_ms);
				RXT_CHECK(inside >= 0.99, "inside the flat garment: %.4f", inside);
				RXT_CHECK(r.inside_raw >= 0.93 &&
				                  fabs(inside - 1.0) < 1e-12, /* the projection */
				          "inside: spline alone %.4f, after projection %.4f",
				          r.inside_raw, inside);
				RXT_CHECK(lm.n >= 10 && lm.mean_px < 16,
				          "landmarks: %zu, mean %.2f px", lm.n, lm.mean_px);
				RXT_CHECK((double)nd >= 0.9 * (double)truth_px && dense < 50,
				          "dense error %.2f px over %zu of %zu garment pixels",
				          dense, nd, truth_px);
				lm_sum[m] += lm.mean_px;
				dense_sum[m] += dense;
				rx_map_result_free(&r);
			}
			count++;
			fprintf(stderr,
			        "  scene: segment %.0f ms, mesh %.0f ms (%u vertices), geodesic "
			        "%.0f ms\n",
			        rx_map_scene_times(ms)[0], rx_map_scene_times(ms)[1],
			        rx_map_scene_mesh(ms)->n_vertices, rx_map_scene_times(ms)[2]);
			rx_map_scene_destroy(ms);
			rx_map_garment_destroy(mg);
			rx_synth_free(&so);
		}
		if (count)
			fprintf(stderr,
			        "%s over %d scenes: landmark mean geodesic %.2f, euclidean %.2f "
			        "px; dense %.2f / %.2f px\n",
			        rx_garment_type_name(types[t]), count, lm_sum[0] / count,
			        lm_sum[1] / count, dense_sum[0] / count, dense_sum[1] / count);
		/* Measured seeds 1-3 (λ_rel 2): 8.82 vs 10.50 px. */
		if (count && types[t] == RX_GARMENT_LONGSLEEVE)
			RXT_CHECK(lm_sum[0] < lm_sum[1],
			          "long sleeves: geodesic %.2f px vs euclidean %.2f px",
			          lm_sum[0] / count, lm_sum[1] / count);
	}
	rx_ctx_destroy(ctx);
	return rxt_done();
}
