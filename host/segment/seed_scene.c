/*
 * GrabCut seeds for a scene (docs/segment.md). Depth says what is certainly
 * background (far behind or well in front of the body); the skeleton, or a
 * body model fitted to the depth silhouette, says where the garment
 * probably is and which body parts (head, hands, the other garment) it is not.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "segment/segment_impl.h"

/* Depth band round the body front, millimetres: the body is at most this deep
 * (arms a little behind the torso), the wall is at least 1 m behind. */
#define BEHIND_MM 400.0
#define FRONT_MM  600.0
/* Seeds inside the frame below this many pixels are not seeds. */
#define MIN_SEED_PX 64

/* v rounded down and clamped to lo..hi; NaN gives lo. Joints are any finite
 * numbers (docs/formats.md), and a double out of int range must not be cast. */
static int to_int(double v, int lo, int hi)
{
	if (!(v >= lo))
		return lo;
	return v > hi ? hi : (int)floor(v);
}

struct seeds {
	struct rx_ctx *ctx;
	struct rx_image *lab;
	double j[RX_JOINT_COUNT][2];
	uint32_t have;
	double sw; /* shoulder width in pixels: the scale of every seed */
};

static int has(const struct seeds *k, enum rx_joint a)
{
	return (k->have >> a) & 1u;
}

static void lerp(const double a[2], const double b[2], double t, double out[2])
{
	out[0] = a[0] + t * (b[0] - a[0]);
	out[1] = a[1] + t * (b[1] - a[1]);
}

/* A thick segment from a + t0 (b - a) to a + t1 (b - a). */
static enum rx_status limb(struct seeds *k, enum rx_joint a, enum rx_joint b, double t0, double t1,
                           double width, uint8_t v)
{
	double p[2], q[2];
	int w = to_int(width * k->sw + 0.5, 1, 32767);

	if (!has(k, a) || !has(k, b))
		return RX_OK;
	lerp(k->j[a], k->j[b], t0, p);
	lerp(k->j[a], k->j[b], t1, q);
	return rx_cv_line(k->ctx, k->lab, p, q, w < 1 ? 1 : w, &v);
}

/* A quad a, b, c, d shrunk towards its centre by the factor s (1: as is). */
static enum rx_status quad(struct seeds *k, enum rx_joint a, enum rx_joint b, enum rx_joint c,
                           enum rx_joint d, double s, uint8_t v)
{
	double p[4][2], m[2] = {0, 0};
	enum rx_joint q[4] = {a, b, c, d};

	for (int i = 0; i < 4; i++) {
		if (!has(k, q[i]))
			return RX_OK;
		m[0] += k->j[q[i]][0] / 4;
		m[1] += k->j[q[i]][1] / 4;
	}
	for (int i = 0; i < 4; i++)
		lerp(m, k->j[q[i]], s, p[i]);
	return rx_cv_fill_poly(k->ctx, k->lab, (const double(*)[2])p, 4, &v);
}

static enum rx_status head(struct seeds *k)
{
	double c[2], n[2];
	enum rx_status st;
	uint8_t v = RX_CV_GC_BGD;

	if (!has(k, RX_JOINT_SPINE_SHOULDER))
		return RX_OK;
	c[0] = k->j[RX_JOINT_SPINE_SHOULDER][0];
	c[1] = k->j[RX_JOINT_SPINE_SHOULDER][1] - 0.55 * k->sw;
	st = rx_cv_circle(k->ctx, k->lab, c, 0.22 * k->sw, 1, &v);
	/* The neck, down to just above the neckline. */
	n[0] = c[0];
	n[1] = k->j[RX_JOINT_SPINE_SHOULDER][1] - 0.2 * k->sw;
	if (st == RX_OK)
		st = rx_cv_line(k->ctx, k->lab, c, n, to_int(0.14 * k->sw + 1.5, 1, 32767), &v);
	return st;
}

static enum rx_status seed_top(struct seeds *k, int longsleeve)
{
	const uint8_t PF = RX_CV_GC_PR_FGD, F = RX_CV_GC_FGD, B = RX_CV_GC_BGD;
	enum rx_status st = RX_OK;
	const enum rx_joint sh[2] = {RX_JOINT_SHOULDER_LEFT, RX_JOINT_SHOULDER_RIGHT};
	const enum rx_joint el[2] = {RX_JOINT_ELBOW_LEFT, RX_JOINT_ELBOW_RIGHT};
	const enum rx_joint wr[2] = {RX_JOINT_WRIST_LEFT, RX_JOINT_WRIST_RIGHT};
	const enum rx_joint hip[2] = {RX_JOINT_HIP_LEFT, RX_JOINT_HIP_RIGHT};
	const enum rx_joint kn[2] = {RX_JOINT_KNEE_LEFT, RX_JOINT_KNEE_RIGHT};

	st = quad(k, sh[0], sh[1], hip[1], hip[0], 1.0, PF);
	if (st == RX_OK)
		st = quad(k, sh[0], sh[1], hip[1], hip[0], 0.6, F);
	for (int s = 0; s < 2 && st == RX_OK; s++) {
		if (longsleeve) {
			st = limb(k, sh[s], el[s], 0, 1, 0.25, PF);
			if (st == RX_OK)
				st = limb(k, el[s], wr[s], 0, 0.4, 0.2, PF);
			if (st == RX_OK)
				st = limb(k, sh[s], el[s], 0.15, 0.8, 0.08, F);
		} else {
			st = limb(k, sh[s], el[s], 0, 0.35, 0.25, PF);
			if (st == RX_OK)
				st = limb(k, el[s], wr[s], 0.15, 1, 0.12, B);
		}
		if (st == RX_OK)
			st = limb(k, el[s], wr[s], 1.1, 1.8, 0.14, B);
		if (st == RX_OK)
			st = limb(k, hip[s], kn[s], 0.4, 1.6, 0.2, B);
	}
	return st;
}

static enum rx_status seed_pants(struct seeds *k)
{
	const uint8_t PF = RX_CV_GC_PR_FGD, F = RX_CV_GC_FGD, B = RX_CV_GC_BGD;
	enum rx_status st = RX_OK;
	const enum rx_joint sh[2] = {RX_JOINT_SHOULDER_LEFT, RX_JOINT_SHOULDER_RIGHT};
	const enum rx_joint el[2] = {RX_JOINT_ELBOW_LEFT, RX_JOINT_ELBOW_RIGHT};
	const enum rx_joint wr[2] = {RX_JOINT_WRIST_LEFT, RX_JOINT_WRIST_RIGHT};
	const enum rx_joint hip[2] = {RX_JOINT_HIP_LEFT, RX_JOINT_HIP_RIGHT};
	const enum rx_joint kn[2] = {RX_JOINT_KNEE_LEFT, RX_JOINT_KNEE_RIGHT};

	st = quad(k, hip[0], hip[1], kn[1], kn[0], 1.0, PF);
	for (int s = 0; s < 2 && st == RX_OK; s++) {
		st = limb(k, hip[s], kn[s], 0, 1.9, 0.3, PF);
		if (st == RX_OK)
			st = limb(k, hip[s], kn[s], 0.1, 1.6, 0.1, F);
		/* The chest down to half way to the hips is the other garment. */
		if (st == RX_OK)
			st = limb(k, sh[s], hip[s], 0.1, 0.45, 0.3, B);
		if (st == RX_OK)
			st = limb(k, sh[s], el[s], 0.2, 1, 0.15, B);
		if (st == RX_OK)
			st = limb(k, el[s], wr[s], 0, 1, 0.12, B);
		if (st == RX_OK)
			st = limb(k, el[s], wr[s], 1.1, 1.8, 0.14, B);
	}
	return st;
}

static int cmp_u16(const void *a, const void *b)
{
	uint16_t x = *(const uint16_t *)a, y = *(const uint16_t *)b;
	return x < y ? -1 : x > y;
}

/* The q-quantile of the valid depths in a box (0 when there are none). */
static enum rx_status depth_quantile(struct rx_ctx *ctx, const struct rx_image *d, int x0, int y0,
                                     int x1, int y1, double q, double *out)
{
	uint16_t *v;
	size_t n = 0;

	*out = 0;
	x0 = x0 < 0 ? 0 : x0;
	y0 = y0 < 0 ? 0 : y0;
	x1 = x1 > d->width ? d->width : x1;
	y1 = y1 > d->height ? d->height : y1;
	if (x1 <= x0 || y1 <= y0)
		return RX_OK;
	v = rx_alloc_array((size_t)(x1 - x0) * (size_t)(y1 - y0), sizeof(*v));
	if (!v)
		return rx_error(ctx, RX_ERR_NOMEM, "scene seeds: out of memory");
	for (int y = y0; y < y1; y++)
		for (int x = x0; x < x1; x++)
			if (*rx_image_u16(d, x, y))
				v[n++] = *rx_image_u16(d, x, y);
	if (n) {
		qsort(v, n, sizeof(*v), cmp_u16);
		*out = v[(size_t)(q * (double)(n - 1))];
	}
	free(v);
	return RX_OK;
}

/* The arms of the body model: on each side, the body pixel farthest from
 * the shoulder, outside the legs and above the fingertips' lowest reach
 * (0.62 H below the top of the head; the floor is lower), is the hand's tip.
 * The wrist is 0.09 H back towards the shoulder and the elbow 0.56 of the
 * way from shoulder to wrist (upper arm 0.186 H, forearm 0.146 H). */
static void arms(const struct rx_scene *s, double z_mm, double hp, double ytop, double cx,
                 struct seeds *k)
{
	const struct rx_image *d = &s->depth;
	double unit_mm = s->depth_unit_m * 1000.0;

	for (int l = 0; l < 2; l++) {
		enum rx_joint sh = l ? RX_JOINT_SHOULDER_RIGHT : RX_JOINT_SHOULDER_LEFT;
		enum rx_joint el = l ? RX_JOINT_ELBOW_RIGHT : RX_JOINT_ELBOW_LEFT;
		enum rx_joint wr = l ? RX_JOINT_WRIST_RIGHT : RX_JOINT_WRIST_LEFT;
		const double *a = k->j[sh];
		double best = 0, tip[2] = {0, 0}, len;
		int y1 = to_int(ytop + 0.7 * hp, -1, d->height - 1);

		for (int y = to_int(a[1], 0, d->height); y <= y1; y++)
			for (int x = 0; x < d->width; x++) {
				double z = *rx_image_u16(d, x, y) * unit_mm, r;
				if ((l ? x > cx - 0.14 * hp : x < cx + 0.14 * hp) || z <= 0 ||
				    fabs(z - z_mm) > BEHIND_MM)
					continue;
				r = hypot(x - a[0], y - a[1]);
				if (r > best) {
					best = r;
					tip[0] = x;
					tip[1] = y;
				}
			}
		len = best - 0.09 * hp;
		if (best < 0.25 * hp)
			continue;
		k->j[wr][0] = a[0] + (tip[0] - a[0]) * len / best;
		k->j[wr][1] = a[1] + (tip[1] - a[1]) * len / best;
		lerp(a, k->j[wr], 0.56, k->j[el]);
		k->have |= 1u << el | 1u << wr;
	}
}

/* Fits joints to the depth silhouette when the scene has none: the body is
 * what is near the body depth; its top is the top of the head; the scale is
 * metric (depth and fy) for a person of 1.75 m, and the joints sit at
 * anthropometric fractions of the height (Drillis and Contini: shoulder
 * 0.818 H, hip 0.530 H, knee 0.285 H; shoulder width 0.259 H). */
static void body_model(const struct rx_scene *s, double z_mm, struct seeds *k)
{
	const struct rx_image *d = &s->depth;
	double unit_mm = s->depth_unit_m * 1000.0;
	double hp = 1.75 * s->intrinsics.fy / (z_mm / 1000.0 + 0.1);
	int top = -1, xa = s->width / 3, xb = s->width - s->width / 3;
	double sx = 0, n = 0, cx, ytop;

	for (int y = 0; y < d->height && top < 0; y++)
		for (int x = xa; x < xb; x++) {
			double z = *rx_image_u16(d, x, y) * unit_mm;
			if (z > 0 && fabs(z - z_mm) < BEHIND_MM) {
				top = y;
				break;
			}
		}
	if (top < 0)
		top = 0;
	for (int y = top; y < top + 0.08 * hp && y < d->height; y++)
		for (int x = xa; x < xb; x++) {
			double z = *rx_image_u16(d, x, y) * unit_mm;
			if (z > 0 && fabs(z - z_mm) < BEHIND_MM) {
				sx += x;
				n++;
			}
		}
	cx = n > 0 ? sx / n : s->width / 2.0;
	ytop = top;
	k->j[RX_JOINT_SPINE_SHOULDER][0] = cx;
	k->j[RX_JOINT_SPINE_SHOULDER][1] = ytop + 0.17 * hp;
	for (int side = -1; side <= 1; side += 2) {
		int l = side < 0;
		k->j[l ? RX_JOINT_SHOULDER_RIGHT : RX_JOINT_SHOULDER_LEFT][0] =
		        cx + side * 0.13 * hp;
		k->j[l ? RX_JOINT_SHOULDER_RIGHT : RX_JOINT_SHOULDER_LEFT][1] = ytop + 0.182 * hp;
		k->j[l ? RX_JOINT_HIP_RIGHT : RX_JOINT_HIP_LEFT][0] = cx + side * 0.065 * hp;
		k->j[l ? RX_JOINT_HIP_RIGHT : RX_JOINT_HIP_LEFT][1] = ytop + 0.47 * hp;
		k->j[l ? RX_JOINT_KNEE_RIGHT : RX_JOINT_KNEE_LEFT][0] = cx + side * 0.07 * hp;
		k->j[l ? RX_JOINT_KNEE_RIGHT : RX_JOINT_KNEE_LEFT][1] = ytop + 0.715 * hp;
	}
	k->j[RX_JOINT_SPINE_BASE][0] = cx;
	k->j[RX_JOINT_SPINE_BASE][1] = ytop + 0.47 * hp;
	k->have = 1u << RX_JOINT_SPINE_SHOULDER | 1u << RX_JOINT_SHOULDER_LEFT |
	          1u << RX_JOINT_SHOULDER_RIGHT | 1u << RX_JOINT_SPINE_BASE |
	          1u << RX_JOINT_HIP_LEFT | 1u << RX_JOINT_HIP_RIGHT | 1u << RX_JOINT_KNEE_LEFT |
	          1u << RX_JOINT_KNEE_RIGHT;
	arms(s, z_mm, hp, ytop, cx, k);
}

/* Joints the seeds of each garment type cannot do without. */
static uint32_t needed(enum rx_garment_type t)
{
	if (t == RX_GARMENT_PANTS)
		return 1u << RX_JOINT_HIP_LEFT | 1u << RX_JOINT_HIP_RIGHT |
		       1u << RX_JOINT_KNEE_LEFT | 1u << RX_JOINT_KNEE_RIGHT;
	return 1u << RX_JOINT_SHOULDER_LEFT | 1u << RX_JOINT_SHOULDER_RIGHT |
	       1u << RX_JOINT_HIP_LEFT | 1u << RX_JOINT_HIP_RIGHT;
}

static size_t count_fg(const struct rx_image *lab)
{
	size_t n = 0, all = (size_t)lab->width * (size_t)lab->height;
	for (size_t i = 0; i < all; i++) {
		uint8_t v = ((const uint8_t *)lab->data)[i];
		n += v == RX_CV_GC_FGD || v == RX_CV_GC_PR_FGD;
	}
	return n;
}

/* Probable background farther than margin from the box of every seed drawn
 * (garment, sleeves, head, hands, legs) becomes certain: the garment lies in
 * that box, and GrabCut, which works on the box of uncertain pixels, then has
 * a body-sized problem instead of the whole frame. Trousers reach the feet,
 * wherever the seeds stop: open_below keeps the box open at the bottom. */
static void outside_is_background(struct rx_image *lab, int margin, int open_below)
{
	int x0 = lab->width, y0 = lab->height, x1 = -1, y1 = -1;

	for (int y = 0; y < lab->height; y++)
		for (int x = 0; x < lab->width; x++)
			if (*rx_image_u8(lab, x, y) != RX_CV_GC_PR_BGD) {
				x0 = x < x0 ? x : x0;
				x1 = x > x1 ? x : x1;
				y0 = y < y0 ? y : y0;
				y1 = y > y1 ? y : y1;
			}
	if (x1 < 0)
		return;
	x0 -= margin;
	y0 -= margin;
	x1 += margin;
	y1 = open_below ? lab->height : y1 + margin;
	for (int y = 0; y < lab->height; y++)
		for (int x = 0; x < lab->width; x++)
			if ((x < x0 || x > x1 || y < y0 || y > y1) &&
			    *rx_image_u8(lab, x, y) == RX_CV_GC_PR_BGD)
				*rx_image_u8(lab, x, y) = RX_CV_GC_BGD;
}

static size_t count_far(const struct rx_image *lab)
{
	size_t n = 0, all = (size_t)lab->width * (size_t)lab->height;
	for (size_t i = 0; i < all; i++)
		n += ((const uint8_t *)lab->data)[i] == RX_SEGMENT_FAR;
	return n;
}

/* A frame pre-masked to the person (depth and colour set to 0 round it, as
 * many RGB-D data sets ship frames) has no wall behind the body to tell it
 * apart: there the readings that are missing are the background. Missing
 * depth reached from the frame border through missing depth is certain
 * background when it is over PREMASK_SHARE of the frame; a sensor's own
 * holes (dark cloth, the shadow beside an arm) are a few per cent of a
 * frame and, inside the body, not reached from the border at all. */
#define PREMASK_SHARE 0.2

static enum rx_status premasked(struct rx_ctx *ctx, const struct rx_scene *s, struct rx_image *lab,
                                int *is)
{
	const int w = s->width, h = s->height;
	size_t n = (size_t)w * (size_t)h, zeros = 0, head = 0, tail = 0;
	uint32_t *q;

	*is = 0;
	for (size_t i = 0; i < n; i++)
		zeros += ((const uint16_t *)s->depth.data)[i] == 0;
	if ((double)zeros < PREMASK_SHARE * (double)n)
		return RX_OK;
	if (!(q = rx_alloc_array(n, sizeof(*q))))
		return rx_error(ctx, RX_ERR_NOMEM, "scene seeds: out of memory");
	/* Breadth-first from the border; a pixel is marked when queued. */
	for (int y = 0; y < h; y++)
		for (int x = 0; x < w; x++)
			if ((x == 0 || y == 0 || x == w - 1 || y == h - 1) &&
			    *rx_image_u16(&s->depth, x, y) == 0) {
				*rx_image_u8(lab, x, y) = RX_SEGMENT_FAR;
				q[tail++] = (uint32_t)((size_t)y * (size_t)w + (size_t)x);
			}
	while (head < tail) {
		int x = (int)(q[head] % (uint32_t)w), y = (int)(q[head] / (uint32_t)w);
		static const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
		head++;
		for (int k = 0; k < 4; k++) {
			int u = x + dx[k], v = y + dy[k];
			if (u < 0 || v < 0 || u >= w || v >= h || *rx_image_u16(&s->depth, u, v) ||
			    *rx_image_u8(lab, u, v) == RX_SEGMENT_FAR)
				continue;
			*rx_image_u8(lab, u, v) = RX_SEGMENT_FAR;
			q[tail++] = (uint32_t)((size_t)v * (size_t)w + (size_t)u);
		}
	}
	free(q);
	*is = 1;
	return RX_OK;
}

/* Body depth: from the torso joints when there are joints, else the nearer
 * part of the middle of the frame (the body covers about a third of it; the
 * wall behind is farther, the floor is lower). */
static enum rx_status body_depth(struct rx_ctx *ctx, const struct rx_scene *s,
                                 const struct seeds *k, int joints, double *z_mm)
{
	const double *a = k->j[RX_JOINT_SHOULDER_LEFT], *b = k->j[RX_JOINT_HIP_RIGHT];
	double unit_mm = s->depth_unit_m * 1000.0, z = 0;
	enum rx_status st = RX_OK;

	if (joints) {
		int x0 = to_int(fmin(a[0], b[0]), -1, s->width + 1);
		int x1 = to_int(fmax(a[0], b[0]) + 1, -1, s->width + 1);
		int y0 = to_int(fmin(a[1], b[1]), -1, s->height + 1);
		int y1 = to_int(fmax(a[1], b[1]) + 1, -1, s->height + 1);
		st = depth_quantile(ctx, &s->depth, x0, y0, x1, y1, 0.5, &z);
	}
	if (st == RX_OK && z == 0)
		st = depth_quantile(ctx, &s->depth, s->width * 3 / 10, s->height * 15 / 100,
		                    s->width * 7 / 10, s->height * 65 / 100, 0.2, &z);
	if (st == RX_OK && z == 0)
		return rx_error(ctx, RX_ERR_FORMAT,
		                "scene: no depth readings in the middle of the frame");
	*z_mm = z * unit_mm;
	return st;
}

enum rx_status rx_segment_seed_scene(struct rx_ctx *ctx, const struct rx_scene *s, int use_joints,
                                     struct rx_image *labels, enum rx_segment_seed *seed,
                                     int *fallback)
{
	struct seeds k;
	uint32_t need = needed(s->garment_type);
	int joints = use_joints && (s->joints_present & need) == need;
	double z_body = 0, unit_mm = s->depth_unit_m * 1000.0;
	enum rx_status st;
	size_t n = (size_t)s->width * (size_t)s->height;
	int side = s->width > s->height ? s->width : s->height;

	memset(&k, 0, sizeof(k));
	k.ctx = ctx;
	k.lab = labels;
	*fallback = 0;
	memcpy(k.j, s->joints, sizeof(k.j));
	k.have = s->joints_present;
	for (int attempt = 0; attempt < 2; attempt++) {
		int pre = 0;
		st = body_depth(ctx, s, &k, joints, &z_body);
		if (st != RX_OK)
			return st;
		if (!joints)
			body_model(s, z_body, &k);
		k.sw = hypot(k.j[RX_JOINT_SHOULDER_LEFT][0] - k.j[RX_JOINT_SHOULDER_RIGHT][0],
		             k.j[RX_JOINT_SHOULDER_LEFT][1] - k.j[RX_JOINT_SHOULDER_RIGHT][1]);
		if (!has(&k, RX_JOINT_SHOULDER_LEFT) || !has(&k, RX_JOINT_SHOULDER_RIGHT) ||
		    k.sw < 4)
			k.sw = 1.5 * hypot(k.j[RX_JOINT_HIP_LEFT][0] - k.j[RX_JOINT_HIP_RIGHT][0],
			                   k.j[RX_JOINT_HIP_LEFT][1] - k.j[RX_JOINT_HIP_RIGHT][1]);
		/* A skeleton wider than twice the frame is not this person's. */
		if (joints && !(k.sw <= 2.0 * side)) {
			joints = 0;
			*fallback = 1;
			continue;
		}
		memset(labels->data, RX_CV_GC_PR_BGD, n);
		st = head(&k);
		if (st == RX_OK)
			st = s->garment_type == RX_GARMENT_PANTS
			             ? seed_pants(&k)
			             : seed_top(&k, s->garment_type == RX_GARMENT_LONGSLEEVE);
		if (st != RX_OK)
			return st;
		outside_is_background(labels, to_int(0.35 * k.sw + 0.5, 0, 2 * side),
		                      s->garment_type == RX_GARMENT_PANTS);
		/* Depth has the last word: far behind or well in front of the
		 * body is background whatever the joints say. */
		for (int y = 0; y < s->height; y++)
			for (int x = 0; x < s->width; x++) {
				double z = *rx_image_u16(&s->depth, x, y) * unit_mm;
				if (z > 0 && (z > z_body + BEHIND_MM || z < z_body - FRONT_MM))
					*rx_image_u8(labels, x, y) = RX_SEGMENT_FAR;
			}
		if ((st = premasked(ctx, s, labels, &pre)) != RX_OK)
			return st;
		/* Without joints the body is only a body if something is behind
		 * it: a frame all at one depth (a wall, a close-up) has no figure. */
		if (!joints && !pre && count_far(labels) < n / 20)
			return rx_error(
			        ctx, RX_ERR_FORMAT,
			        "scene: no person in front of a background (under 5%% of the "
			        "frame is behind the body depth)");
		if (count_fg(labels) >= MIN_SEED_PX)
			break;
		if (!joints)
			return rx_error(ctx, RX_ERR_FORMAT,
			                "scene: no body found in front of the background");
		/* Joints that seed nothing (outside the frame, on the wall): the
		 * documented fallback is the depth body model. */
		joints = 0;
		*fallback = 1;
	}
	*seed = joints ? RX_SEGMENT_SEED_JOINTS : RX_SEGMENT_SEED_DEPTH;
	if (use_joints && s->joints_present && !joints)
		*fallback = 1;
	return RX_OK;
}
