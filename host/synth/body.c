/* The person: proportions from anthropometric ratios of height, varied by
 * the seed, standing upright facing the camera with the arms held away from
 * the body. */
#include <string.h>

#include "synth/synth_impl.h"

static void axis_build(struct sx_axis *a, sx_v3 start, sx_v3 d1, double len1, sx_v3 d2, double len2)
{
	/* The bend between the two segments is spread over 6 cm so the limb (and
	 * the sleeve around it) has no crease. */
	const double bend = 0.06;
	double total = len1 + len2 + 0.2;

	a->s0 = -0.15;
	a->ds = (total - a->s0) / (SX_AXIS_N - 1);
	a->p[0] = v3_add(start, v3_scale(d1, a->s0));
	for (int i = 0; i < SX_AXIS_N; i++) {
		double s = a->s0 + a->ds * i;
		double t = sx_smoothstep((s - (len1 - bend / 2)) / bend);
		a->d[i] = v3_norm(v3_lerp(d1, d2, t));
		if (i > 0)
			a->p[i] = v3_add(a->p[i - 1],
			                 v3_scale(v3_lerp(a->d[i - 1], a->d[i], 0.5), a->ds));
	}
}

void sx_axis_eval(const struct sx_axis *a, double s, sx_v3 *pos, sx_v3 *dir)
{
	double f = (s - a->s0) / a->ds;
	int i;

	if (f < 0)
		f = 0;
	if (f > SX_AXIS_N - 1.001)
		f = SX_AXIS_N - 1.001;
	i = (int)f;
	f -= i;
	/* Beyond the table the axis continues straight. */
	*pos = v3_lerp(a->p[i], a->p[i + 1], f);
	*dir = v3_norm(v3_lerp(a->d[i], a->d[i + 1], f));
	if (s < a->s0)
		*pos = v3_add(a->p[0], v3_scale(a->d[0], s - a->s0));
}

void sx_torso_size(const struct sx_body *b, double h, double *a, double *bb)
{
	/* Piecewise smooth between hip, waist and chest; constant beyond. */
	if (h <= b->h_hip) {
		*a = b->a_hip;
		*bb = b->b_hip;
	} else if (h <= b->h_waist) {
		double t = sx_smoothstep((h - b->h_hip) / (b->h_waist - b->h_hip));
		*a = b->a_hip + (b->a_waist - b->a_hip) * t;
		*bb = b->b_hip + (b->b_waist - b->b_hip) * t;
	} else if (h <= b->h_chest) {
		double t = sx_smoothstep((h - b->h_waist) / (b->h_chest - b->h_waist));
		*a = b->a_waist + (b->a_chest - b->a_waist) * t;
		*bb = b->b_waist + (b->b_chest - b->b_waist) * t;
	} else {
		*a = b->a_chest;
		*bb = b->b_chest;
	}
}

static void set3(double *c, double r, double g, double b)
{
	c[0] = r;
	c[1] = g;
	c[2] = b;
}

void sx_body_make(struct sx_body *b, const struct rx_synth_params *p)
{
	struct rx_rng r = rx_rng_stream(p->seed, 1);
	double k, build, chest_dev;

	memset(b, 0, sizeof(*b));
	b->H = isnan(p->height_m) ? rx_rng_range(&r, 1.60, 1.90) : p->height_m;
	k = b->k = b->H / 1.75;
	build = rx_rng_range(&r, 0.92, 1.10); /* slim .. broad */
	chest_dev = rx_rng_range(&r, -0.02, 0.02);
	b->cam_h = rx_rng_range(&r, 0.85, 1.10);
	b->x0 = rx_rng_range(&r, -0.08, 0.08);
	b->front = isnan(p->distance_m) ? rx_rng_range(&r, 1.4, 2.2) : p->distance_m;
	b->arm_angle = (isnan(p->arm_angle_deg) ? rx_rng_range(&r, 12, 40) : p->arm_angle_deg) *
	               SX_PI / 180;
	if (p->pose == RX_SYNTH_POSE_VARIED || p->pose == RX_SYNTH_POSE_TURNED) {
		/* Its own stream, so the classic draws above and below stay. */
		struct rx_rng v = rx_rng_stream(p->seed, 21);
		double arm = rx_rng_range(&v, 5, 60);
		if (isnan(p->arm_angle_deg))
			b->arm_angle = arm * SX_PI / 180;
		b->elbow_bend = rx_rng_range(&v, 0, 45) * SX_PI / 180;
		if (p->pose == RX_SYNTH_POSE_TURNED)
			b->turn = rx_rng_range(&v, -25, 25) * SX_PI / 180;
	}
	if (p->frame) {
		/* Recorded sequences sway slowly: 3 cm sideways over 4 s, the arms
		 * 3 degrees over 3 s. */
		double t = p->frame / 30.0;
		b->x0 += 0.03 * sin(2 * SX_PI * t / 4);
		b->arm_angle += 3 * SX_PI / 180 * sin(2 * SX_PI * t / 3);
	}
	b->forearm_angle = b->arm_angle + rx_rng_range(&r, -0.05, 0.30);
	if (p->pose != RX_SYNTH_POSE_CLASSIC)
		b->forearm_angle = b->arm_angle + b->elbow_bend; /* outward: clear of the torso */
	b->leg_angle = rx_rng_range(&r, 0.02, 0.08);

	b->h_shoulder = 0.818 * b->H;
	b->h_chest = 0.72 * b->H;
	b->h_waist = 0.61 * b->H;
	b->h_hip = 0.53 * b->H;
	b->h_knee = 0.285 * b->H;
	b->h_ankle = 0.04 * b->H;
	b->h_neck = b->h_shoulder + 0.035 * k;
	b->h_head = 0.93 * b->H;
	b->a_chest = (0.160 + chest_dev) * k * build;
	b->a_waist = 0.140 * k * build;
	b->a_hip = 0.168 * k * build;
	b->b_chest = 0.112 * k * build;
	b->b_waist = 0.100 * k * build;
	b->b_hip = 0.108 * k * build;
	b->shoulder_x = 0.178 * k * build;
	b->hip_x = 0.088 * k * build;
	b->arm_r0 = 0.050 * k * build;
	b->arm_r1 = 0.040 * k * build;
	b->fore_r1 = 0.028 * k * build;
	b->thigh_r0 = 0.078 * k * build;
	b->thigh_r1 = 0.052 * k * build;
	b->shin_r1 = 0.038 * k * build;
	b->zc = b->front + fmax(b->b_chest, b->b_hip) + 0.012 * k;

	for (int s = 0; s < 2; s++) {
		double sg = s == SX_RIGHT ? 1 : -1;
		sx_v3 d1 = v3(sg * sin(b->arm_angle), cos(b->arm_angle), 0);
		sx_v3 d2 = v3(sg * sin(b->forearm_angle), cos(b->forearm_angle), 0);
		sx_v3 l1 = v3(sg * sin(b->leg_angle), cos(b->leg_angle), 0);
		double upper = 0.186 * b->H, fore = 0.146 * b->H;
		double thigh = b->h_hip - b->h_knee, shin = b->h_knee - b->h_ankle;

		b->shoulder[s] = sx_at(b, sg * b->shoulder_x, b->h_shoulder, b->zc);
		b->elbow[s] = v3_add(b->shoulder[s], v3_scale(d1, upper));
		b->wrist[s] = v3_add(b->elbow[s], v3_scale(d2, fore));
		axis_build(&b->arm[s], b->shoulder[s], d1, upper, d2, fore);
		b->hip[s] = sx_at(b, sg * b->hip_x, b->h_hip, b->zc);
		b->knee[s] = v3_add(b->hip[s], v3_scale(l1, thigh / cos(b->leg_angle)));
		b->ankle[s] = v3_add(b->knee[s], v3_scale(v3(0, 1, 0), shin));
		axis_build(&b->leg[s], b->hip[s], l1, thigh / cos(b->leg_angle), v3(0, 1, 0), shin);
	}
	b->spine_shoulder = sx_at(b, 0, b->h_shoulder + 0.01 * k, b->zc);
	b->spine_base = sx_at(b, 0, b->h_hip + 0.02 * k, b->zc);
	b->head = sx_at(b, 0, b->h_head, b->zc - 0.01 * k);

	{
		/* Skin tones from light to dark; colours of clothes the wearer has on
		 * besides the garment. */
		double t = rx_rng_unit(&r);
		set3(b->skin, 0.93 - 0.55 * t, 0.76 - 0.48 * t, 0.65 - 0.45 * t);
		set3(b->trousers, 0.12, 0.16, 0.28 + 0.1 * rx_rng_unit(&r));
		set3(b->shirt, 0.55 + 0.3 * rx_rng_unit(&r), 0.35, 0.30);
		set3(b->hair, 0.10, 0.07, 0.05);
	}
}
