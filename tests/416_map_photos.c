/* Real shop photos worn by the synthetic body (issue 15): 00470_00 and
 * 049940_1, long sleeves lying along the torso in the photo, worn with the
 * arms lowered to 10 deg (retex synth --photo, --layout along). The default
 * method maps each under a landmark bound; over the set it is ahead of the
 * paper's geodesic spline. Skips (77) without ../shared/photos. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "io/imageio.h"
#include "segment/segment.h"
#include "eval/eval.h"
#include "rxtest.h"
#include "synth/synth.h"
#include "pipeline/map.h"

/* As retex synth --photo reads one: the image, the mask from the garment
 * segmentation. */
static void photo_garment(struct rx_ctx *ctx, const char *path, struct rx_garment *g)
{
	memset(g, 0, sizeof(*g));
	g->type = RX_GARMENT_LONGSLEEVE;
	RXT_OK(ctx, rx_png_read(ctx, path, &g->image));
	RXT_OK(ctx, rx_segment_garment(ctx, g, NULL, &g->mask, NULL));
}

static double err(struct rx_ctx *ctx, struct rx_map_scene *ms, struct rx_map_garment *mg,
                  const struct rx_synth_out *so, enum rx_map_method m, const struct rx_map_opts *o)
{
	struct rx_map_result r;
	struct rx_eval_landmarks lm = {0};

	RXT_OK(ctx, rx_map_pair(ctx, ms, mg, m, o, &r));
	if (r.mapping.data)
		RXT_OK(ctx, rx_eval_landmarks(ctx, &r.mapping, &so->garment, &so->truth, 20, &lm));
	rx_map_result_free(&r);
	return lm.n ? lm.mean_px : NAN;
}

int main(void)
{
	static const char *const names[2] = {"00470_00.jpg", "049940_1.jpg"};
	const char *dir = getenv("RETEX_PHOTOS");
	struct rx_ctx *ctx = NULL;
	struct stat sb;
	double sum_def = 0, sum_geo = 0;

	if (!dir || stat(dir, &sb) != 0 || !S_ISDIR(sb.st_mode))
		RXT_SKIP("no photos: RETEX_PHOTOS (%s) is not a folder", dir ? dir : "unset");
	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	for (int i = 0; i < 2; i++) {
		char path[4096];
		struct rx_garment photo;
		struct rx_synth_params p;
		struct rx_synth_out so;
		struct rx_map_opts o;
		struct rx_map_scene *ms = NULL;
		struct rx_map_garment *mg = NULL;
		double d, g;
		snprintf(path, sizeof(path), "%s/%s", dir, names[i]);
		if (stat(path, &sb) != 0)
			RXT_SKIP("%s missing", path);
		photo_garment(ctx, path, &photo);
		rx_synth_defaults(&p, RX_GARMENT_LONGSLEEVE, 1);
		p.layout = RX_SYNTH_LAYOUT_ALONG;
		p.arm_angle_deg = 10;
		p.photo = &photo;
		RXT_OK(ctx, rx_synth_generate(ctx, &p, &so));
		rx_map_defaults(&o);
		RXT_OK(ctx, rx_map_scene_create(ctx, &so.scene, &o, &ms));
		RXT_OK(ctx, rx_map_garment_create(ctx, &so.garment, &o, &mg));
		d = err(ctx, ms, mg, &so, RX_MAP_DEFAULT, &o);
		g = err(ctx, ms, mg, &so, RX_MAP_GEODESIC, &o);
		fprintf(stderr,
		        "%s along, arms 10 deg, seed 1: default %.2f px, geodesic %.2f px\n",
		        names[i], d, g);
		/* Measured 16.47 (00470_00) and 13.34 px (049940_1); geodesic 22.44
		 * and 17.77. The bound leaves a quarter over the worst. */
		RXT_CHECK(d < 21, "%s: default %.2f px < 21", names[i], d);
		sum_def += d;
		sum_geo += g;
		rx_map_garment_destroy(mg);
		rx_map_scene_destroy(ms);
		rx_synth_free(&so);
		rx_garment_free(&photo);
	}
	RXT_CHECK(sum_def < sum_geo, "the default ahead of the paper's spline on the photos");
	rx_ctx_destroy(ctx);
	return rxt_done();
}
