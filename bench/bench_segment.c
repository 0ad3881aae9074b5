/* retex bench segment: GrabCut masks for a 512 x 424 synth scene (with and
 * without joints) and for its flat garment photo, at full size and on the
 * image shrunk to half its long side, with the IoU against the ground truth;
 * and the contour (extraction and resampling to 400 points). */
#include <stdio.h>
#include <string.h>

#include "bench/bench.h"
#include "segment/contour.h"
#include "segment/segment.h"
#include "synth/synth.h"

struct seg_case {
	struct rx_ctx *ctx;
	const struct rx_scene *scene; /* one of scene, garment */
	const struct rx_garment *garment;
	const struct rx_image *mask; /* contour case: the mask */
	struct rx_segment_opts o;
	struct rx_image out;
	struct rx_segment_info info;
};

static enum rx_status run_seg(void *arg)
{
	struct seg_case *c = arg;

	rx_image_free(&c->out);
	if (c->scene)
		return rx_segment_scene(c->ctx, c->scene, &c->o, &c->out, &c->info);
	return rx_segment_garment(c->ctx, c->garment, &c->o, &c->out, &c->info);
}

static enum rx_status run_contour(void *arg)
{
	struct seg_case *c = arg;
	struct rx_segment_contour full = {0}, r = {0};
	enum rx_status st = rx_segment_contour(c->ctx, c->mask, &full);

	if (st == RX_OK)
		st = rx_segment_resample(c->ctx, &full, RX_SEGMENT_POINTS_REGISTER, &r);
	rx_segment_contour_free(&full);
	rx_segment_contour_free(&r);
	return st;
}

static enum rx_status one(struct rx_bench *b, const char *name, const char *impl,
                          struct seg_case *c, const struct rx_image *truth)
{
	struct rx_bench_result r;
	enum rx_status st;

	memset(&r, 0, sizeof(r));
	snprintf(r.case_name, sizeof(r.case_name), "%s", name);
	snprintf(r.impl, sizeof(r.impl), "%s", impl);
	st = rx_bench_time(b, c->mask ? run_contour : run_seg, c, &r);
	if (st != RX_OK)
		return st;
	if (!c->mask) {
		rx_bench_metric(&r, "iou", rx_segment_iou(&c->out, truth));
		rx_bench_metric(&r, "width", c->out.width);
		rx_bench_metric(&r, "height", c->out.height);
		rx_bench_metric(&r, "work_width", c->info.work_width);
		rx_bench_metric(&r, "work_height", c->info.work_height);
	}
	return rx_bench_add(b, &r);
}

enum rx_status rx_bench_segment(struct rx_bench *b)
{
	struct rx_ctx *ctx = rx_bench_ctx(b);
	struct rx_synth_params p;
	struct rx_synth_out o;
	struct rx_image truth = {0}, flat = {0};
	struct seg_case c;
	enum rx_status st;

	rx_synth_defaults(&p, RX_GARMENT_TSHIRT, 1);
	st = rx_synth_generate(ctx, &p, &o);
	if (st != RX_OK)
		return st;
	st = rx_image_alloc(ctx, &truth, o.truth.uv.width, o.truth.uv.height, 1, RX_PIX_U8);
	for (int y = 0; st == RX_OK && y < truth.height; y++)
		for (int x = 0; x < truth.width; x++)
			*rx_image_u8(&truth, x, y) =
			        rx_image_f32(&o.truth.uv, x, y)[2] != 0 ? 255 : 0;
	/* The masks from the bundle would skip GrabCut: take them away. */
	rx_image_free(&o.scene.mask);
	flat = o.garment.mask;
	o.garment.mask.data = NULL;
	for (int k = 0; st == RX_OK && k < 6; k++) {
		static const char *names[] = {"scene",   "scene",   "scene-nojoints",
		                              "garment", "garment", "contour"};
		static const char *impls[] = {"cpu", "cpu-half", "cpu", "cpu", "cpu-half", "cpu"};
		memset(&c, 0, sizeof(c));
		c.ctx = ctx;
		rx_segment_defaults(&c.o);
		if (k < 3)
			c.scene = &o.scene;
		else
			c.garment = &o.garment;
		if (k == 1)
			c.o.max_side = o.scene.width / 2;
		if (k == 2)
			c.o.use_joints = 0;
		if (k == 4)
			c.o.max_side = (o.garment.image.width > o.garment.image.height
			                        ? o.garment.image.width
			                        : o.garment.image.height) /
			               2;
		if (k == 5)
			c.mask = &truth;
		st = one(b, names[k], impls[k], &c, k < 3 ? &truth : &flat);
		rx_image_free(&c.out);
	}
	rx_image_free(&truth);
	rx_image_free(&flat);
	rx_synth_free(&o);
	return st;
}
