/* Segmentation and contours on bad input: each case gives a clear error or
 * the documented fallback, never a crash or a silent empty contour. */
#include <stdlib.h>
#include <string.h>

#include "core/cvwrap.h"
#include "rxtest.h"
#include "segcheck.h"
#include "segment/segment.h"
#include "synth/synth.h"

/* st must be the error want, with a message that contains text. */
static void expect(struct rx_ctx *ctx, enum rx_status st, enum rx_status want, const char *text,
                   const char *what)
{
	RXT_CHECK(st == want && strstr(rx_ctx_errmsg(ctx), text) != NULL,
	          "%s: %s (%s), want %s '%s'", what, rx_status_str(st), rx_ctx_errmsg(ctx),
	          rx_status_str(want), text);
	rx_ctx_clear_error(ctx);
}

/* Either a mask that passes the checks, or an error with a message. */
static void ok_or_error(struct rx_ctx *ctx, enum rx_status st, const struct rx_image *m,
                        const char *what)
{
	fprintf(stderr, "%s: %s %s\n", what, rx_status_str(st), rx_ctx_errmsg(ctx));
	if (st == RX_OK)
		RXT_OK(ctx, rx_segment_check_mask(ctx, m, what));
	else
		RXT_CHECK(rx_ctx_errmsg(ctx)[0] != '\0', "%s: an error says why", what);
	rx_ctx_clear_error(ctx);
}

static void given_masks(struct rx_ctx *ctx, struct rx_scene *s)
{
	struct rx_image m = {0};
	uint8_t *p = s->mask.data;
	size_t n = (size_t)s->width * (size_t)s->height;

	memset(p, 0, n);
	expect(ctx, rx_segment_scene(ctx, s, NULL, &m, NULL), RX_ERR_FORMAT, "mask is empty",
	       "empty given mask");
	RXT_CHECK(m.data == NULL, "nothing handed out on error");
	memset(p, 255, n);
	expect(ctx, rx_segment_scene(ctx, s, NULL, &m, NULL), RX_ERR_FORMAT, "whole image",
	       "all-foreground given mask");
	/* A cross through the frame touches every border. */
	memset(p, 0, n);
	for (int y = 0; y < s->height; y++)
		for (int x = 0; x < s->width; x++)
			if (abs(x - s->width / 2) < 10 || abs(y - s->height / 2) < 10)
				*rx_image_u8(&s->mask, x, y) = 255;
	expect(ctx, rx_segment_scene(ctx, s, NULL, &m, NULL), RX_ERR_FORMAT, "all four",
	       "mask touching all borders");
}

static void contours(struct rx_ctx *ctx)
{
	struct rx_image m = {0};
	struct rx_segment_contour c = {0}, r = {0};
	double tri[3][2] = {{0, 0}, {0, 0}, {0, 0}};
	struct rx_segment_contour flat = {3, tri};
	struct rx_segment_norm t;

	RXT_OK(ctx, rx_image_alloc(ctx, &m, 32, 32, 1, RX_PIX_U8));
	expect(ctx, rx_segment_contour(ctx, &m, &c), RX_ERR_FORMAT, "empty", "contour of nothing");
	*rx_image_u8(&m, 5, 5) = 255;
	expect(ctx, rx_segment_contour(ctx, &m, &c), RX_ERR_FORMAT, "too small", "one pixel");
	RXT_CHECK(c.n == 0 && c.pts == NULL, "no contour handed out");
	for (int y = 4; y < 20; y++)
		for (int x = 8; x < 30; x++)
			*rx_image_u8(&m, x, y) = 255;
	RXT_OK(ctx, rx_segment_contour(ctx, &m, &c));
	expect(ctx, rx_segment_resample(ctx, &c, 2, &r), RX_ERR_INVALID_ARG, "points", "K = 2");
	expect(ctx, rx_segment_resample(ctx, &c, RX_SEGMENT_POINTS_MAX + 1, &r), RX_ERR_INVALID_ARG,
	       "points", "K too large");
	expect(ctx, rx_segment_resample(ctx, &flat, 10, &r), RX_ERR_INVALID_ARG, "no length",
	       "degenerate polygon");
	expect(ctx, rx_segment_normalize(ctx, &flat, &r, &t), RX_ERR_INVALID_ARG, "no extent",
	       "normalise a point");
	/* A rectangle: the start is the middle of its top side, then the left. */
	RXT_CHECK(c.n > 0 && fabs(c.pts[0][0] - 18.5) < 1e-9 && c.pts[0][1] == 4 &&
	                  c.pts[1][0] < c.pts[0][0],
	          "rectangle starts top middle going left: (%g, %g)", c.n ? c.pts[0][0] : -1,
	          c.n ? c.pts[0][1] : -1);
	segchk_contour(ctx, &m, 40, "rectangle");
	segchk_contour(ctx, &m, 7, "rectangle, few points");
	rx_segment_contour_free(&c);
	rx_image_free(&m);
}

static void images(struct rx_ctx *ctx, struct rx_synth_out *o)
{
	struct rx_garment g = {0};
	struct rx_image m = {0}, gray = {0}, big = {0}, bigmask = {0};
	struct rx_segment_info info;
	struct rx_image keep = o->garment.image;

	/* 1 x 1 and gray images are refused with a reason. */
	RXT_OK(ctx, rx_image_alloc(ctx, &g.image, 1, 1, 3, RX_PIX_U8));
	expect(ctx, rx_segment_garment(ctx, &g, NULL, &m, NULL), RX_ERR_INVALID_ARG, "too small",
	       "1x1 photo");
	rx_image_free(&g.image);
	RXT_OK(ctx, rx_image_alloc(ctx, &gray, 64, 64, 1, RX_PIX_U8));
	g.image = gray;
	expect(ctx, rx_segment_garment(ctx, &g, NULL, &m, NULL), RX_ERR_INVALID_ARG, "RGB",
	       "gray photo");
	rx_image_free(&gray);
	/* Sides beyond the limit cannot even be allocated. */
	expect(ctx, rx_image_alloc(ctx, &big, 20000, 20000, 3, RX_PIX_U8), RX_ERR_LIMIT, "16384",
	       "20000 x 20000");
	/* A plain photo with no garment. */
	RXT_OK(ctx, rx_image_alloc(ctx, &g.image, 200, 150, 3, RX_PIX_U8));
	memset(g.image.data, 200, rx_image_bytes(&g.image));
	expect(ctx, rx_segment_garment(ctx, &g, NULL, &m, NULL), RX_ERR_FORMAT, "no garment",
	       "empty photo");
	rx_image_free(&g.image);

	/* Larger than max_side: GrabCut on the shrunk photo, the mask scaled
	 * back (the documented fallback); close to the truth all the same. */
	o->garment.image = keep;
	RXT_OK(ctx, rx_cv_resize(ctx, &keep, keep.width * 2, keep.height * 2, 0, &big));
	RXT_OK(ctx,
	       rx_cv_resize(ctx, &o->garment.mask, keep.width * 2, keep.height * 2, 1, &bigmask));
	g.image = big;
	g.type = o->garment.type;
	RXT_OK(ctx, rx_segment_garment(ctx, &g, NULL, &m, &info));
	RXT_CHECK(info.work_width == 1024 && m.width == big.width,
	          "shrunk to 1024 for GrabCut (%d), mask at full size", info.work_width);
	RXT_CHECK(rx_segment_iou(&m, &bigmask) >= 0.98, "shrunk: IoU %.4f >= 0.98",
	          rx_segment_iou(&m, &bigmask));
	rx_image_free(&m);
	rx_image_free(&big);
	rx_image_free(&bigmask);
}

static void scenes(struct rx_ctx *ctx, struct rx_synth_out *o)
{
	struct rx_scene *s = &o->scene;
	struct rx_image m = {0};
	size_t n = (size_t)s->width * (size_t)s->height;
	double joints[RX_JOINT_COUNT][2];
	struct rx_image depth = {0};

	RXT_OK(ctx, rx_image_alloc(ctx, &depth, s->width, s->height, 1, RX_PIX_U16));
	memcpy(depth.data, s->depth.data, rx_image_bytes(&depth));
	rx_image_free(&s->mask);
	memcpy(joints, s->joints, sizeof(joints));
	/* Joints that are finite but absurd (a skeleton a million frames wide,
	 * or all on one point): the depth fallback, no crash, no overflow. */
	for (int j = 0; j < RX_JOINT_COUNT; j++) {
		s->joints[j][0] = j % 2 ? 1e15 : -1e15;
		s->joints[j][1] = j % 3 ? 1e300 : -1e300;
	}
	{
		struct rx_segment_info info;
		RXT_OK(ctx, rx_segment_scene(ctx, s, NULL, &m, &info));
		RXT_CHECK(info.seed == RX_SEGMENT_SEED_DEPTH && info.fallback,
		          "absurd joints: depth fallback");
		rx_image_free(&m);
		for (int j = 0; j < RX_JOINT_COUNT; j++) {
			s->joints[j][0] = 100;
			s->joints[j][1] = 100;
		}
		RXT_OK(ctx, rx_segment_scene(ctx, s, NULL, &m, &info));
		RXT_CHECK(info.seed == RX_SEGMENT_SEED_DEPTH && info.fallback,
		          "joints on one point: depth fallback");
		rx_image_free(&m);
		memcpy(s->joints, joints, sizeof(joints));
	}
	/* No depth readings at all. */
	memset(s->depth.data, 0, n * 2);
	expect(ctx, rx_segment_scene(ctx, s, NULL, &m, NULL), RX_ERR_FORMAT, "no depth",
	       "depth all missing");
	/* A flat wall: no body in front of anything. */
	for (size_t i = 0; i < n; i++)
		((uint16_t *)s->depth.data)[i] = 2000;
	s->joints_present = 0;
	expect(ctx, rx_segment_scene(ctx, s, NULL, &m, NULL), RX_ERR_FORMAT, "no person",
	       "flat wall, no joints");
	/* With joints GrabCut runs; whatever it makes passes the checks or is
	 * refused with a reason. */
	s->joints_present = o->scene.joints_present | 0xfffu;
	ok_or_error(ctx, rx_segment_scene(ctx, s, NULL, &m, NULL), &m, "flat wall, joints");
	rx_image_free(&m);
	memset(s->color.data, 128, rx_image_bytes(&s->color));
	expect(ctx, rx_segment_scene(ctx, s, NULL, &m, NULL), RX_ERR_FORMAT, "flat colour",
	       "flat grey wall, joints");
	rx_image_free(&m);
	memcpy(s->depth.data, depth.data, rx_image_bytes(&depth));
	rx_image_free(&depth);
	/* Depth of another size. */
	s->depth.width--;
	expect(ctx, rx_segment_scene(ctx, s, NULL, &m, NULL), RX_ERR_INVALID_ARG, "depth",
	       "depth size");
	s->depth.width++;
}

int main(void)
{
	struct rx_ctx *ctx;
	struct rx_synth_params p;
	struct rx_synth_out o;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	rx_synth_defaults(&p, RX_GARMENT_TSHIRT, 3);
	RXT_REQUIRE(rx_synth_generate(ctx, &p, &o) == RX_OK, "synth: %s", rx_ctx_errmsg(ctx));
	contours(ctx);
	images(ctx, &o);
	given_masks(ctx, &o.scene);
	scenes(ctx, &o);
	rx_synth_free(&o);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
