/* Real captures as they come (issue 15): a frame pre-masked to the person
 * (depth, colour and IR set to 0 round the body, as many RGB-D data sets
 * ship them) with neither joints nor IR nor a garment mask segments from
 * depth and retextures. The person is what the synth scene has in front of
 * its wall; the wall and the floor beyond the body's depth band go to 0. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "eval/eval.h"
#include "pipeline/tryon.h"
#include "rxtest.h"
#include "segment/segment.h"
#include "synth/synth.h"

static int cmp_u16(const void *a, const void *b)
{
	uint16_t x = *(const uint16_t *)a, y = *(const uint16_t *)b;
	return x < y ? -1 : x > y;
}

/* Everything farther than the garment's median depth + 0.3 m is zeroed;
 * returns the zeroed share of the frame. */
static double premask(struct rx_scene *s, const struct rx_image *uv)
{
	size_t n = (size_t)s->width * (size_t)s->height, k = 0, zero = 0;
	uint16_t *d = s->depth.data, *g = malloc(n * sizeof(*g)), cut;

	RXT_REQUIRE(g != NULL, "memory");
	for (size_t i = 0; i < n; i++)
		if (((const float *)uv->data)[3 * i + 2] == 1.0f && d[i])
			g[k++] = d[i];
	RXT_REQUIRE(k > 0, "garment pixels with depth");
	qsort(g, k, sizeof(*g), cmp_u16);
	cut = (uint16_t)(g[k / 2] + 300);
	free(g);
	for (size_t i = 0; i < n; i++)
		if (!d[i] || d[i] > cut) {
			d[i] = 0;
			memset((uint8_t *)s->color.data + 3 * i, 0, 3);
			zero++;
		}
	return (double)zero / (double)n;
}

static void one(struct rx_ctx *ctx, struct rx_render *rd, enum rx_garment_type type, int seed)
{
	struct rx_synth_params p;
	struct rx_synth_out so;
	struct rx_image m = {0}, truth = {0};
	struct rx_segment_info info;
	struct rx_map_opts o;
	struct rx_map_scene *ms = NULL;
	struct rx_tryon t = {0};
	struct rx_eval_landmarks lm;
	size_t covered = 0, truth_px = 0;
	double zero, iou;
	const char *name = rx_garment_type_name(type);

	rx_synth_defaults(&p, type, (uint64_t)seed);
	RXT_OK(ctx, rx_synth_generate(ctx, &p, &so));
	rx_image_free(&so.scene.mask);
	rx_image_free(&so.scene.ir);
	so.scene.joints_present = 0;
	zero = premask(&so.scene, &so.truth.uv);
	RXT_CHECK(zero > 0.5, "%s: %.2f of the frame zeroed", name, zero);

	RXT_OK(ctx,
	       rx_image_alloc(ctx, &truth, so.truth.uv.width, so.truth.uv.height, 1, RX_PIX_U8));
	for (int y = 0; y < truth.height; y++)
		for (int x = 0; x < truth.width; x++)
			*rx_image_u8(&truth, x, y) = rx_image_f32(&so.truth.uv, x, y)[2] ? 255 : 0;
	RXT_OK(ctx, rx_segment_scene(ctx, &so.scene, NULL, &m, &info));
	iou = m.data ? rx_segment_iou(&m, &truth) : 0;
	fprintf(stderr, "%s seed %d pre-masked: seed %d, IoU %.4f\n", name, seed, (int)info.seed,
	        iou);
	RXT_CHECK(info.seed == RX_SEGMENT_SEED_DEPTH, "%s: depth seeds", name);
	/* Measured 0.987 and 0.985 (tshirt and longsleeve seed 1). */
	RXT_CHECK(iou >= 0.93, "%s: IoU %.4f >= 0.93", name, iou);

	rx_map_defaults(&o);
	RXT_OK(ctx, rx_tryon_frame(ctx, &so.scene, &so.garment, RX_MAP_GEODESIC, &o, rd, NULL, &ms,
	                           &t, NULL));
	if (t.map.mapping.data) {
		for (int y = 0; y < truth.height; y++)
			for (int x = 0; x < truth.width; x++) {
				truth_px += *rx_image_u8(&truth, x, y) != 0;
				covered += *rx_image_u8(&truth, x, y) &&
				           rx_image_f32(&t.map.mapping, x, y)[2] != 0;
			}
		RXT_OK(ctx,
		       rx_eval_landmarks(ctx, &t.map.mapping, &so.garment, &so.truth, 20, &lm));
		fprintf(stderr, "%s: %zu of %zu garment pixels mapped, landmarks %.2f px (%zu)\n",
		        name, covered, truth_px, lm.mean_px, lm.n);
		RXT_CHECK(covered >= 0.9 * (double)truth_px, "%s: garment mapped", name);
		/* Measured 10.5 and 11.2 px. */
		RXT_CHECK(lm.n >= 4 && lm.mean_px < 20, "%s: landmarks %.2f px", name, lm.mean_px);
		RXT_CHECK(t.image.width == so.scene.width && t.image.height == so.scene.height,
		          "%s: retextured frame", name);
	}
	rx_tryon_free(&t);
	rx_map_scene_destroy(ms);
	rx_image_free(&m);
	rx_image_free(&truth);
	rx_synth_free(&so);
}

int main(void)
{
	struct rx_ctx *ctx = NULL;
	struct rx_render *rd = NULL;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	RXT_OK(ctx, rx_render_create(ctx, RX_IMPL_CPU, &rd));
	one(ctx, rd, RX_GARMENT_TSHIRT, 1);
	one(ctx, rd, RX_GARMENT_LONGSLEEVE, 1);
	rx_render_destroy(rd);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
