/* Test 013's spline op: solve and evaluate the same splines (geodesic and
 * Euclidean tables, λ = 0 and λ > 0, another n, a planar contour), twice
 * over so that the second pass reuses buffers that have grown. */
#include "backend_ops.h"
#include "tps/tps.h"
#include "tps_fixtures.h"

#define BT_NSC 5
enum { BT_PN = 36, BT_PX = 333 };

struct bt_scene {
	int n;
	size_t n_x;
	const double *c_r, *c_f, *x;
	const float *g_nn, *g_xn;
	double lambda;
};

struct bt_state {
	struct cyl wrap, flat;
	float *e_nn, *e_xn;
	double p_cr[BT_PN * 3], p_cf[BT_PN * 2], p_x[BT_PX * 3];
	float p_nn[BT_PN * BT_PN], p_xn[BT_PX * BT_PN];
	struct bt_scene sc[BT_NSC];
	size_t total; /* Σ 2 n_x */
	int fp32;     /* RETEX_TPS_FP32 for the device column */
};

static void bt_teardown(void *sv)
{
	struct bt_state *s = sv;

	if (!s)
		return;
	free(s->e_nn);
	free(s->e_xn);
	cyl_free(&s->wrap);
	cyl_free(&s->flat);
	free(s);
}

static enum rx_status bt_setup_any(struct rx_ctx *ctx, void **out, int fp32)
{
	struct bt_state *s = calloc(1, sizeof(*s));
	enum rx_status st = RX_OK;

	if (!s)
		return RX_ERR_NOMEM;
	s->fp32 = fp32;
	s->wrap = (struct cyl){
	        .r = 0.11, .theta_max = 2.5, .height = 0.4, .px_per_m = 1000, .u0 = 40, .v0 = 30};
	/* r = 50 m: a gentle curve (sagitta 0.4 mm), and a different n. */
	s->flat = (struct cyl){
	        .r = 50.0, .theta_max = 0.004, .height = 0.3, .px_per_m = 900, .u0 = 10, .v0 = 5};
	if (cyl_make(&s->wrap, 120, 100, 100) || cyl_make(&s->flat, 40, 30, 17) ||
	    !(s->e_nn = calloc(120 * 120, sizeof(float))) ||
	    !(s->e_xn = calloc((size_t)s->wrap.n_x * 120, sizeof(float)))) {
		bt_teardown(s);
		return RX_ERR_NOMEM;
	}
	if ((st = rx_tps_dist_table(ctx, 120, s->wrap.c_r, 120, s->wrap.c_r, s->e_nn)) ||
	    (st = rx_tps_dist_table(ctx, (size_t)s->wrap.n_x, s->wrap.x, 120, s->wrap.c_r,
	                            s->e_xn))) {
		bt_teardown(s);
		return st;
	}
	/* A planar contour (affine rank 2) with a non-affine target. */
	for (int i = 0; i < BT_PN; i++) {
		double a = 2 * M_PI * i / BT_PN;
		s->p_cr[3 * i] = 0.3 + 0.2 * cos(a);
		s->p_cr[3 * i + 1] = 0.15 * sin(a);
		s->p_cr[3 * i + 2] = 0.9;
		s->p_cf[2 * i] = 300 + 900 * s->p_cr[3 * i] + 40 * sin(9 * s->p_cr[3 * i + 1]);
		s->p_cf[2 * i + 1] = 200 + 800 * s->p_cr[3 * i + 1] + 25 * cos(7 * s->p_cr[3 * i]);
	}
	for (int i = 0; i < BT_PX; i++) {
		double a = 0.37 * i, rr = 0.95 * (i + 0.5) / BT_PX;
		s->p_x[3 * i] = 0.3 + 0.2 * rr * cos(a);
		s->p_x[3 * i + 1] = 0.15 * rr * sin(a);
		s->p_x[3 * i + 2] = 0.9;
	}
	if ((st = rx_tps_dist_table(ctx, BT_PN, s->p_cr, BT_PN, s->p_cr, s->p_nn)) ||
	    (st = rx_tps_dist_table(ctx, BT_PX, s->p_x, BT_PN, s->p_cr, s->p_xn))) {
		bt_teardown(s);
		return st;
	}
	const struct cyl *w = &s->wrap, *f = &s->flat;
	s->sc[0] = (struct bt_scene){120,  (size_t)w->n_x, w->c_r,    w->c_f,
	                             w->x, w->geo_nn,      w->geo_xn, 0.0};
	s->sc[1] =
	        (struct bt_scene){120, (size_t)w->n_x, w->c_r, w->c_f, w->x, s->e_nn, s->e_xn, 0.0};
	s->sc[2] = (struct bt_scene){120,  (size_t)w->n_x, w->c_r,    w->c_f,
	                             w->x, w->geo_nn,      w->geo_xn, 0.3};
	s->sc[3] = (struct bt_scene){40,   (size_t)f->n_x, f->c_r,    f->c_f,
	                             f->x, f->geo_nn,      f->geo_xn, 0.0};
	s->sc[4] =
	        (struct bt_scene){BT_PN, BT_PX, s->p_cr, s->p_cf, s->p_x, s->p_nn, s->p_xn, 0.01};
	for (int k = 0; k < BT_NSC; k++)
		s->total += 2 * s->sc[k].n_x;
	*out = s;
	return RX_OK;
}

static enum rx_status bt_setup(struct rx_ctx *ctx, void **out)
{
	return bt_setup_any(ctx, out, 0);
}

/* The float device path, which devices without fp64 take. */
static enum rx_status bt_setup_fp32(struct rx_ctx *ctx, void **out)
{
	return bt_setup_any(ctx, out, 1);
}

static enum rx_status bt_run(struct rx_ctx *ctx, void *sv, const struct bo_col *col,
                             struct bo_out *out)
{
	struct bt_state *s = sv;
	struct rx_tps *t = NULL;
	enum rx_status st;
	size_t at = 0;

	if (s->fp32 && col)
		setenv("RETEX_TPS_FP32", "1", 1);
	st = rx_tps_create(ctx, col ? col->impl : RX_IMPL_CPU, &t);
	if (st == RX_OK)
		st = bo_alloc(out, 2 * s->total);
	for (int pass = 0; st == RX_OK && pass < 2; pass++)
		for (int k = 0; st == RX_OK && k < BT_NSC; k++) {
			const struct bt_scene *c = &s->sc[k];
			st = rx_tps_solve(t, c->n, c->c_r, c->c_f, c->g_nn, c->lambda, NULL);
			if (st == RX_OK)
				st = rx_tps_eval(t, c->n_x, c->x, c->g_xn, out->v + at);
			at += 2 * c->n_x;
		}
	rx_tps_destroy(t);
	unsetenv("RETEX_TPS_FP32");
	return st;
}

/* Per spline, max |W − W_ref| over its largest |W| (pixels; a pointwise
 * relative error is meaningless near u = 0): 1e-13 on the CPU's vector
 * rows (the reference's logarithm, 8 lane sums: rounding only, ~1e-16),
 * 1e-5 on a device (the solve's factorisation and the float Γ upload;
 * docs/tps.md), the float path too. */
static int bt_cmp(void *sv, const struct bo_col *col, const struct bo_out *ref,
                  const struct bo_out *got, char *msg, size_t n)
{
	struct bt_state *s = sv;
	double worst = 0;
	size_t at = 0;

	for (int pass = 0; pass < 2; pass++)
		for (int k = 0; k < BT_NSC; k++) {
			const size_t c = 2 * s->sc[k].n_x;
			double sc = 1.0, e = 0;
			for (size_t i = 0; i < c; i++)
				sc = fmax(sc, fabs(ref->v[at + i]));
			for (size_t i = 0; i < c; i++) {
				double d = fabs(got->v[at + i] - ref->v[at + i]) / sc;
				e = d <= e ? e : (isnan(d) ? INFINITY : d);
			}
			worst = e <= worst ? worst : e;
			at += c;
		}
	snprintf(msg, n, "%.2g", worst);
	return worst <= (col->impl == RX_IMPL_CPU ? 1e-13 : 1e-5);
}
