/* Putting the flat garment on the body without stretching it.
 *
 * Torso and pelvis panels: each horizontal level of the flat garment wraps a
 * cross-section of the body by arc length, so horizontal lengths are kept
 * exactly; the cloth the body does not need (ease) goes into folds, whose
 * amplitude is solved per level so that the side seam lands on the side of
 * the body. Vertically the panel hangs straight from the shoulders, over a
 * dome parametrised by arc length too. Sleeves and trouser legs wrap tubes
 * round the limb axes, again by arc length (tube radius = flat width / pi).
 * Where a panel meets a tube, the two positions blend over a narrow band,
 * so the worn surface is continuous. */
#include <string.h>

#include "synth/synth_impl.h"

void sx_drape_init(struct sx_drape *d, const struct sx_body *b, const struct sx_flat *f,
                   double fold_scale, struct rx_rng *rng)
{
	double k = b->k;

	memset(d, 0, sizeof(*d));
	d->b = b;
	d->f = f;
	d->pants = f->type == RX_GARMENT_PANTS;
	d->fold_max = 0.016 * k * fold_scale;
	d->fold_k = rx_rng_range(rng, 9, 13);
	d->fold_phase = rx_rng_range(rng, 0, 2 * SX_PI);
	if (d->pants) {
		d->ag = b->a_hip + 0.012 * k;
		d->bg = b->b_hip + 0.012 * k;
		d->h_top = b->h_hip + 0.12 * k;
		/* Leg tubes start on the leg axis at the height of the crotch. */
		d->limb_off = b->h_hip - (d->h_top - f->crotch_y);
		d->blend = 0.07 * k;
	} else {
		d->ag = fmax(b->a_chest, b->a_hip) + 0.012 * k;
		d->bg = fmax(b->b_chest, b->b_hip) + 0.012 * k;
		d->h_top = b->h_shoulder + 0.045 * k;
		/* The tube proper (past the blend band) starts at the shoulder joint,
		 * so the sleeve cap covers the top of the arm. */
		d->blend = 0.05 * k;
		d->limb_off = -d->blend;
	}
	d->dome_rv = 0.10 * k;
	/* Arc length of the dome's profile: a quarter ellipse from the top of the
	 * shoulder (mid-plane) forward and down to the front. */
	d->dome_s[0] = 0;
	for (int i = 1; i <= 64; i++) {
		double t0 = (i - 1) * (SX_PI / 2) / 64, t1 = i * (SX_PI / 2) / 64;
		double dz = d->bg * (sin(t1) - sin(t0));
		double dh = d->dome_rv * (cos(t0) - cos(t1));
		d->dome_s[i] = d->dome_s[i - 1] + sqrt(dz * dz + dh * dh);
	}
	d->dome_len = d->pants ? 0 : d->dome_s[64];
}

/* Fold offset at cross-section angle theta of a level: two waves of
 * different length under a slowly varying envelope, so folds are irregular
 * and drift a little with height, as hanging cloth does. */
static double fold(const struct sx_drape *d, double amp, double y, double theta)
{
	double yk = y / (0.3 * d->b->k);
	double phase = d->fold_phase + 0.5 * sin(yk + d->fold_phase);
	double env = 0.65 + 0.35 * sin(1.7 * theta + 0.8 * yk + 2 * d->fold_phase);
	/* Outward only: cloth does not sink into the body under it. */
	return amp * env *
	       (1 + 0.7 * sin(d->fold_k * theta + phase) +
	        0.3 * sin(1.6 * d->fold_k * theta - 1.3 * phase)) /
	       2;
}

static sx_v3 section_point(const struct sx_drape *d, const struct sx_row *r, double theta)
{
	double df = fold(d, r->amp, r->y, theta);
	double bz = fmax(d->bg * r->front, 0.004);

	return sx_at(d->b, (d->ag + df) * sin(theta), r->h, d->b->zc - (bz + df) * cos(theta));
}

static void row_table(const struct sx_drape *d, struct sx_row *r)
{
	for (int side = 0; side < 2; side++) {
		double sg = side == 0 ? 1 : -1;
		sx_v3 prev = section_point(d, r, 0);
		r->s[side][0] = 0;
		for (int i = 1; i < SX_ROW_N; i++) {
			sx_v3 p = section_point(d, r, sg * SX_PI * i / (SX_ROW_N - 1));
			r->s[side][i] = r->s[side][i - 1] + v3_len(v3_sub(p, prev));
			prev = p;
		}
	}
}

/* Half-width of the flat panel at level y (where the side seam is). */
static double panel_half_width(const struct sx_drape *d, double y)
{
	const struct sx_flat *f = d->f;

	if (!d->pants)
		return f->W / 2;
	if (y <= 0)
		return f->waist_w / 2;
	if (y >= f->crotch_y)
		return f->W / 2;
	return f->waist_w / 2 + (f->W - f->waist_w) / 2 * sqrt(y / f->crotch_y);
}

static const struct sx_row *row_get(struct sx_drape *d, double y)
{
	struct sx_row *r;
	double lo = 0, hi, half;

	for (int i = 0; i < 2; i++)
		if (d->cache[i].valid && d->cache[i].y == y)
			return &d->cache[i];
	r = &d->cache[d->cache_next];
	d->cache_next ^= 1;
	r->y = y;
	r->valid = 1;
	if (!d->pants && y < d->dome_len) {
		/* Invert the dome's arc length. */
		int i = 0;
		double t;
		while (i < 63 && d->dome_s[i + 1] < y)
			i++;
		t = (i + (y - d->dome_s[i]) / (d->dome_s[i + 1] - d->dome_s[i])) * (SX_PI / 2) / 64;
		r->front = sin(t);
		r->h = d->h_top - d->dome_rv * (1 - cos(t));
	} else {
		r->front = 1;
		r->h = d->h_top - (d->pants ? 0 : d->dome_rv) - (y - d->dome_len);
	}
	/* Solve the fold amplitude so the quarter section is as long as the flat
	 * half-width (bisection; length grows with amplitude). */
	half = panel_half_width(d, y);
	/* Cloth lies taut over the shoulders; folds grow below them. */
	hi = d->fold_max * (d->pants ? 1 : sx_smoothstep((y - 0.04 * d->b->k) / (0.16 * d->b->k)));
	r->amp = 0;
	row_table(d, r);
	if (r->s[0][(SX_ROW_N - 1) / 2] < half && hi > 0) {
		r->amp = hi;
		row_table(d, r);
		if (r->s[0][(SX_ROW_N - 1) / 2] > half) {
			for (int it = 0; it < 14; it++) {
				r->amp = 0.5 * (lo + hi);
				row_table(d, r);
				if (r->s[0][(SX_ROW_N - 1) / 2] < half)
					lo = r->amp;
				else
					hi = r->amp;
			}
		}
	}
	return r;
}

static sx_v3 panel_point(struct sx_drape *d, double x, double y)
{
	const struct sx_row *r = row_get(d, y);
	int side = x >= 0 ? 0 : 1;
	const double *s = r->s[side];
	double ax = fabs(x), theta;
	int lo = 0, hi = SX_ROW_N - 1;

	if (ax >= s[SX_ROW_N - 1]) {
		theta = SX_PI;
	} else {
		while (hi - lo > 1) {
			int m = (lo + hi) / 2;
			if (s[m] <= ax)
				lo = m;
			else
				hi = m;
		}
		theta = (lo + (ax - s[lo]) / (s[hi] - s[lo])) * SX_PI / (SX_ROW_N - 1);
	}
	return section_point(d, r, side == 0 ? theta : -theta);
}

/* A tube of half-circumference w (so radius w / pi) round a limb axis:
 * a = arc length along the axis from limb_off, c = arc length round the
 * tube from its front line, positive towards the body. */
static sx_v3 tube_point(const struct sx_drape *d, const struct sx_axis *ax, double sg, double a,
                        double c, double w)
{
	sx_v3 pos, dir, perp;
	double r = w / SX_PI, th = SX_PI * c / w;

	sx_axis_eval(ax, d->limb_off + a, &pos, &dir);
	perp = v3_scale(v3_cross(v3(0, 0, 1), dir), sg);
	perp = v3_norm(v3(perp.x, perp.y, 0));
	return v3_add(pos, v3(perp.x * r * sin(th), perp.y * r * sin(th), -r * cos(th)));
}

static sx_v3 top_point(struct sx_drape *d, double x, double y)
{
	const struct sx_sleeve *s = &d->f->sleeve;
	int side = x >= 0 ? SX_RIGHT : SX_LEFT;
	double sg = side == SX_RIGHT ? 1 : -1, q[2] = {fabs(x), y};
	double a = (q[0] - s->ps[0]) * s->u[0] + (q[1] - s->ps[1]) * s->u[1];
	double c = (q[0] - s->ps[0]) * s->n[0] + (q[1] - s->ps[1]) * s->n[1] - s->w0 / 2;
	double w = s->w0 + (s->w1 - s->w0) * sx_clamp(a / s->len, 0, 1);
	/* The band straddles the armhole, so the panel's edge is drawn forward
	 * onto the front of the sleeve instead of running round to the side of
	 * the body first; only within the sleeve's width (c). */
	double edge = 0.03 * d->b->k;
	double wt = sx_smoothstep((a + d->blend) / (2 * d->blend)) *
	            (1 - sx_smoothstep((c - w / 2) / s->inner_edge)) *
	            (1 - sx_smoothstep((-c - w / 2) / edge));
	sx_v3 panel = panel_point(d, x, y);

	if (wt <= 0)
		return panel;
	return v3_lerp(panel, tube_point(d, &d->b->arm[side], sg, a, c, w), wt);
}

static sx_v3 pants_point(struct sx_drape *d, double x, double y)
{
	const struct sx_flat *f = d->f;
	int side = x >= 0 ? SX_RIGHT : SX_LEFT;
	double sg = side == SX_RIGHT ? 1 : -1, q[2] = {fabs(x) - f->leg_top[0], y - f->leg_top[1]};
	double a = q[0] * f->leg_u[0] + q[1] * f->leg_u[1];
	double c = q[0] * f->leg_n[0] + q[1] * f->leg_n[1];
	double w = f->leg_w0 + (f->leg_w1 - f->leg_w0) * sx_clamp(a / f->leg_len, 0, 1);
	double wt = sx_smoothstep((y - (f->crotch_y - d->blend)) / d->blend);

	if (wt <= 0)
		return panel_point(d, x, y);
	if (wt >= 1)
		return tube_point(d, &d->b->leg[side], sg, a, c, w);
	return v3_lerp(panel_point(d, x, fmin(y, f->crotch_y)),
	               tube_point(d, &d->b->leg[side], sg, a, c, w), wt);
}

sx_v3 sx_drape_point(struct sx_drape *d, double x, double y)
{
	return d->pants ? pants_point(d, x, y) : top_point(d, x, y);
}
