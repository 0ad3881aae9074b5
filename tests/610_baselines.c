/* The baselines through the mapping pipeline on synthetic scenes: the
 * landmark and dense errors of cpd and nricp printed next to the geodesic
 * and Euclidean splines', each required finite and reaching most landmarks,
 * the baselines' under a sane bound (BOUND_PX mean landmark error); no order
 * between the methods is asserted (docs/baselines.md has the measured
 * figures). RX610_SEEDS (1 by default), RX610_FIRST (the first seed, 1),
 * RX610_TYPES=tshirt,longsleeve and RX610_METHODS=cpd,nricp explore outside
 * CI; the means over the scenes are printed last. Then `retex run --method
 * cpd --debug` and `retex map --method nricp` as a user runs them: every
 * file, a report without spline fields, an unknown method refused. */
#include <string.h>
#include <sys/stat.h>

#include <cjson/cJSON.h>

#include "eval/eval.h"
#include "rxtest.h"
#include "rxtest_cli.h"
#include "synth/synth.h"
#include "pipeline/map.h"

#define BOUND_PX 40.0

static const enum rx_map_method methods[] = {RX_MAP_GEODESIC, RX_MAP_EUCLIDEAN, RX_MAP_CPD,
                                             RX_MAP_NRICP};
#define N_METHODS (sizeof(methods) / sizeof(methods[0]))

static int exists(const char *rel)
{
	char p[4096];
	struct stat sb;

	snprintf(p, sizeof(p), "%s/%s", tmp, rel);
	return stat(p, &sb) == 0 && sb.st_size > 0;
}

static void cli(void)
{
	char args[8192], *out, *err;
	cJSON *j, *g, *m;
	int rc;

	bin = getenv("RETEX_BIN");
	if (!bin || !mkdtemp(tmp)) {
		fprintf(stderr, "SKIP (command part): RETEX_BIN not set or no tmpdir\n");
		return;
	}
	snprintf(args, sizeof(args), "synth --garment longsleeve --seed 3 -o '%s/a'", tmp);
	RXT_CHECK(run(args) == 0, "synth");
	snprintf(args, sizeof(args),
	         "run --scene '%s/a/scene' --garment '%s/a/garment' -o '%s/res' --method cpd "
	         "--render cpu --debug",
	         tmp, tmp, tmp);
	rc = run(args);
	err = slurp("err", NULL);
	RXT_CHECK(rc == 0, "run --method cpd: %s", err ? err : "");
	free(err);
	RXT_CHECK(exists("res/retextured.png") && exists("res/mapping.pfm") &&
	                  exists("res/correspondences.png") && exists("res/preview.png") &&
	                  exists("res/report.json"),
	          "every file of run --method cpd --debug");
	out = slurp("res/report.json", NULL);
	j = out ? cJSON_Parse(out) : NULL;
	m = cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(j, "params"),
	                                     "method");
	g = cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(j, "garments"), 0);
	RXT_CHECK(cJSON_IsString(m) && !strcmp(m->valuestring, "cpd"), "method in the report");
	RXT_CHECK(cJSON_IsNumber(cJSON_GetObjectItemCaseSensitive(g, "correspondences")) &&
	                  cJSON_GetObjectItemCaseSensitive(g, "correspondences")->valuedouble ==
	                          0 &&
	                  !cJSON_GetObjectItemCaseSensitive(g, "tps_condition"),
	          "no correspondences, no spline fields");
	cJSON_Delete(j);
	free(out);
	snprintf(args, sizeof(args),
	         "map --scene '%s/a/scene' --garment '%s/a/garment' -o '%s/map' --method nricp",
	         tmp, tmp, tmp);
	rc = run(args);
	err = slurp("err", NULL);
	RXT_CHECK(rc == 0, "map --method nricp: %s", err ? err : "");
	free(err);
	RXT_CHECK(exists("map/mapping.pfm") && exists("map/preview.png"), "map's files");
	snprintf(args, sizeof(args),
	         "map --scene '%s/a/scene' --garment '%s/a/garment' -o '%s/x' --method icp", tmp,
	         tmp, tmp);
	rc = run(args);
	err = slurp("err", NULL);
	RXT_CHECK(rc == 2 && lines(err) == 1 && !exists("x"),
	          "an unknown method: one line, exit 2");
	free(err);
	snprintf(args, sizeof(args), "rm -rf '%s'", tmp);
	RXT_CHECK(system(args) == 0, "cleanup");
}

int main(void)
{
	static const enum rx_garment_type types[] = {RX_GARMENT_TSHIRT, RX_GARMENT_LONGSLEEVE};
	struct rx_ctx *ctx = NULL;
	int seeds = getenv("RX610_SEEDS") ? atoi(getenv("RX610_SEEDS")) : 1;
	int first = getenv("RX610_FIRST") ? atoi(getenv("RX610_FIRST")) : 1;
	const char *only = getenv("RX610_TYPES"), *which = getenv("RX610_METHODS");

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	for (size_t ti = 0; ti < 2; ti++) {
		double lm[N_METHODS] = {0}, mse[N_METHODS] = {0}, dn[N_METHODS] = {0},
		       ms_sum[N_METHODS] = {0};
		int runs[N_METHODS] = {0};
		if (only && !strstr(only, rx_garment_type_name(types[ti])))
			continue;
		for (int seed = first; seed < first + seeds; seed++) {
			struct rx_synth_params sp;
			struct rx_synth_out so;
			struct rx_map_opts o;
			struct rx_map_scene *ms = NULL;
			struct rx_map_garment *mg = NULL;
			rx_synth_defaults(&sp, types[ti], (uint64_t)seed);
			RXT_OK(ctx, rx_synth_generate(ctx, &sp, &so));
			rx_map_defaults(&o);
			RXT_OK(ctx, rx_map_scene_create(ctx, &so.scene, &o, &ms));
			RXT_OK(ctx, rx_map_garment_create(ctx, &so.garment, &o, &mg));
			for (size_t k = 0; ms && mg && k < N_METHODS; k++) {
				struct rx_map_result r;
				struct rx_eval_landmarks e = {0};
				double dense = 0;
				size_t nd = 0;
				if (which && !strstr(which, rx_map_method_name(methods[k])))
					continue;
				RXT_OK(ctx, rx_map_pair(ctx, ms, mg, methods[k], &o, &r));
				if (!r.uv)
					continue;
				RXT_OK(ctx, rx_eval_landmarks(ctx, &r.mapping, &so.garment,
				                              &so.truth, 20, &e));
				RXT_OK(ctx, rx_eval_dense(ctx, &r.mapping, &so.truth, &dense, &nd));
				fprintf(stderr,
				        "%s seed %d %-9s: landmarks %2zu mean %6.2f px (mse "
				        "%7.1f), "
				        "dense %6.2f px, inside %.3f, %4.0f + %3.0f ms\n",
				        rx_garment_type_name(types[ti]), seed,
				        rx_map_method_name(methods[k]), e.n, e.mean_px, e.mse_px2,
				        dense, rx_eval_inside(&r.mapping, rx_map_garment_mask(mg)),
				        r.register_ms, r.tps_ms);
				/* The bound is the baselines'; the splines are 410's business
				 * (printed here for the comparison only). */
				RXT_CHECK(e.n >= 8 && isfinite(e.mean_px) && isfinite(dense) &&
				                  nd > 0 &&
				                  (methods[k] < RX_MAP_CPD || e.mean_px < BOUND_PX),
				          "%s: %zu landmarks, mean %.2f px, dense %.2f px over %zu",
				          rx_map_method_name(methods[k]), e.n, e.mean_px, dense,
				          nd);
				if (methods[k] == RX_MAP_CPD || methods[k] == RX_MAP_NRICP)
					RXT_CHECK(r.n_corr == 0 &&
					                  r.n_vertices ==
					                          rx_map_scene_mesh(ms)->n_vertices,
					          "baseline result shape");
				lm[k] += e.mean_px;
				mse[k] += e.mse_px2;
				dn[k] += dense;
				ms_sum[k] += r.register_ms + r.tps_ms;
				runs[k]++;
				rx_map_result_free(&r);
			}
			rx_map_scene_destroy(ms);
			rx_map_garment_destroy(mg);
			rx_synth_free(&so);
		}
		for (size_t k = 0; k < N_METHODS; k++)
			if (runs[k])
				fprintf(stderr,
				        "%s over %d scenes, %-9s: landmark mean %6.2f px, mse "
				        "%7.1f px^2, "
				        "dense %6.2f px, %4.0f ms a pair\n",
				        rx_garment_type_name(types[ti]), runs[k],
				        rx_map_method_name(methods[k]), lm[k] / runs[k],
				        mse[k] / runs[k], dn[k] / runs[k], ms_sum[k] / runs[k]);
	}
	rx_ctx_destroy(ctx);
	cli();
	return rxt_done();
}
