/* Test 013's registration ops: the Gaussian sums, the K products, CPD's M-step and the
 * cost with its gradient, through the registration's implementation
 * interface (register_impl.h) so that the CPU at each SIMD level and the
 * OpenCL sums run the same call on the same prepared sets. */
#include "backend_ops.h"
#include "bench/reg_shapes.h"
#include "cpd_fixture.h"
#include "register/register_impl.h"

#define BR_NM 403 /* not a multiple of any vector width: the tails run too */
#define BR_NT 397

struct br_state {
	double model[BR_NM][2], target[BR_NT][2];
	/* The normalised model, and one off [0,1] and clumped (a diverging
	 * line search sees such). */
	double t[BR_NM][2], stretched[BR_NM][2];
};

static const double br_sigmas[] = {0.5, 0.2, 0.1, 0.05, 0.02};
#define BR_NS (sizeof(br_sigmas) / sizeof(br_sigmas[0]))

static enum rx_status br_setup(struct rx_ctx *ctx, void **out)
{
	struct br_state *s = calloc(1, sizeof(*s));

	(void)ctx;
	if (!s)
		return RX_ERR_NOMEM;
	shirt_sample(BR_NM, 0.0, s->model);
	shirt_sample(BR_NT, 0.37, s->target);
	for (size_t j = 0; j < BR_NT; j++)
		known_warp(s->target[j], s->target[j]);
	*out = s;
	return RX_OK;
}

/* A registration on col's implementation, prepared on the fixed sets. */
static enum rx_status br_open(struct rx_ctx *ctx, struct br_state *s, const struct bo_col *col,
                              struct rx_register **r)
{
	enum rx_status st = rx_register_create(ctx, col ? col->impl : RX_IMPL_CPU, r);

	if (st != RX_OK)
		return st;
	st = rx_register_prepare(*r, (const double(*)[2])s->model, BR_NM,
	                         (const double(*)[2])s->target, BR_NT, RX_REGISTER_NORM_PER_AXIS);
	if (st == RX_OK && (*r)->m == BR_NM) {
		memcpy(s->t, (*r)->ctrl, sizeof(s->t));
		for (size_t i = 0; i < BR_NM; i++) {
			s->stretched[i][0] = 3.0 * s->t[i][0] - 1.0;
			s->stretched[i][1] = 0.01 * s->t[i][1] + 0.5;
		}
	}
	return st;
}

/* Every sigma, the normalised model then the stretched set. */
static enum rx_status br_sums_run(struct rx_ctx *ctx, void *sv, const struct bo_col *col,
                                  struct bo_out *out)
{
	struct br_state *s = sv;
	struct rx_register *r = NULL;
	enum rx_status st = br_open(ctx, s, col, &r);

	if (st == RX_OK)
		st = bo_alloc(out, 2 * BR_NS * BR_NM * RX_GSUM_N);
	for (size_t k = 0; st == RX_OK && k < 2 * BR_NS; k++)
		st = r->ops->sums(r, k < BR_NS ? &s->t[0][0] : &s->stretched[0][0], BR_NM,
		                  br_sigmas[k % BR_NS], out->v + k * BR_NM * RX_GSUM_N);
	rx_register_destroy(r);
	return st;
}

/* Each of the six sums within 1e-9 of that sum's largest magnitude over the
 * points, per sigma: the vector exp is ~2 ulp and far pairs (beyond
 * exp(−40)) are skipped, the sums are in double; 1e-9 is what the issue asks
 * of any two implementations (docs/register.md). */
static int br_sums_cmp(void *sv, const struct bo_col *col, const struct bo_out *ref,
                       const struct bo_out *got, char *msg, size_t n)
{
	double worst = 0;

	(void)sv, (void)col;
	for (size_t k = 0; k < 2 * BR_NS; k++)
		for (int c = 0; c < RX_GSUM_N; c++) {
			double d = 0, sc = 0;
			for (size_t i = 0; i < BR_NM; i++) {
				const size_t at = (k * BR_NM + i) * RX_GSUM_N + (size_t)c;
				double e = fabs(got->v[at] - ref->v[at]);
				d = e <= d ? d : (isnan(e) ? INFINITY : e);
				sc = fmax(sc, fabs(ref->v[at]));
			}
			d = sc > 0 ? d / sc : INFINITY;
			worst = d <= worst ? worst : d;
		}
	snprintf(msg, n, "%.2g", worst);
	return worst <= 1e-9;
}

/* Two products with the model's K, vectors that are not smooth in k. */
static enum rx_status br_kmul_run(struct rx_ctx *ctx, void *sv, const struct bo_col *col,
                                  struct bo_out *out)
{
	struct br_state *s = sv;
	struct rx_register *r = NULL;
	double vx[BR_NM], vy[BR_NM], ox[BR_NM], oy[BR_NM];
	enum rx_status st = br_open(ctx, s, col, &r);

	for (size_t i = 0; i < BR_NM; i++) {
		vx[i] = sin(0.3 * (double)i);
		vy[i] = cos(0.7 * (double)i) - 0.2;
	}
	if (st == RX_OK)
		st = bo_alloc(out, 2 * BR_NM);
	if (st == RX_OK)
		st = r->ops->kmul(r, vx, vy, ox, oy);
	if (st == RX_OK) {
		memcpy(out->v, ox, sizeof(ox));
		memcpy(out->v + BR_NM, oy, sizeof(oy));
	}
	rx_register_destroy(r);
	return st;
}

/* 1e-13 of the largest |K v| on the CPU's levels (403 double products in
 * another order: ~1e-15 measured, test 205 bounds them against long
 * double); 1e-12 on a device, whose compiler may contract or reorder. */
static int br_kmul_cmp(void *sv, const struct bo_col *col, const struct bo_out *ref,
                       const struct bo_out *got, char *msg, size_t n)
{
	const double e = bo_rel_max(got->v, ref->v, ref->n);

	(void)sv;
	snprintf(msg, n, "%.2g", e);
	return e <= (col->impl == RX_IMPL_CPU ? 1e-13 : 1e-12);
}

/* Cost and gradient at three sigmas, at the identity and off it. */
static enum rx_status br_cost_run(struct rx_ctx *ctx, void *sv, const struct bo_col *col,
                                  struct bo_out *out)
{
	static const double sig[] = {0.2, 0.1, 0.02};
	struct br_state *s = sv;
	struct rx_register *r = NULL;
	const size_t np = 2 * BR_NM, per = 1 + np;
	double p[2 * BR_NM];
	enum rx_status st = br_open(ctx, s, col, &r);

	if (st == RX_OK)
		st = bo_alloc(out, 6 * per);
	for (size_t k = 0; st == RX_OK && k < 6; k++) {
		const struct rx_register_level lv = {sig[k / 2], 0.01, 1};
		rx_register_identity(r, p);
		for (size_t i = 0; k % 2 && i < np; i++)
			p[i] += 0.01 * sin(0.9 * (double)i);
		st = rx_register_cost(r, p, &lv, out->v + k * per, out->v + k * per + 1);
	}
	rx_register_destroy(r);
	return st;
}

/* Cost relative 1e-9 and gradient 1e-9 of its largest entry: sums of the
 * above in double (test 201's tolerance before this test). */
static int br_cost_cmp(void *sv, const struct bo_col *col, const struct bo_out *ref,
                       const struct bo_out *got, char *msg, size_t n)
{
	const size_t per = 1 + 2 * BR_NM;
	double ef = 0, eg = 0;

	(void)sv, (void)col;
	for (size_t k = 0; k < 6; k++) {
		const double *a = got->v + k * per, *b = ref->v + k * per;
		double f = fabs(a[0] - b[0]) / fabs(b[0]), g = bo_rel_max(a + 1, b + 1, per - 1);
		ef = f <= ef ? ef : (isnan(f) ? INFINITY : f);
		eg = g <= eg ? eg : g;
	}
	snprintf(msg, n, "%.2g/%.2g", ef, eg);
	return ef <= 1e-9 && eg <= 1e-9;
}

static void br_teardown(void *st)
{
	free(st);
}

/* CPD's M-step kernels, cpd_fixture.h's input. */
static enum rx_status bc_setup(struct rx_ctx *ctx, void **out)
{
	struct bc_state *s = malloc(sizeof(*s));

	(void)ctx;
	if (!s)
		return RX_ERR_NOMEM;
	bc_fill(s);
	*out = s;
	return RX_OK;
}

static enum rx_status bc_run(struct rx_ctx *ctx, void *sv, const struct bo_col *col,
                             struct bo_out *out)
{
	const struct rx_gmm_kernels *k = col ? rx_gmm_kernels(col->simd) : NULL;
	enum rx_status st;

	(void)ctx;
	if (col && !k)
		return RX_ERR_UNSUPPORTED;
	if ((st = bo_alloc(out, BC_N)) != RX_OK)
		return st;
	bc_compute(k, sv, out->v);
	return RX_OK;
}

/* The reference's bits: every product and sum in its order, none fused. */
static int bc_cmp(void *sv, const struct bo_col *col, const struct bo_out *ref,
                  const struct bo_out *got, char *msg, size_t n)
{
	const size_t differ = bc_differ(ref->v, got->v, BC_N);

	(void)sv, (void)col;
	snprintf(msg, n, "%zu differ", differ);
	return differ == 0;
}
