/* Segmentation driver: seeds, GrabCut at the working size, clean-up, checks. */
#include <math.h>
#include <string.h>

#include "segment/segment_impl.h"

/* Below this side GrabCut's colour models have too few pixels to learn from. */
#define MIN_SIDE 16

const char *rx_segment_seed_name(enum rx_segment_seed s)
{
	switch (s) {
	case RX_SEGMENT_SEED_GIVEN: return "given";
	case RX_SEGMENT_SEED_JOINTS: return "joints";
	case RX_SEGMENT_SEED_DEPTH: return "depth";
	case RX_SEGMENT_SEED_BORDER: return "border";
	}
	return "?";
}

void rx_segment_defaults(struct rx_segment_opts *o)
{
	memset(o, 0, sizeof(*o));
	o->iterations = 3;
	o->open_diameter = 5;
	o->max_side = 1024;
	o->use_given_mask = 1;
	o->use_joints = 1;
}

void rx_segment_relabel(struct rx_image *labels, uint8_t from, uint8_t to)
{
	uint8_t *p = labels->data;
	size_t n = (size_t)labels->width * (size_t)labels->height;

	for (size_t i = 0; i < n; i++)
		if (p[i] == from)
			p[i] = to;
}

double rx_segment_iou(const struct rx_image *a, const struct rx_image *b)
{
	size_t inter = 0, uni = 0, n;
	const uint8_t *p = a->data, *q = b->data;

	if (a->width != b->width || a->height != b->height || a->channels != 1 ||
	    b->channels != 1 || a->type != RX_PIX_U8 || b->type != RX_PIX_U8)
		return -1;
	n = (size_t)a->width * (size_t)a->height;
	for (size_t i = 0; i < n; i++) {
		inter += p[i] && q[i];
		uni += p[i] || q[i];
	}
	return uni ? (double)inter / (double)uni : 1.0;
}

enum rx_status rx_segment_check_mask(struct rx_ctx *ctx, const struct rx_image *m, const char *what)
{
	size_t on = 0, n;
	int top = 0, bottom = 0, left = 0, right = 0;

	if (!m->data || m->type != RX_PIX_U8 || m->channels != 1)
		return rx_error(ctx, RX_ERR_FORMAT, "%s: mask must be 8-bit, 1 channel", what);
	n = (size_t)m->width * (size_t)m->height;
	for (size_t i = 0; i < n; i++)
		on += ((const uint8_t *)m->data)[i] != 0;
	for (int x = 0; x < m->width; x++) {
		top |= *rx_image_u8(m, x, 0) != 0;
		bottom |= *rx_image_u8(m, x, m->height - 1) != 0;
	}
	for (int y = 0; y < m->height; y++) {
		left |= *rx_image_u8(m, 0, y) != 0;
		right |= *rx_image_u8(m, m->width - 1, y) != 0;
	}
	if (on == 0)
		return rx_error(ctx, RX_ERR_FORMAT, "%s: mask is empty", what);
	if (on == n)
		return rx_error(ctx, RX_ERR_FORMAT, "%s: mask covers the whole image", what);
	/* A garment seen whole never fills the frame to all four sides; such a
	 * mask means the background was taken for garment. */
	if (top && bottom && left && right)
		return rx_error(ctx, RX_ERR_FORMAT, "%s: mask touches all four image borders",
		                what);
	return RX_OK;
}

/* The shrink factor for the working size (1: full size). */
static double work_scale(int w, int h, int max_side)
{
	int side = w > h ? w : h;
	return max_side > 0 && side > max_side ? (double)max_side / side : 1.0;
}

/* GrabCut on rgb seeded by labels (both full size), at the working size;
 * mask (allocated here) gets 255 where GrabCut says foreground. */
static enum rx_status run_grabcut(struct rx_ctx *ctx, const struct rx_image *rgb,
                                  const struct rx_image *labels, const struct rx_segment_opts *o,
                                  struct rx_image *mask, struct rx_segment_info *info)
{
	struct rx_image small = {0}, slab = {0}, up = {0};
	const struct rx_image *img = rgb;
	struct rx_image *lab = &slab;
	double f = work_scale(rgb->width, rgb->height, o->max_side);
	int ww = (int)lround(rgb->width * f), wh = (int)lround(rgb->height * f);
	enum rx_status st;
	size_t n;

	memset(mask, 0, sizeof(*mask));
	if (f < 1.0) {
		st = rx_cv_resize(ctx, rgb, ww, wh, 0, &small);
		if (st == RX_OK)
			st = rx_cv_resize(ctx, labels, ww, wh, 1, &slab);
		img = &small;
	} else {
		st = rx_image_alloc(ctx, &slab, ww, wh, 1, RX_PIX_U8);
		if (st == RX_OK)
			memcpy(slab.data, labels->data, rx_image_bytes(labels));
	}
	if (st != RX_OK)
		goto out;
	/* The margin lets GrabCut see some certain background round the box of
	 * uncertain pixels, to learn its colours there. */
	st = rx_cv_grabcut(ctx, img, lab, o->iterations, 8);
	if (st != RX_OK)
		goto out;
	n = (size_t)ww * (size_t)wh;
	for (size_t i = 0; i < n; i++) {
		uint8_t *p = (uint8_t *)lab->data + i;
		*p = (*p == RX_CV_GC_FGD || *p == RX_CV_GC_PR_FGD) ? 255 : 0;
	}
	if (f < 1.0) {
		/* Bilinear up-scaling then the 50 % level: a smooth edge rather than
		 * blocks of the working pixel size. */
		st = rx_cv_resize(ctx, lab, rgb->width, rgb->height, 0, &up);
		if (st != RX_OK)
			goto out;
		n = (size_t)rgb->width * (size_t)rgb->height;
		for (size_t i = 0; i < n; i++) {
			uint8_t *p = (uint8_t *)up.data + i;
			*p = *p >= 128 ? 255 : 0;
		}
		*mask = up;
		up.data = NULL;
	} else {
		*mask = slab;
		slab.data = NULL;
	}
	if (info) {
		info->work_width = ww;
		info->work_height = wh;
	}
out:
	rx_image_free(&small);
	rx_image_free(&slab);
	rx_image_free(&up);
	return st;
}

/* Largest component, holes filled, hard background taken out again,
 * optionally opened, and then the largest component again (an opening can
 * cut a thin part off). labels: GrabCut's seeds, NULL for a given mask. */
static enum rx_status clean_mask(struct rx_ctx *ctx, struct rx_image *mask,
                                 const struct rx_image *labels, int open_diameter, size_t *area)
{
	enum rx_status st = rx_cv_mask_largest(ctx, mask, 1, area);
	size_t n = (size_t)mask->width * (size_t)mask->height;

	/* Filling holes must not undo GrabCut's hard constraints: the gap
	 * between trouser legs closed by the floor at the feet is a "hole" whose
	 * wall the depth already called background. */
	if (st == RX_OK && labels)
		for (size_t i = 0; i < n; i++)
			if (((const uint8_t *)labels->data)[i] == RX_CV_GC_BGD)
				((uint8_t *)mask->data)[i] = 0;
	if (st == RX_OK && open_diameter > 1 && *area > 0)
		st = rx_cv_mask_morph(ctx, mask, 1, open_diameter);
	if (st == RX_OK && (labels || open_diameter > 1))
		st = rx_cv_mask_largest(ctx, mask, 0, area);
	return st;
}

static enum rx_status copy_given(struct rx_ctx *ctx, const struct rx_image *given,
                                 struct rx_image *mask)
{
	enum rx_status st = rx_image_alloc(ctx, mask, given->width, given->height, 1, RX_PIX_U8);
	size_t n = (size_t)given->width * (size_t)given->height;

	if (st != RX_OK)
		return st;
	for (size_t i = 0; i < n; i++)
		((uint8_t *)mask->data)[i] = ((const uint8_t *)given->data)[i] ? 255 : 0;
	return RX_OK;
}

static enum rx_status check_rgb(struct rx_ctx *ctx, const struct rx_image *rgb, const char *what)
{
	if (!rgb->data || rgb->type != RX_PIX_U8 || rgb->channels != 3)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "%s: need an 8-bit RGB image", what);
	if (rgb->width < MIN_SIDE || rgb->height < MIN_SIDE)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "%s: image %dx%d is too small to segment (at least %dx%d)", what,
		                rgb->width, rgb->height, MIN_SIDE, MIN_SIDE);
	return RX_OK;
}

/* The part both entry points share once the seeds are there. */
static enum rx_status finish(struct rx_ctx *ctx, const struct rx_image *rgb,
                             const struct rx_image *given, const struct rx_image *labels,
                             const struct rx_segment_opts *o, int open_diameter, const char *what,
                             struct rx_image *mask, struct rx_segment_info *info)
{
	enum rx_status st;
	size_t area = 0;

	if (given)
		st = copy_given(ctx, given, mask);
	else
		st = run_grabcut(ctx, rgb, labels, o, mask, info);
	if (st == RX_OK)
		st = clean_mask(ctx, mask, given ? NULL : labels, given ? 0 : open_diameter, &area);
	if (st == RX_OK)
		st = rx_segment_check_mask(ctx, mask, what);
	if (st != RX_OK)
		rx_image_free(mask);
	else if (info)
		info->area = area;
	return st;
}

/* A copy of rgb with the RX_SEGMENT_FAR pixels painted (segment_impl.h says
 * why); their labels become RX_CV_GC_BGD. */
static enum rx_status paint_far(struct rx_ctx *ctx, const struct rx_image *rgb,
                                struct rx_image *labels, struct rx_image *out)
{
	static const uint8_t far[3] = {RX_SEGMENT_FAR_RGB};
	size_t n = (size_t)rgb->width * (size_t)rgb->height;
	enum rx_status st = rx_image_alloc(ctx, out, rgb->width, rgb->height, 3, RX_PIX_U8);

	if (st != RX_OK)
		return st;
	memcpy(out->data, rgb->data, rx_image_bytes(rgb));
	for (size_t i = 0; i < n; i++) {
		uint8_t *l = (uint8_t *)labels->data + i;
		if (*l == RX_SEGMENT_FAR) {
			memcpy((uint8_t *)out->data + 3 * i, far, 3);
			*l = RX_CV_GC_BGD;
		}
	}
	return RX_OK;
}

/* What both entry points do first: defaults for a NULL o and info, the image
 * checked, and the bundle's own mask (when there is one and o allows it)
 * checked and returned in *given. */
static enum rx_status begin(struct rx_ctx *ctx, const struct rx_image *img,
                            const struct rx_image *bundle_mask, const char *img_what,
                            const char *mask_what, const struct rx_segment_opts **o,
                            struct rx_segment_opts *def, struct rx_segment_info **info,
                            struct rx_segment_info *tmp, const struct rx_image **given,
                            struct rx_image *mask)
{
	enum rx_status st;

	memset(mask, 0, sizeof(*mask));
	*given = NULL;
	if (!*o) {
		rx_segment_defaults(def);
		*o = def;
	}
	if (!*info)
		*info = tmp;
	memset(*info, 0, sizeof(**info));
	if ((st = check_rgb(ctx, img, img_what)) != RX_OK)
		return st;
	if (!(*o)->use_given_mask || !bundle_mask->data)
		return RX_OK;
	if (bundle_mask->width != img->width || bundle_mask->height != img->height ||
	    bundle_mask->type != RX_PIX_U8 || bundle_mask->channels != 1)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "%s: must be 8-bit, 1 channel, the size of the %s", mask_what,
		                img_what);
	*given = bundle_mask;
	(*info)->seed = RX_SEGMENT_SEED_GIVEN;
	(*info)->work_width = img->width;
	(*info)->work_height = img->height;
	return RX_OK;
}

enum rx_status rx_segment_scene(struct rx_ctx *ctx, const struct rx_scene *s,
                                const struct rx_segment_opts *o, struct rx_image *mask,
                                struct rx_segment_info *info)
{
	struct rx_segment_opts def;
	struct rx_segment_info tmp;
	struct rx_image labels = {0}, painted = {0};
	const struct rx_image *given = NULL;
	enum rx_status st;

	if ((st = begin(ctx, &s->color, &s->mask, "scene colour", "scene mask", &o, &def, &info,
	                &tmp, &given, mask)) != RX_OK)
		return st;
	if (!given) { /* no bundle mask to use: seed GrabCut */
		if (!s->depth.data || s->depth.width != s->color.width ||
		    s->depth.height != s->color.height)
			return rx_error(
			        ctx, RX_ERR_INVALID_ARG,
			        "scene: segmentation needs depth the size of the colour image");
		st = rx_image_alloc(ctx, &labels, s->color.width, s->color.height, 1, RX_PIX_U8);
		if (st == RX_OK)
			st = rx_segment_seed_scene(ctx, s, o->use_joints, &labels, &info->seed,
			                           &info->fallback);
		if (st == RX_OK)
			st = paint_far(ctx, &s->color, &labels, &painted);
		if (st != RX_OK)
			goto out;
	}
	st = finish(ctx, given ? &s->color : &painted, given, &labels, o, o->open_diameter,
	            given ? "scene mask" : "scene segmentation", mask, info);
out:
	rx_image_free(&labels);
	rx_image_free(&painted);
	return st;
}

enum rx_status rx_segment_garment(struct rx_ctx *ctx, const struct rx_garment *g,
                                  const struct rx_segment_opts *o, struct rx_image *mask,
                                  struct rx_segment_info *info)
{
	struct rx_segment_opts def;
	struct rx_segment_info tmp;
	struct rx_image labels = {0};
	const struct rx_image *given = NULL;
	enum rx_status st;

	if ((st = begin(ctx, &g->image, &g->mask, "garment photo", "garment mask", &o, &def, &info,
	                &tmp, &given, mask)) != RX_OK)
		return st;
	if (!given) { /* no bundle mask to use: seed GrabCut */
		info->seed = RX_SEGMENT_SEED_BORDER;
		st = rx_image_alloc(ctx, &labels, g->image.width, g->image.height, 1, RX_PIX_U8);
		if (st == RX_OK)
			st = rx_segment_seed_photo(ctx, &g->image, &labels);
		if (st != RX_OK)
			goto out;
	}
	/* No opening on the flat garment: its outline is clean, and an opening
	 * would round the sleeve corners the registration matches. */
	st = finish(ctx, &g->image, given, &labels, o, 0,
	            given ? "garment mask" : "garment segmentation", mask, info);
out:
	rx_image_free(&labels);
	return st;
}
