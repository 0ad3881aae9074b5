/* Where a sleeve joins the torso on the flat photo (issue 15): the hinge
 * the worn sleeve turns about. A flat top lies with its sleeves at one angle
 * (35-58 degrees below the horizontal on a t-shirt's photo, spread, hanging
 * beside the body), the wearer's arms hang at another, and the cloth takes
 * the turn at the armhole: a crease under the arm, hidden from the camera,
 * and a stretch over the shoulder. The worn mesh flattened as rigidly as
 * possible keeps the worn angle, so a rigid refinement held to the flat
 * outline has to bend torso and sleeve alike (measured: shoulders 13 px,
 * sleeves 8 px off on t-shirts). Left free to shear in a band along the
 * armhole, the sleeve turns there instead.
 * On the photo's mask the armhole runs from the underarm notch (a deep
 * convexity defect beside the body, not the neckline's at the centre nor a
 * crotch's) across the sleeve's root: perpendicular to the sleeve's inner
 * edge, up to the outline at the shoulder. A photo without such a notch
 * (sleeves laid along the torso) gets no hinge: there the turn is small.
 * Real photos have notches elsewhere too (a flared cuff, a ruffle, a sleeve
 * bulging beside the body): the notch must be in the upper part and the
 * hinge must end at a shoulder: high, and not in towards the neckline
 * (checked on the shared photos). */
#include <math.h>
#include <string.h>

#include "core/cvwrap.h"
#include "pipeline/map_impl.h"

#define HINGE_MIN_DEPTH 0.04 /* of the garment's height: a notch, not a wrinkle of the mask */
#define HINGE_MIN_SIDE  0.12 /* of its width off the centre line: not the neckline */
#define HINGE_EDGE_ARC  0.05 /* of its height along the sleeve's inner edge: its direction */
#define HINGE_MAX_LEN   0.45 /* of its height: the armhole is shorter than this */
#define HINGE_NOTCH_Y   0.6  /* of its height from the top: an underarm, not a cuff's or hem's */
#define HINGE_TOP_Y     0.25 /* the far end this high: a shoulder, not across a hanging sleeve */
#define HINGE_END_IN    0.8  /* the far end off the centre line at least this much of the notch */
#define HINGE_DEFECTS   16

static int mask_on(const struct rx_image *m, double x, double y)
{
	long ix = lround(x), iy = lround(y);

	return ix >= 0 && iy >= 0 && ix < m->width && iy < m->height &&
	       ((const uint8_t *)m->data)[(size_t)iy * m->width + ix] != 0;
}

/* The contour point arc length `arc` away from index i, walking by dir. */
static size_t walk(const struct rx_segment_contour *c, size_t i, int dir, double arc)
{
	double run = 0;
	size_t k = i;

	for (size_t step = 0; step + 1 < c->n && run < arc; step++) {
		size_t nk = dir > 0 ? (k + 1) % c->n : (k + c->n - 1) % c->n;
		run += hypot(c->pts[nk][0] - c->pts[k][0], c->pts[nk][1] - c->pts[k][1]);
		k = nk;
	}
	return k;
}

/* From the notch at contour index f: the hinge's far end, marching across the
 * sleeve's root until the mask ends. 0 when it does not look like a sleeve. */
static int across(const struct rx_map_garment *mg, size_t f, double cx, double top, double h,
                  double seg[4])
{
	const struct rx_segment_contour *c = &mg->full;
	const double *p = c->pts[f];
	double side = p[0] < cx ? -1 : 1, d[2], nx, ny, len;
	size_t a = walk(c, f, 1, HINGE_EDGE_ARC * h), b = walk(c, f, -1, HINGE_EDGE_ARC * h);
	/* the sleeve's inner edge leaves the notch outwards, the torso's side
	 * down: the neighbour farther out is the sleeve's */
	size_t e = (c->pts[a][0] - cx) * side > (c->pts[b][0] - cx) * side ? a : b;

	d[0] = c->pts[e][0] - p[0];
	d[1] = c->pts[e][1] - p[1];
	len = hypot(d[0], d[1]);
	if (!(len > 0))
		return 0;
	/* of the two perpendiculars, the one up and out: towards the shoulder */
	nx = -d[1] / len;
	ny = d[0] / len;
	if (nx * side - ny < 0) {
		nx = -nx;
		ny = -ny;
	}
	for (double t = 1; t < HINGE_MAX_LEN * h; t += 1)
		if (!mask_on(&mg->mask, p[0] + nx * t, p[1] + ny * t)) {
			seg[0] = p[0];
			seg[1] = p[1];
			seg[2] = p[0] + nx * t;
			seg[3] = p[1] + ny * t;
			return t > 2 && seg[3] - top < HINGE_TOP_Y * h &&
			       fabs(seg[2] - cx) >= HINGE_END_IN * fabs(p[0] - cx);
		}
	return 0;
}

enum rx_status rx_map_hinges(struct rx_ctx *ctx, const struct rx_map_garment *mg, double seg[2][4],
                             int *n)
{
	const struct rx_segment_contour *c = &mg->full;
	struct rx_cv_defect d[HINGE_DEFECTS];
	double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY}, cx, w, h;
	int taken[2] = {0, 0};
	size_t nd;
	enum rx_status st;

	*n = 0;
	if (c->n < 4)
		return RX_OK;
	for (size_t i = 0; i < c->n; i++)
		for (int k = 0; k < 2; k++) {
			lo[k] = fmin(lo[k], c->pts[i][k]);
			hi[k] = fmax(hi[k], c->pts[i][k]);
		}
	w = hi[0] - lo[0];
	h = hi[1] - lo[1];
	cx = (lo[0] + hi[0]) / 2;
	if ((st = rx_cv_convexity_defects(ctx, (const double(*)[2])c->pts, c->n, d, HINGE_DEFECTS,
	                                  &nd)) != RX_OK)
		return st;
	/* deepest first: the deepest notch on each side of the centre line */
	for (size_t i = 0; i < nd && *n < 2; i++) {
		const double *p = c->pts[d[i].far];
		int s = p[0] >= cx;
		if (d[i].far >= c->n || d[i].depth < HINGE_MIN_DEPTH * h ||
		    fabs(p[0] - cx) < HINGE_MIN_SIDE * w || p[1] - lo[1] > HINGE_NOTCH_Y * h ||
		    taken[s])
			continue;
		if (across(mg, d[i].far, cx, lo[1], h, seg[*n])) {
			taken[s] = 1;
			(*n)++;
		}
	}
	return RX_OK;
}
