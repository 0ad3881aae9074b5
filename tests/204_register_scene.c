/* Registration on retex synth scenes (issue 4): the scene contour's 120
 * points get partners on the flat contour; the true partner of a point is
 * the flat contour's point nearest to the garment coordinate the ground
 * truth gives that pixel. Mean distance between found and true partners,
 * relative to the flat contour's length, must be at most 2 %. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "register/register.h"
#include "rxtest.h"
#include "segment/contour.h"
#include "segment/segment.h"
#include "synth/synth.h"

static double poly_length(const double (*p)[2], size_t n)
{
	double len = 0;
	for (size_t i = 0; i < n; i++)
		len += hypot(p[(i + 1) % n][0] - p[i][0], p[(i + 1) % n][1] - p[i][1]);
	return len;
}

/* The truth's garment coordinate near scene point (x, y): the pixel itself
 * or its nearest garment neighbour within 2 px. */
static int truth_at(const struct rx_image *uv, double x, double y, double out[2])
{
	int cx = (int)lround(x), cy = (int)lround(y);
	for (int r = 0; r <= 2; r++)
		for (int dy = -r; dy <= r; dy++)
			for (int dx = -r; dx <= r; dx++) {
				int px = cx + dx, py = cy + dy;
				const float *p;
				if (px < 0 || py < 0 || px >= uv->width || py >= uv->height)
					continue;
				p = rx_image_f32(uv, px, py);
				if (p[2] == 1.0f) {
					out[0] = p[0];
					out[1] = p[1];
					return 1;
				}
			}
	return 0;
}

int main(void)
{
	static const enum rx_garment_type types[] = {RX_GARMENT_TSHIRT, RX_GARMENT_LONGSLEEVE,
	                                             RX_GARMENT_PANTS};
	struct rx_ctx *ctx = NULL;
	int seeds = getenv("RX204_SEEDS") ? atoi(getenv("RX204_SEEDS")) : 2;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	for (size_t t = 0; t < sizeof(types) / sizeof(types[0]); t++)
		for (int seed = 1; seed <= seeds; seed++) {
			struct rx_synth_params sp;
			struct rx_synth_out so;
			struct rx_segment_opts o;
			struct rx_image sm = {0}, gm = {0};
			struct rx_segment_contour sf = {0}, gf = {0}, s400 = {0}, g400 = {0},
			                          s120 = {0};
			struct rx_register *r = NULL;
			double(*partners)[2] = NULL, len, sum = 0;
			int n = 0;

			rx_synth_defaults(&sp, types[t], (uint64_t)seed);
			RXT_OK(ctx, rx_synth_generate(ctx, &sp, &so));
			rx_segment_defaults(&o);
			o.use_given_mask = 0;
			RXT_OK(ctx, rx_segment_scene(ctx, &so.scene, &o, &sm, NULL));
			RXT_OK(ctx, rx_segment_garment(ctx, &so.garment, &o, &gm, NULL));
			RXT_OK(ctx, rx_segment_contour(ctx, &sm, &sf));
			RXT_OK(ctx, rx_segment_contour(ctx, &gm, &gf));
			RXT_OK(ctx, rx_segment_resample(ctx, &sf, 400, &s400));
			RXT_OK(ctx, rx_segment_resample(ctx, &gf, 400, &g400));
			RXT_OK(ctx, rx_segment_resample(ctx, &sf, 120, &s120));
			RXT_OK(ctx, rx_register_create(ctx, RX_IMPL_CPU, &r));
			partners = calloc(120, sizeof(*partners));
			if (r && partners && s400.pts && g400.pts && s120.pts) {
				RXT_OK(ctx, rx_register_run(r, (const double(*)[2])s400.pts, 400,
				                            (const double(*)[2])g400.pts, 400, NULL,
				                            NULL));
				RXT_OK(ctx, rx_register_correspond(r, (const double(*)[2])s120.pts,
				                                   120, (const double(*)[2])gf.pts,
				                                   gf.n, partners, NULL));
				len = poly_length((const double(*)[2])gf.pts, gf.n);
				for (int j = 0; j < 120; j++) {
					double g[2], truth[2];
					if (!truth_at(&so.truth.uv, s120.pts[j][0], s120.pts[j][1],
					              g))
						continue;
					rx_register_closest_on_polyline((const double(*)[2])gf.pts,
					                                gf.n, g, truth);
					sum += hypot(partners[j][0] - truth[0],
					             partners[j][1] - truth[1]);
					n++;
				}
				fprintf(stderr,
				        "%s seed %d: %d partners against the truth, mean %.2f%% of "
				        "the contour length\n",
				        rx_garment_type_name(types[t]), seed, n,
				        100 * sum / n / len);
				RXT_CHECK(n >= 100, "%d partners with a truth", n);
				RXT_CHECK(sum / n <= 0.02 * len, "%s seed %d: mean %.2f%% > 2%%",
				          rx_garment_type_name(types[t]), seed,
				          100 * sum / n / len);
			}
			free(partners);
			rx_register_destroy(r);
			rx_segment_contour_free(&sf);
			rx_segment_contour_free(&gf);
			rx_segment_contour_free(&s400);
			rx_segment_contour_free(&g400);
			rx_segment_contour_free(&s120);
			rx_image_free(&sm);
			rx_image_free(&gm);
			rx_synth_free(&so);
		}
	rx_ctx_destroy(ctx);
	return rxt_done();
}
