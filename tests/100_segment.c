/* Segmentation on retex synth scenes: mask IoU against the ground truth for
 * the worn garment with and without joints and for the flat garment, the
 * contour conventions, determinism, the given-mask path, the documented
 * fallbacks, and bad input. */
#include <stdlib.h>
#include <string.h>

#include "rxtest.h"
#include "segcheck.h"
#include "segment/segment.h"
#include "synth/synth.h"

/* The garment in the scene per the truth: uv's third channel. */
static enum rx_status truth_mask(struct rx_ctx *ctx, const struct rx_image *uv, struct rx_image *m)
{
	enum rx_status st = rx_image_alloc(ctx, m, uv->width, uv->height, 1, RX_PIX_U8);
	for (int y = 0; st == RX_OK && y < uv->height; y++)
		for (int x = 0; x < uv->width; x++)
			*rx_image_u8(m, x, y) = rx_image_f32(uv, x, y)[2] != 0 ? 255 : 0;
	return st;
}

static int same_image(const struct rx_image *a, const struct rx_image *b)
{
	return a->data && b->data && a->width == b->width && a->height == b->height &&
	       a->channels == b->channels && a->type == b->type &&
	       memcmp(a->data, b->data, rx_image_bytes(a)) == 0;
}

static void one_scene(struct rx_ctx *ctx, enum rx_garment_type type, uint64_t seed, int deep)
{
	struct rx_synth_params p;
	struct rx_synth_out o;
	struct rx_image truth = {0}, m = {0}, m2 = {0}, given = {0};
	struct rx_segment_info info;
	char what[96];
	double iou;

	rx_synth_defaults(&p, type, seed);
	RXT_OK(ctx, rx_synth_generate(ctx, &p, &o));
	RXT_OK(ctx, truth_mask(ctx, &o.truth.uv, &truth));
	/* The synth scene has a mask.png: it is used as is, no GrabCut. */
	RXT_OK(ctx, rx_segment_scene(ctx, &o.scene, NULL, &m, &info));
	RXT_CHECK(info.seed == RX_SEGMENT_SEED_GIVEN, "given mask used");
	RXT_CHECK(rx_segment_iou(&m, &o.scene.mask) > 0.995, "given mask kept (holes filled)");
	rx_image_free(&m);
	given = o.scene.mask;
	o.scene.mask.data = NULL;

	snprintf(what, sizeof(what), "%s seed %llu joints", rx_garment_type_name(type),
	         (unsigned long long)seed);
	RXT_OK(ctx, rx_segment_scene(ctx, &o.scene, NULL, &m, &info));
	iou = rx_segment_iou(&m, &truth);
	fprintf(stderr, "%s: IoU %.4f\n", what, iou);
	RXT_CHECK(info.seed == RX_SEGMENT_SEED_JOINTS && !info.fallback, "%s: seeds", what);
	RXT_CHECK(iou >= 0.95, "%s: IoU %.4f >= 0.95", what, iou);
	if (m.data)
		segchk_contour(ctx, &m, RX_SEGMENT_POINTS_REGISTER, what);
	if (deep) {
		RXT_OK(ctx, rx_segment_scene(ctx, &o.scene, NULL, &m2, &info));
		RXT_CHECK(same_image(&m, &m2), "%s: same input, same mask", what);
		rx_image_free(&m2);
		if (m.data)
			segchk_contour(ctx, &m, RX_SEGMENT_POINTS_INNER, what);
		/* Joints outside the frame seed nothing: the documented fallback
		 * is the depth body model, and says so. */
		for (int j = 0; j < RX_JOINT_COUNT; j++) {
			o.scene.joints[j][0] = -5000 - j;
			o.scene.joints[j][1] = -3000;
		}
		RXT_OK(ctx, rx_segment_scene(ctx, &o.scene, NULL, &m2, &info));
		iou = rx_segment_iou(&m2, &truth);
		RXT_CHECK(info.seed == RX_SEGMENT_SEED_DEPTH && info.fallback,
		          "%s: joints off frame fall back to depth", what);
		RXT_CHECK(iou >= 0.90, "%s: joints off frame: IoU %.4f >= 0.90", what, iou);
		rx_image_free(&m2);
	}
	rx_image_free(&m);

	snprintf(what, sizeof(what), "%s seed %llu no joints", rx_garment_type_name(type),
	         (unsigned long long)seed);
	o.scene.joints_present = 0;
	RXT_OK(ctx, rx_segment_scene(ctx, &o.scene, NULL, &m, &info));
	iou = rx_segment_iou(&m, &truth);
	fprintf(stderr, "%s: IoU %.4f\n", what, iou);
	RXT_CHECK(info.seed == RX_SEGMENT_SEED_DEPTH && !info.fallback, "%s: seeds", what);
	RXT_CHECK(iou >= 0.90, "%s: IoU %.4f >= 0.90", what, iou);
	if (m.data)
		segchk_contour(ctx, &m, RX_SEGMENT_POINTS_REGISTER, what);
	rx_image_free(&m);

	snprintf(what, sizeof(what), "%s seed %llu flat", rx_garment_type_name(type),
	         (unsigned long long)seed);
	rx_image_free(&given);
	given = o.garment.mask;
	o.garment.mask.data = NULL;
	RXT_OK(ctx, rx_segment_garment(ctx, &o.garment, NULL, &m, &info));
	iou = rx_segment_iou(&m, &given);
	fprintf(stderr, "%s: IoU %.4f\n", what, iou);
	RXT_CHECK(info.seed == RX_SEGMENT_SEED_BORDER, "%s: seeds", what);
	RXT_CHECK(iou >= 0.98, "%s: IoU %.4f >= 0.98", what, iou);
	if (m.data) {
		struct rx_segment_contour c = {0};
		segchk_contour(ctx, &m, RX_SEGMENT_POINTS_REGISTER, what);
		/* The canonical start of a flat top or trousers: the middle of
		 * the neckline or waistband, at the top. */
		RXT_OK(ctx, rx_segment_contour(ctx, &m, &c));
		if (c.n) {
			double lo[2] = {1e9, 1e9}, hi[2] = {-1e9, -1e9};
			for (size_t i = 0; i < c.n; i++)
				for (int d = 0; d < 2; d++) {
					lo[d] = fmin(lo[d], c.pts[i][d]);
					hi[d] = fmax(hi[d], c.pts[i][d]);
				}
			RXT_CHECK(fabs(c.pts[0][0] - (lo[0] + hi[0]) / 2) <
			                          0.05 * (hi[0] - lo[0]) &&
			                  c.pts[0][1] < lo[1] + 0.25 * (hi[1] - lo[1]),
			          "%s: start (%.1f, %.1f) at the top middle", what, c.pts[0][0],
			          c.pts[0][1]);
		}
		rx_segment_contour_free(&c);
	}
	rx_image_free(&m);
	rx_image_free(&given);
	rx_image_free(&truth);
	rx_synth_free(&o);
}

/* A frayed edge as ripped jeans have (shared photo 051827_1): threads one
 * pixel wide, which the pixel outline runs out along and back over the same
 * pixels. The contour conventions, the resampling's uniform spacing among
 * them, must hold there too, without the shared photos. */
static void frayed_mask(struct rx_ctx *ctx)
{
	struct rx_image m = {0};

	RXT_OK(ctx, rx_image_alloc(ctx, &m, 200, 240, 1, RX_PIX_U8));
	if (!m.data)
		return;
	for (int y = 40; y < 200; y++)
		for (int x = 50; x < 150; x++)
			*rx_image_u8(&m, x, y) = 255;
	for (int k = 0; k < 8; k++) {
		int x0 = 55 + 12 * k, len = 6 + 3 * k;
		for (int y = 200; y < 200 + len; y++)
			*rx_image_u8(&m, x0, y) = 255; /* a thread down from the hem */
		for (int x = 150; x < 150 + len; x++)
			*rx_image_u8(&m, x, 50 + 18 * k) = 255; /* and out from the side */
	}
	segchk_contour(ctx, &m, RX_SEGMENT_POINTS_REGISTER, "frayed mask");
	segchk_contour(ctx, &m, RX_SEGMENT_POINTS_INNER, "frayed mask, inner count");
	rx_image_free(&m);
}

int main(void)
{
	static const enum rx_garment_type types[] = {RX_GARMENT_TSHIRT, RX_GARMENT_LONGSLEEVE,
	                                             RX_GARMENT_PANTS};
	struct rx_ctx *ctx;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	for (size_t t = 0; t < 3; t++)
		for (uint64_t seed = 1; seed <= 3; seed++)
			one_scene(ctx, types[t], seed * 7 + t, seed == 1);
	frayed_mask(ctx);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
