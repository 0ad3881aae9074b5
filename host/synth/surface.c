/* Parametric surfaces turned into grid meshes, and the body built from them:
 * torso, neck, head, arms and hands, pelvis and legs. The body is drawn in
 * skin and the wearer's other clothes (trousers; for a trousers scene, a
 * plain shirt tucked in). */
#include <stdlib.h>
#include <string.h>

#include "synth/synth_impl.h"

enum rx_status sx_surface_mesh(struct rx_ctx *ctx, sx_surface_fn fn, const void *arg, double s0,
                               double s1, int ns, double t0, double t1, int nt,
                               struct sx_vertex **out)
{
	struct sx_vertex *v = rx_alloc_array((size_t)ns * (size_t)nt, sizeof(*v));
	double ds = (s1 - s0) / (ns - 1), dt = (t1 - t0) / (nt - 1);

	*out = NULL;
	if (!v)
		return rx_error(ctx, RX_ERR_NOMEM, "synth: out of memory for a %dx%d mesh", ns, nt);
	for (int j = 0; j < nt; j++)
		for (int i = 0; i < ns; i++) {
			double s = s0 + ds * i, t = t0 + dt * j;
			struct sx_vertex *o = &v[(size_t)j * ns + i];
			sx_v3 p = fn(arg, s, t);
			sx_v3 ps = v3_sub(fn(arg, s + 0.5 * ds, t), fn(arg, s - 0.5 * ds, t));
			sx_v3 pt = v3_sub(fn(arg, s, t + 0.5 * dt), fn(arg, s, t - 0.5 * dt));
			sx_v3 n = v3_norm(v3_cross(ps, pt));
			o->p[0] = (float)p.x;
			o->p[1] = (float)p.y;
			o->p[2] = (float)p.z;
			o->n[0] = (float)n.x;
			o->n[1] = (float)n.y;
			o->n[2] = (float)n.z;
		}
	*out = v;
	return RX_OK;
}

/* ---- body parts ---- */

struct limb {
	const struct sx_body *b;
	const struct sx_axis *axis;
	double sg;
	double len1, len2; /* segment lengths */
	double r0, r1, r2; /* radius at start, bend, end */
	double cap0, cap1; /* rounded ends over these lengths */
};

static sx_v3 limb_fn(const void *arg, double s, double t)
{
	const struct limb *l = arg;
	sx_v3 pos, dir, perp;
	double r, end = l->len1 + l->len2;

	sx_axis_eval(l->axis, s, &pos, &dir);
	if (s < l->len1)
		r = l->r0 + (l->r1 - l->r0) * sx_clamp(s / l->len1, 0, 1);
	else
		r = l->r1 + (l->r2 - l->r1) * sx_clamp((s - l->len1) / l->len2, 0, 1);
	if (l->cap1 > 0 && s > end - l->cap1) {
		double u = (s - (end - l->cap1)) / l->cap1;
		r *= sqrt(fmax(0, 1 - u * u));
	}
	if (l->cap0 > 0 && s < l->cap0) {
		double u = (l->cap0 - s) / l->cap0;
		r *= sqrt(fmax(0, 1 - u * u));
	}
	perp = v3_norm(v3_scale(v3_cross(v3(0, 0, 1), dir), l->sg));
	return v3_add(pos, v3_add(v3_scale(perp, r * sin(t)), v3(0, 0, -r * cos(t))));
}

struct torso {
	const struct sx_body *b;
	double h0, h1;
	double inflate; /* added to both half-axes, so trousers sit on the skin */
};

static sx_v3 torso_fn(const void *arg, double theta, double h)
{
	const struct torso *tr = arg;
	const struct sx_body *b = tr->b;
	double a, bb, top = b->h_shoulder + 0.03 * b->k;

	sx_torso_size(b, h, &a, &bb);
	a += tr->inflate;
	bb += tr->inflate;
	/* The top closes over the shoulders like the garment's dome. */
	if (h > top - 0.09 * b->k) {
		double u = sx_clamp((h - (top - 0.09 * b->k)) / (0.09 * b->k), 0, 1);
		bb *= sqrt(fmax(0.02, 1 - u * u));
		a *= 1 - 0.1 * u * u;
	}
	return sx_at(b, a * sin(theta), fmin(h, top), b->zc - bb * cos(theta));
}

struct ellipsoid {
	sx_v3 c;
	double rx, ry, rz;
};

static sx_v3 ellipsoid_fn(const void *arg, double lon, double lat)
{
	const struct ellipsoid *e = arg;
	return v3_add(e->c, v3(e->rx * cos(lat) * sin(lon), -e->ry * sin(lat),
	                       -e->rz * cos(lat) * cos(lon)));
}

static enum rx_status draw(struct rx_ctx *ctx, struct sx_frame *fr, sx_surface_fn fn,
                           const void *arg, double s0, double s1, int ns, double t0, double t1,
                           int nt, enum sx_material mat)
{
	struct sx_vertex *v;
	enum rx_status st = sx_surface_mesh(ctx, fn, arg, s0, s1, ns, t0, t1, nt, &v);

	if (st != RX_OK)
		return st;
	sx_raster_grid(fr, v, ns, nt, NULL, mat);
	free(v);
	return RX_OK;
}

static int steps(double len, double step)
{
	int n = (int)ceil(len / step) + 1;
	return n < 4 ? 4 : n;
}

enum rx_status sx_render_body(struct rx_ctx *ctx, struct sx_frame *fr, const struct sx_body *b,
                              int pants)
{
	enum rx_status st;
	double k = b->k, step = 0.006 * k;
	struct torso tr = {b, b->h_hip - 0.10 * k, b->h_shoulder + 0.03 * k, 0};
	struct ellipsoid head = {b->head, 0.078 * k, 0.108 * k, 0.095 * k};
	struct ellipsoid hair = {v3_add(b->head, v3(0, -0.006 * k, 0.006 * k)), 0.082 * k,
	                         0.112 * k, 0.099 * k};
	struct limb neck;

	st = draw(ctx, fr, torso_fn, &tr, -1.2 * SX_PI / 2, 1.2 * SX_PI / 2, 96, tr.h0, tr.h1,
	          steps(tr.h1 - tr.h0, step), SX_MAT_SKIN);
	if (st != RX_OK)
		return st;
	/* Neck: a short vertical limb; its axis is the arm table reused only
	 * for the shape, so build it from the head instead. */
	{
		struct sx_axis *ax = rx_alloc_array(1, sizeof(*ax));
		if (!ax)
			return rx_error(ctx, RX_ERR_NOMEM, "synth: out of memory");
		ax->s0 = 0;
		ax->ds = 0.25 * k / (SX_AXIS_N - 1);
		for (int i = 0; i < SX_AXIS_N; i++) {
			ax->p[i] = v3_add(sx_at(b, 0, b->h_shoulder - 0.03 * k, b->zc + 0.01 * k),
			                  v3(0, -ax->ds * i, 0));
			ax->d[i] = v3(0, -1, 0);
		}
		neck = (struct limb){b,         ax,        1,        0.12 * k, 0.01,
		                     0.055 * k, 0.052 * k, 0.05 * k, 0,        0};
		st = draw(ctx, fr, limb_fn, &neck, 0, 0.13 * k, 24, -SX_PI, SX_PI, 36, SX_MAT_SKIN);
		free(ax);
		if (st != RX_OK)
			return st;
	}
	st = draw(ctx, fr, ellipsoid_fn, &head, -SX_PI, SX_PI, 64, -SX_PI / 2, SX_PI / 2, 48,
	          SX_MAT_SKIN);
	if (st == RX_OK) /* hair: the top and back of the head */
		st = draw(ctx, fr, ellipsoid_fn, &hair, -SX_PI, SX_PI, 64, 0.25, SX_PI / 2, 24,
		          SX_MAT_HAIR);
	for (int s = 0; s < 2 && st == RX_OK; s++) {
		double sg = s == SX_RIGHT ? 1 : -1;
		double upper = 0.186 * b->H, fore = 0.146 * b->H, thigh, shin;
		struct limb arm = {b,         &b->arm[s], sg,         upper, fore,
		                   b->arm_r0, b->arm_r1,  b->fore_r1, 0,     0};
		struct limb hand = {b,
		                    &b->arm[s],
		                    sg,
		                    upper + fore,
		                    0.18 * k,
		                    b->fore_r1,
		                    b->fore_r1 * 1.25,
		                    b->fore_r1 * 0.9,
		                    0,
		                    0.08 * k};
		struct limb leg;
		thigh = v3_len(v3_sub(b->knee[s], b->hip[s]));
		shin = v3_len(v3_sub(b->ankle[s], b->knee[s]));
		leg = (struct limb){b,           &b->leg[s],  sg,         thigh, shin + 0.06 * k,
		                    b->thigh_r0, b->thigh_r1, b->shin_r1, 0,     0.05 * k};
		st = draw(ctx, fr, limb_fn, &arm, 0.03 * k, upper + fore, steps(upper + fore, step),
		          -SX_PI, SX_PI, 40, SX_MAT_SKIN);
		if (st == RX_OK)
			st = draw(ctx, fr, limb_fn, &hand, upper + fore - 0.01 * k,
			          upper + fore + 0.18 * k, 32, -SX_PI, SX_PI, 32, SX_MAT_SKIN);
		if (st == RX_OK)
			st = draw(ctx, fr, limb_fn, &leg, -0.05 * k, thigh + shin + 0.06 * k,
			          steps(thigh + shin, step), -SX_PI, SX_PI, 48, SX_MAT_TROUSERS);
	}
	if (st == RX_OK && !pants) {
		/* Pelvis in trousers, from the crotch to above the hip joints (under
		 * a trousers garment the legs alone stay, thinner than its legs). */
		struct torso pel = {b, b->h_hip - 0.14 * k, b->h_hip + 0.12 * k, 0.004 * k};
		st = draw(ctx, fr, torso_fn, &pel, -1.2 * SX_PI / 2, 1.2 * SX_PI / 2, 96, pel.h0,
		          pel.h1, steps(pel.h1 - pel.h0, step), SX_MAT_TROUSERS);
	}
	return st;
}
