/* The armholes the default method's refinement lets shear (map_hinge.c,
 * issue 15): found on the flat photo's mask where a sleeve leaves the
 * torso at an angle (a t-shirt's or long sleeve's classic and spread
 * layouts: one each side, from the underarm notch across the sleeve's
 * root, between the chest and the sleeve's middle), and not where there is
 * no such notch (long sleeves laid along the torso, pants: the crotch is at
 * the centre). Then the case it is for: t-shirts in the classic layout,
 * where the paper's spline is at its best, mapped by the default ahead of
 * it and of NRICP (bounds measured on this machine, stated below). */
#include <math.h>
#include <string.h>

#include "eval/eval.h"
#include "pipeline/map_impl.h"
#include "rxtest.h"
#include "synth/synth.h"

static int hinges(struct rx_ctx *ctx, enum rx_garment_type type, enum rx_synth_layout layout,
                  int seed, double seg[2][4], struct rx_synth_out *so)
{
	struct rx_synth_params p;
	struct rx_map_opts o;
	struct rx_map_garment *mg = NULL;
	int n = -1;

	rx_synth_defaults(&p, type, (uint64_t)seed);
	p.layout = layout;
	RXT_OK(ctx, rx_synth_generate(ctx, &p, so));
	rx_map_defaults(&o);
	RXT_OK(ctx, rx_map_garment_create(ctx, &so->garment, &o, &mg));
	if (mg)
		RXT_OK(ctx, rx_map_hinges(ctx, mg, seg, &n));
	rx_map_garment_destroy(mg);
	return n;
}

/* Each hinge on its own side, its middle between the chest landmark (1, 2:
 * +-0.25 of the width) and the sleeve's middle (7, 14), and as long as a
 * sleeve is wide (a tenth to four tenths of the photo's long side). */
static void check_tops(struct rx_ctx *ctx, enum rx_garment_type type, enum rx_synth_layout layout,
                       const char *what)
{
	for (int seed = 1; seed <= 3; seed++) {
		struct rx_synth_out so;
		double seg[2][4];
		int n = hinges(ctx, type, layout, seed, seg, &so), side[2] = {0, 0};
		const double(*lm)[2] = (const double(*)[2])so.garment.landmarks;
		double cx = lm[0][0];
		RXT_CHECK(n == 2, "%s seed %d: %d hinges, want 2", what, seed, n);
		for (int k = 0; k < n && k < 2; k++) {
			double mx = (seg[k][0] + seg[k][2]) / 2,
			       len = hypot(seg[k][2] - seg[k][0], seg[k][3] - seg[k][1]);
			int r = mx > cx;
			double chest = lm[r ? 1 : 2][0], sleeve = lm[r ? 7 : 14][0];
			int long_side = so.garment.image.width > so.garment.image.height
			                        ? so.garment.image.width
			                        : so.garment.image.height;
			side[r]++;
			fprintf(stderr,
			        "%s seed %d: hinge (%.0f, %.0f)-(%.0f, %.0f), chest x %.0f, "
			        "sleeve x %.0f\n",
			        what, seed, seg[k][0], seg[k][1], seg[k][2], seg[k][3], chest,
			        sleeve);
			RXT_CHECK((mx - chest) * (sleeve - chest) > 0 &&
			                  fabs(mx - chest) < fabs(sleeve - chest),
			          "%s seed %d: hinge middle x %.0f not between chest %.0f and "
			          "sleeve %.0f",
			          what, seed, mx, chest, sleeve);
			RXT_CHECK(len > 0.1 * long_side && len < 0.4 * long_side,
			          "%s seed %d: hinge %.0f px long (photo %d)", what, seed, len,
			          long_side);
		}
		RXT_CHECK(n != 2 || (side[0] == 1 && side[1] == 1), "%s seed %d: both on one side",
		          what, seed);
		rx_synth_free(&so);
	}
}

static void check_none(struct rx_ctx *ctx, enum rx_garment_type type, enum rx_synth_layout layout,
                       const char *what)
{
	for (int seed = 1; seed <= 3; seed++) {
		struct rx_synth_out so;
		double seg[2][4];
		int n = hinges(ctx, type, layout, seed, seg, &so);
		RXT_CHECK(n == 0, "%s seed %d: %d hinges, want none", what, seed, n);
		rx_synth_free(&so);
	}
}

/* Mean landmark error of method m on one generated scene (NAN on failure). */
static double mapped(struct rx_ctx *ctx, const struct rx_synth_out *so, enum rx_map_method m)
{
	struct rx_map_opts o;
	struct rx_map_scene *ms = NULL;
	struct rx_map_garment *mg = NULL;
	struct rx_map_result r;
	struct rx_eval_landmarks lm;
	double e = NAN;

	rx_map_defaults(&o);
	RXT_OK(ctx, rx_map_scene_create(ctx, &so->scene, &o, &ms));
	RXT_OK(ctx, rx_map_garment_create(ctx, &so->garment, &o, &mg));
	if (ms && mg) {
		RXT_OK(ctx, rx_map_pair(ctx, ms, mg, m, &o, &r));
		if (r.mapping.data) {
			RXT_OK(ctx, rx_eval_landmarks(ctx, &r.mapping, &so->garment, &so->truth, 20,
			                              &lm));
			e = lm.mean_px;
			rx_map_result_free(&r);
		}
	}
	rx_map_garment_destroy(mg);
	rx_map_scene_destroy(ms);
	return e;
}

int main(void)
{
	struct rx_ctx *ctx = NULL;
	double sum[3] = {0, 0, 0};
	const enum rx_map_method ms[3] = {RX_MAP_DEFAULT, RX_MAP_GEODESIC, RX_MAP_NRICP};

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	check_tops(ctx, RX_GARMENT_TSHIRT, RX_SYNTH_LAYOUT_CLASSIC, "tshirt classic");
	check_tops(ctx, RX_GARMENT_LONGSLEEVE, RX_SYNTH_LAYOUT_CLASSIC, "longsleeve classic");
	check_tops(ctx, RX_GARMENT_TSHIRT, RX_SYNTH_LAYOUT_SPREAD, "tshirt spread");
	check_none(ctx, RX_GARMENT_LONGSLEEVE, RX_SYNTH_LAYOUT_ALONG, "longsleeve along");
	check_none(ctx, RX_GARMENT_PANTS, RX_SYNTH_LAYOUT_CLASSIC, "pants");
	for (int seed = 1; seed <= 3; seed++) {
		struct rx_synth_params p;
		struct rx_synth_out so;
		double e[3];
		rx_synth_defaults(&p, RX_GARMENT_TSHIRT, (uint64_t)seed);
		RXT_OK(ctx, rx_synth_generate(ctx, &p, &so));
		for (int m = 0; m < 3; m++)
			sum[m] += e[m] = mapped(ctx, &so, ms[m]);
		fprintf(stderr,
		        "tshirt classic seed %d: default %.2f, geodesic %.2f, nricp %.2f px\n",
		        seed, e[0], e[1], e[2]);
		/* Measured 4.8-6.9 px (seeds 1-3; pooled 5.77, geodesic 8.44,
		 * NRICP 8.82); the bound a third over the worst. */
		RXT_CHECK(e[0] < 9, "tshirt seed %d: default %.2f px < 9", seed, e[0]);
		rx_synth_free(&so);
	}
	RXT_CHECK(
	        sum[0] < sum[1] && sum[0] < sum[2],
	        "tshirt classic seeds 1-3: default %.2f not ahead of geodesic %.2f and NRICP %.2f",
	        sum[0] / 3, sum[1] / 3, sum[2] / 3);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
