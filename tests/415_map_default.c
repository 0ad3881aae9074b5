/* The default method (RX_MAP_DEFAULT, "isometric": docs/eval.md) on the data
 * that broke the paper's spline (issue 15): long sleeves lying along the
 * torso in the flat photo, worn with lowered arms, in the varied pose (arms
 * 5-60 deg, elbows bent) and in that pose turned up to 25 deg. Each scene is
 * mapped by the default under a landmark bound, and over the fixed seed set
 * the default is ahead of CPD and NRICP (the better baselines there) and of
 * the paper's geodesic spline. Bounds measured on this machine, stated with
 * the checks. */
#include <math.h>
#include <string.h>

#include "eval/eval.h"
#include "rxtest.h"
#include "synth/synth.h"
#include "pipeline/map.h"

enum { M_DEFAULT, M_GEODESIC, M_CPD, M_NRICP, N_M };
static const enum rx_map_method methods[N_M] = {RX_MAP_DEFAULT, RX_MAP_GEODESIC, RX_MAP_CPD,
                                                RX_MAP_NRICP};

struct pool {
	double sum[N_M];
	size_t n[N_M];
};

/* Maps one scene with every method; adds to the pools; returns the
 * default's mean landmark error (NAN when it failed). */
static double one(struct rx_ctx *ctx, const struct rx_synth_params *p, struct pool *pl)
{
	struct rx_synth_out so;
	struct rx_map_opts o;
	struct rx_map_scene *ms = NULL;
	struct rx_map_garment *mg = NULL;
	double def = NAN;

	RXT_OK(ctx, rx_synth_generate(ctx, p, &so));
	rx_map_defaults(&o);
	RXT_OK(ctx, rx_map_scene_create(ctx, &so.scene, &o, &ms));
	RXT_OK(ctx, rx_map_garment_create(ctx, &so.garment, &o, &mg));
	for (int m = 0; ms && mg && m < N_M; m++) {
		struct rx_map_result r;
		struct rx_eval_landmarks lm;
		RXT_OK(ctx, rx_map_pair(ctx, ms, mg, methods[m], &o, &r));
		if (!r.mapping.data)
			continue;
		RXT_OK(ctx, rx_eval_landmarks(ctx, &r.mapping, &so.garment, &so.truth, 20, &lm));
		pl->sum[m] += lm.mean_px * (double)lm.n;
		pl->n[m] += lm.n;
		if (m == M_DEFAULT)
			def = lm.mean_px;
		rx_map_result_free(&r);
	}
	rx_map_garment_destroy(mg);
	rx_map_scene_destroy(ms);
	rx_synth_free(&so);
	return def;
}

static void report(const char *what, const struct pool *pl)
{
	double mean[N_M];

	for (int m = 0; m < N_M; m++)
		mean[m] = pl->n[m] ? pl->sum[m] / (double)pl->n[m] : INFINITY;
	fprintf(stderr, "%s: default %.2f, geodesic %.2f, cpd %.2f, nricp %.2f px\n", what,
	        mean[M_DEFAULT], mean[M_GEODESIC], mean[M_CPD], mean[M_NRICP]);
	RXT_CHECK(mean[M_DEFAULT] < mean[M_CPD] && mean[M_DEFAULT] < mean[M_NRICP] &&
	                  mean[M_DEFAULT] < mean[M_GEODESIC],
	          "%s: the default ahead of CPD, NRICP and the paper's spline", what);
}

int main(void)
{
	struct rx_ctx *ctx = NULL;
	struct pool along = {{0}, {0}}, varied = {{0}, {0}}, turned = {{0}, {0}};

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	RXT_CHECK(!strcmp(rx_map_method_name(RX_MAP_DEFAULT), "isometric"), "the default's name");
	for (int seed = 1; seed <= 3; seed++) {
		struct rx_synth_params p;
		double e;
		/* Sleeves along the torso, arms lowered to 10 deg. Measured 5.2-7.8
		 * px (seeds 1-3; pooled 6.47, geodesic 13.39, CPD 11.56, NRICP
		 * 11.42; region, the default before, 8.89); the bounds leave a
		 * quarter over the worst. */
		rx_synth_defaults(&p, RX_GARMENT_LONGSLEEVE, (uint64_t)seed);
		p.layout = RX_SYNTH_LAYOUT_ALONG;
		p.arm_angle_deg = 10;
		e = one(ctx, &p, &along);
		fprintf(stderr, "longsleeve along, arms 10 deg, seed %d: default %.2f px\n", seed,
		        e);
		RXT_CHECK(e < 10, "along seed %d: default %.2f px < 10", seed, e);
		/* The varied pose. Measured 5.2-14.6 px (seeds 1-3; pooled 8.90,
		 * geodesic 41.58, CPD 20.58, NRICP 24.39; region 15.74). */
		p.arm_angle_deg = NAN;
		p.pose = RX_SYNTH_POSE_VARIED;
		e = one(ctx, &p, &varied);
		fprintf(stderr, "longsleeve along, varied pose, seed %d: default %.2f px\n", seed,
		        e);
		RXT_CHECK(e < 18.5, "varied seed %d: default %.2f px < 18.5", seed, e);
		/* The person turned -25..25 deg as well. Measured 7.0-26.7 px
		 * (seeds 1-3; pooled 14.14, geodesic 41.05, CPD 22.53, NRICP 24.23;
		 * region 19.60). */
		p.pose = RX_SYNTH_POSE_TURNED;
		e = one(ctx, &p, &turned);
		fprintf(stderr, "longsleeve along, turned pose, seed %d: default %.2f px\n", seed,
		        e);
		RXT_CHECK(e < 33.5, "turned seed %d: default %.2f px < 33.5", seed, e);
	}
	report("longsleeve along, turned pose, seeds 1-3", &turned);
	report("longsleeve along, arms 10 deg, seeds 1-3", &along);
	report("longsleeve along, varied pose, seeds 1-3", &varied);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
