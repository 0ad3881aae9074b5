/* The flat garment: outline of a t-shirt, long-sleeve top or trousers lying
 * flat, sized for the wearer with some ease; its 16 landmarks; and the photo,
 * a texture that makes mapping errors visible (stripes, a grid, an asymmetric
 * print) with the landmarks drawn as dots, on a plain background. */
#include <stdlib.h>
#include <string.h>

#include "synth/synth_impl.h"

/* Ramanujan's approximation of an ellipse's perimeter. */
static double ellipse_perimeter(double a, double b)
{
	return SX_PI * (3 * (a + b) - sqrt((3 * a + b) * (a + 3 * b)));
}

static void add_pt(struct sx_flat *f, double x, double y)
{
	if (f->n_outline < SX_MAX_OUTLINE) {
		f->outline[f->n_outline][0] = x;
		f->outline[f->n_outline][1] = y;
		f->n_outline++;
	}
}

static void set2(double *d, double x, double y)
{
	d[0] = x;
	d[1] = y;
}

/* The sleeve axis angle of a layout. Along the torso, the inner edge (from
 * the underarm to the inner cuff corner, u len + n (w1 - w0) / 2) is
 * vertical, so it lies on the panel's side: tan phi = 2 len / (w1 - w0)
 * measured from the far side, a little past 90 degrees for a tapering
 * sleeve. Beside it, that edge leans 3-8 degrees out. */
static double sleeve_phi(const struct sx_sleeve *s, int longs, enum rx_synth_layout layout,
                         double t)
{
	double vertical = SX_PI - atan2(2 * s->len, s->w0 - s->w1);

	switch (layout) {
	case RX_SYNTH_LAYOUT_ALONG: return vertical;
	case RX_SYNTH_LAYOUT_BESIDE: return vertical - (3 + 5 * t) * SX_PI / 180;
	case RX_SYNTH_LAYOUT_SPREAD: return (5 + 20 * t) * SX_PI / 180;
	default: return (longs ? 58.0 : 35.0) * SX_PI / 180;
	}
}

static void make_top(struct sx_flat *f, const struct sx_body *b, double ease,
                     enum rx_synth_layout layout, double spread_t)
{
	int longs = f->type == RX_GARMENT_LONGSLEEVE;
	double k = f->k, ag = fmax(b->a_chest, b->a_hip) + 0.012 * k;
	double bg = fmax(b->b_chest, b->b_hip) + 0.012 * k;
	struct sx_sleeve *s = &f->sleeve;
	double mid[2], cuff[2], ys = 0.045 * k, phi;

	f->W = ellipse_perimeter(ag, bg) / 2 * (1 + ease);
	f->L = (longs ? 0.66 : 0.68) * k;
	f->neck_w = 0.085 * k;
	f->neck_d = (longs ? 0.07 : 0.085) * k;
	s->w0 = 0.21 * k;
	s->len = (longs ? 0.60 : 0.19) * k;
	s->w1 = (longs ? 0.095 : 0.165) * k;
	phi = s->phi = sleeve_phi(s, longs, layout, spread_t);
	/* A sleeve that lies on the panel's side is not sewn to it there: the
	 * drape parts them within a grid cell instead of over 3 cm. */
	s->inner_edge = layout == RX_SYNTH_LAYOUT_ALONG || layout == RX_SYNTH_LAYOUT_BESIDE
	                        ? 0.002
	                        : 0.03 * k;
	set2(s->u, cos(phi), sin(phi));
	set2(s->n, -sin(phi), cos(phi));
	set2(s->ps, f->W / 2 + s->w0 * sin(phi), ys);
	set2(s->pu, f->W / 2, ys + s->w0 * cos(phi));
	mid[0] = s->ps[0] + s->n[0] * s->w0 / 2;
	mid[1] = s->ps[1] + s->n[1] * s->w0 / 2;
	cuff[0] = mid[0] + s->u[0] * s->len;
	cuff[1] = mid[1] + s->u[1] * s->len;

	/* Right half from the neck side clockwise (y down), then mirrored. */
	for (int side = 0; side < 2; side++) {
		double sg = side == 0 ? 1 : -1;
		double pts[7][2] = {
		        {f->neck_w, 0},
		        {s->ps[0], s->ps[1]},
		        {cuff[0] - s->n[0] * s->w1 / 2, cuff[1] - s->n[1] * s->w1 / 2},
		        {cuff[0] + s->n[0] * s->w1 / 2, cuff[1] + s->n[1] * s->w1 / 2},
		        {s->pu[0], s->pu[1]},
		        {f->W / 2, f->L},
		};
		if (side == 0) {
			for (int i = 0; i < 6; i++)
				add_pt(f, pts[i][0], pts[i][1]);
			/* A slightly curved hem. */
			for (int i = 1; i < 16; i++) {
				double x = f->W / 2 - f->W * i / 16.0;
				add_pt(f, x, f->L + 0.008 * k * cos(SX_PI * x / f->W));
			}
		} else {
			for (int i = 5; i >= 0; i--)
				add_pt(f, sg * pts[i][0], pts[i][1]);
		}
	}
	/* Front neckline: half an ellipse from the left neck side to the right. */
	for (int i = 1; i < 24; i++) {
		double t = SX_PI * i / 24.0;
		add_pt(f, -f->neck_w * cos(t), f->neck_d * sin(t));
	}

	{
		double lm[SX_LANDMARKS][2] = {
		        {0, f->neck_d + 0.04 * k},
		        {0.25 * f->W, 0.20 * k},
		        {-0.25 * f->W, 0.20 * k},
		        {0, 0.33 * k},
		        {0.30 * f->W, 0.45 * k},
		        {-0.30 * f->W, 0.45 * k},
		        {0, f->L - 0.05 * k},
		        {mid[0] + s->u[0] * 0.55 * s->len, mid[1] + s->u[1] * 0.55 * s->len},
		        {mid[0] + s->u[0] * (s->len - 0.035 * k),
		         mid[1] + s->u[1] * (s->len - 0.035 * k)},
		        {0.38 * f->W, f->L - 0.05 * k},
		        {-0.38 * f->W, f->L - 0.05 * k},
		        {0.30 * f->W, 0.075 * k},
		        {-0.30 * f->W, 0.075 * k},
		        {0.44 * f->W, 0.30 * k},
		        {-(mid[0] + s->u[0] * 0.55 * s->len), mid[1] + s->u[1] * 0.55 * s->len},
		        {-(mid[0] + s->u[0] * (s->len - 0.035 * k)),
		         mid[1] + s->u[1] * (s->len - 0.035 * k)},
		};
		memcpy(f->lm, lm, sizeof(lm));
	}
}

static void make_pants(struct sx_flat *f, const struct sx_body *b, double ease)
{
	double k = f->k, ap = b->a_hip + 0.012 * k, bp = b->b_hip + 0.012 * k;
	double psi = 0.035, foot[2];

	f->waist_w = ellipse_perimeter(ap, bp) / 2 * (1 + ease);
	f->W = f->waist_w * 1.22;
	f->crotch_y = 0.27 * k;
	f->L = 0.98 * k;
	f->leg_len = (f->L - f->crotch_y) / cos(psi);
	f->leg_w0 = f->W / 2;
	f->leg_w1 = 0.19 * k;
	/* Right leg; the left one mirrors it. */
	set2(f->leg_top, f->W / 4, f->crotch_y);
	set2(f->leg_u, sin(psi), cos(psi));
	set2(f->leg_n, -cos(psi), sin(psi)); /* towards the inseam */
	foot[0] = f->leg_top[0] + f->leg_u[0] * f->leg_len;
	foot[1] = f->leg_top[1] + f->leg_u[1] * f->leg_len;

	add_pt(f, -f->waist_w / 2, 0);
	add_pt(f, f->waist_w / 2, 0);
	for (int i = 1; i <= 8; i++) { /* hip curve out to the crotch width */
		double t = i / 8.0;
		add_pt(f, f->waist_w / 2 + (f->W - f->waist_w) / 2 * sqrt(t), f->crotch_y * t);
	}
	add_pt(f, foot[0] - f->leg_n[0] * f->leg_w1 / 2, foot[1] - f->leg_n[1] * f->leg_w1 / 2);
	add_pt(f, foot[0] + f->leg_n[0] * f->leg_w1 / 2, foot[1] + f->leg_n[1] * f->leg_w1 / 2);
	add_pt(f, 0, f->crotch_y + 0.02 * k);
	add_pt(f, -(foot[0] + f->leg_n[0] * f->leg_w1 / 2), foot[1] + f->leg_n[1] * f->leg_w1 / 2);
	add_pt(f, -(foot[0] - f->leg_n[0] * f->leg_w1 / 2), foot[1] - f->leg_n[1] * f->leg_w1 / 2);
	for (int i = 8; i >= 1; i--) {
		double t = i / 8.0;
		add_pt(f, -(f->waist_w / 2 + (f->W - f->waist_w) / 2 * sqrt(t)), f->crotch_y * t);
	}
	{
		double lm[SX_LANDMARKS][2];
		const double along[5] = {0.12, 0.40, 0.65, 0.88, 0.25};
		int n = 0;
		set2(lm[n++], 0, 0.05 * k);
		set2(lm[n++], 0.30 * f->waist_w, 0.05 * k);
		set2(lm[n++], -0.30 * f->waist_w, 0.05 * k);
		set2(lm[n++], 0.32 * f->W, 0.17 * k);
		set2(lm[n++], -0.32 * f->W, 0.17 * k);
		set2(lm[n++], 0, f->crotch_y - 0.06 * k);
		for (int i = 0; i < 5; i++) {
			double a = along[i] * f->leg_len;
			double off = i == 4 ? -0.3 * f->leg_w0 : 0; /* outer thigh */
			double x = f->leg_top[0] + f->leg_u[0] * a + f->leg_n[0] * off;
			double y = f->leg_top[1] + f->leg_u[1] * a + f->leg_n[1] * off;
			set2(lm[n++], x, y);
			set2(lm[n++], -x, y);
		}
		memcpy(f->lm, lm, sizeof(lm));
	}
}

void sx_flat_make(struct sx_flat *f, const struct sx_body *b, enum rx_garment_type type,
                  double ease, int long_side, enum rx_synth_layout layout, double spread_t)
{
	double lo[2] = {1e9, 1e9}, hi[2] = {-1e9, -1e9}, margin, ext;

	memset(f, 0, sizeof(*f));
	f->type = type;
	f->k = b->k;
	if (type == RX_GARMENT_PANTS)
		make_pants(f, b, ease);
	else
		make_top(f, b, ease, layout, spread_t);
	for (int i = 0; i < f->n_outline; i++)
		for (int c = 0; c < 2; c++) {
			lo[c] = fmin(lo[c], f->outline[i][c]);
			hi[c] = fmax(hi[c], f->outline[i][c]);
		}
	ext = fmax(hi[0] - lo[0], hi[1] - lo[1]);
	margin = 0.06 * ext;
	f->px_per_m = (long_side - 1) / (ext + 2 * margin);
	f->origin[0] = lo[0] - margin;
	f->origin[1] = lo[1] - margin;
	f->img_w = (int)ceil((hi[0] - lo[0] + 2 * margin) * f->px_per_m) + 1;
	f->img_h = (int)ceil((hi[1] - lo[1] + 2 * margin) * f->px_per_m) + 1;
}

/* ---- the photo ---- */

struct texture {
	double a[3], b[3], c[3], line[3];
	double stripe_dir[2], stripe_period, grid;
	double print[2], print_r;
};

static void texture_make(struct texture *t, const struct sx_flat *f, uint64_t seed)
{
	static const double palette[6][3] = {
	        {0.85, 0.20, 0.18}, {0.15, 0.35, 0.75}, {0.95, 0.85, 0.30},
	        {0.20, 0.60, 0.35}, {0.92, 0.92, 0.90}, {0.55, 0.25, 0.60},
	};
	struct rx_rng r = rx_rng_stream(seed, 7);
	int ia = (int)(rx_rng_unit(&r) * 6), ib = (ia + 1 + (int)(rx_rng_unit(&r) * 5)) % 6;
	int ic = (ib + 1 + (int)(rx_rng_unit(&r) * 4)) % 6;
	double ang = (rx_rng_unit(&r) < 0.5 ? 0 : rx_rng_range(&r, -0.6, 0.6));

	if (ic == ia)
		ic = (ic + 1) % 6;
	memcpy(t->a, palette[ia], sizeof(t->a));
	memcpy(t->b, palette[ib], sizeof(t->b));
	memcpy(t->c, palette[ic], sizeof(t->c));
	for (int i = 0; i < 3; i++)
		t->line[i] = 0.15;
	t->stripe_dir[0] = sin(ang);
	t->stripe_dir[1] = cos(ang);
	t->stripe_period = rx_rng_range(&r, 0.04, 0.07) * f->k;
	t->grid = 0.05 * f->k;
	t->print_r = 0.065 * f->k;
	if (f->type == RX_GARMENT_PANTS) {
		t->print[0] = -0.25 * f->W;
		t->print[1] = 0.13 * f->k;
	} else {
		t->print[0] = 0.12 * f->W;
		t->print[1] = 0.20 * f->k;
	}
}

/* An "F" in a ring: not symmetric under any flip or turn, so a mirrored or
 * rotated mapping shows. */
static int print_hit(const struct texture *t, double x, double y)
{
	double dx = (x - t->print[0]) / t->print_r, dy = (y - t->print[1]) / t->print_r;
	double rr = dx * dx + dy * dy;

	if (rr > 1)
		return 0;
	if (rr > 0.72)
		return 1;
	if (dx > -0.40 && dx < -0.18 && dy > -0.55 && dy < 0.6)
		return 1;
	if (dy > -0.55 && dy < -0.33 && dx > -0.40 && dx < 0.45)
		return 1;
	if (dy > -0.10 && dy < 0.10 && dx > -0.40 && dx < 0.25)
		return 1;
	return 0;
}

static void texture_at(const struct texture *t, const struct sx_flat *f, double x, double y,
                       double *rgb)
{
	double s = (x * t->stripe_dir[0] + y * t->stripe_dir[1]) / t->stripe_period;
	const double *c = ((long)floor(s) & 1) ? t->b : t->a;
	double gx = fabs(x / t->grid - floor(x / t->grid + 0.5)) * t->grid;
	double gy = fabs(y / t->grid - floor(y / t->grid + 0.5)) * t->grid;

	memcpy(rgb, c, 3 * sizeof(double));
	if (print_hit(t, x, y))
		memcpy(rgb, t->c, 3 * sizeof(double));
	if (gx < 0.0012 * f->k || gy < 0.0012 * f->k)
		for (int i = 0; i < 3; i++)
			rgb[i] = rgb[i] * 0.45 + t->line[i] * 0.55;
	for (int i = 0; i < SX_LANDMARKS; i++) {
		double dx = x - f->lm[i][0], dy = y - f->lm[i][1];
		double d2 = dx * dx + dy * dy;
		if (d2 < 0.0065 * 0.0065) {
			double v = d2 < 0.004 * 0.004 ? 0.02 : 0.98;
			rgb[0] = rgb[1] = rgb[2] = v;
		}
	}
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y;
}

enum rx_status sx_flat_render(struct rx_ctx *ctx, const struct sx_flat *f, uint64_t texture_seed,
                              double noise, struct rx_image *img, struct rx_image *coverage)
{
	enum rx_status st;
	struct texture tex;
	struct rx_rng r = rx_rng_stream(texture_seed, 8);
	double bg[3], *acc = NULL, *cross = NULL;
	unsigned char *cnt = NULL;
	const int ss = 2;
	int w = f->img_w, h = f->img_h;

	memset(img, 0, sizeof(*img));
	memset(coverage, 0, sizeof(*coverage));
	texture_make(&tex, f, texture_seed);
	{
		double g = rx_rng_range(&r, 0.86, 0.96);
		bg[0] = g;
		bg[1] = g * rx_rng_range(&r, 0.97, 1.0);
		bg[2] = g * rx_rng_range(&r, 0.92, 1.0);
	}
	st = rx_image_alloc(ctx, img, w, h, 3, RX_PIX_U8);
	if (st == RX_OK)
		st = rx_image_alloc(ctx, coverage, w, h, 1, RX_PIX_U8);
	if (st != RX_OK)
		goto fail;
	acc = rx_alloc_array((size_t)w * 3, sizeof(double));
	cnt = rx_alloc_array((size_t)w, 1);
	cross = rx_alloc_array((size_t)f->n_outline + 1, sizeof(double));
	if (!acc || !cnt || !cross) {
		st = rx_error(ctx, RX_ERR_NOMEM, "synth: out of memory for the garment photo");
		goto fail;
	}
	for (int j = 0; j < h; j++) {
		memset(acc, 0, (size_t)w * 3 * sizeof(double));
		memset(cnt, 0, (size_t)w);
		for (int sj = 0; sj < ss; sj++) {
			/* Scanline fill (even-odd) of the outline at this sample row. */
			double py = j + (sj + 0.5) / ss - 0.5;
			double y = f->origin[1] + py / f->px_per_m;
			int nc = 0;
			for (int e = 0; e < f->n_outline; e++) {
				const double *p0 = f->outline[e];
				const double *p1 = f->outline[(e + 1) % f->n_outline];
				if ((p0[1] <= y) != (p1[1] <= y))
					cross[nc++] = p0[0] + (y - p0[1]) / (p1[1] - p0[1]) *
					                              (p1[0] - p0[0]);
			}
			qsort(cross, (size_t)nc, sizeof(double), cmp_double);
			for (int i = 0; i < w; i++)
				for (int si = 0; si < ss; si++) {
					double px = i + (si + 0.5) / ss - 0.5;
					double x = f->origin[0] + px / f->px_per_m, rgb[3];
					int inside = 0;
					for (int c = 0; c < nc && cross[c] <= x; c++)
						inside ^= 1;
					if (inside) {
						texture_at(&tex, f, x, y, rgb);
						cnt[i]++;
					} else {
						memcpy(rgb, bg, sizeof(rgb));
					}
					for (int c = 0; c < 3; c++)
						acc[i * 3 + c] += rgb[c];
				}
		}
		for (int i = 0; i < w; i++) {
			uint8_t *o = rx_image_u8(img, i, j);
			for (int c = 0; c < 3; c++) {
				double v = acc[i * 3 + c] / (ss * ss) * 255 +
				           noise * 2.0 * rx_rng_normal(&r);
				o[c] = (uint8_t)sx_clamp(floor(v + 0.5), 0, 255);
			}
			*rx_image_u8(coverage, i, j) = (uint8_t)((cnt[i] * 255 + 2) / (ss * ss));
		}
	}
	free(acc);
	free(cnt);
	free(cross);
	return RX_OK;
fail:
	free(acc);
	free(cnt);
	free(cross);
	rx_image_free(img);
	rx_image_free(coverage);
	return st;
}
