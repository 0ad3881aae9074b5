/* Contour registration: the interface (checks, normalisation, choice of
 * implementation), the cost and its gradient over the TPS parameters, and the
 * multi-level L-BFGS schedule. */
#include <lbfgs.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/registry.h"
#include "register/register_impl.h"

void rx_register_defaults(struct rx_register_opts *o)
{
	memset(o, 0, sizeof(*o));
	o->n_levels = 2;
	o->level[0] = (struct rx_register_level){0.2, 0.01, 50};
	o->level[1] = (struct rx_register_level){0.1, 0.001, 500};
	o->norm = RX_REGISTER_NORM_PER_AXIS;
	o->stop_delta = 1e-3;
}

static const struct rx_impl_entry impls[] = {
        {"cpu", RX_IMPL_CPU, NULL, &rx_register_cpu_ops},
        {"opencl", RX_IMPL_OPENCL, rx_registry_opencl, &rx_register_cl_ops},
};
const struct rx_registry rx_register_registry = {"register", impls,
                                                 sizeof(impls) / sizeof(impls[0])};

enum rx_status rx_register_create(struct rx_ctx *ctx, enum rx_impl impl, struct rx_register **out)
{
	const struct rx_impl_entry *e;
	struct rx_register *r;
	enum rx_status st;

	if (!ctx || !out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_register_create: NULL argument");
	*out = NULL;
	if ((st = rx_registry_find_impl(ctx, &rx_register_registry, impl, &e)) != RX_OK)
		return st;
	r = rx_alloc_array(1, sizeof(*r));
	if (!r)
		return rx_error(ctx, RX_ERR_NOMEM, "register: out of memory");
	r->ctx = ctx;
	r->ops = e->ops;
	if ((st = r->ops->init(r)) != RX_OK) {
		rx_register_destroy(r);
		return st;
	}
	*out = r;
	return RX_OK;
}

static void free_sets(struct rx_register *r)
{
	double **all[] = {&r->ctrl, &r->target, &r->kmat, &r->qr,   &r->tpts,  &r->gpts,
	                  &r->wq,   &r->kw,     &r->kv,   &r->gsum, &r->param, &r->w};

	for (size_t i = 0; i < sizeof(all) / sizeof(all[0]); i++) {
		free(*all[i]);
		*all[i] = NULL;
	}
	r->m = r->n = 0;
	r->self_sigma = 0;
}

void rx_register_destroy(struct rx_register *r)
{
	if (!r)
		return;
	if (r->ops)
		r->ops->fini(r);
	free_sets(r);
	free(r);
}

const char *rx_register_name(const struct rx_register *r)
{
	return r ? r->ops->name : "";
}

size_t rx_register_n_params(const struct rx_register *r)
{
	return r ? 2 * r->m : 0;
}

void rx_register_identity(const struct rx_register *r, double *param)
{
	memset(param, 0, 2 * r->m * sizeof(*param));
	param[2] = 1.0; /* row 1 (x̂ coefficient), x */
	param[5] = 1.0; /* row 2 (ŷ coefficient), y */
}

/* Checks one point set and finds its normalisation (register.h). */
static enum rx_status normalise(struct rx_ctx *ctx, const char *what, const double (*p)[2],
                                size_t n, enum rx_register_norm norm, double off[2],
                                double scale[2])
{
	double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};

	if (!p)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "register: %s: NULL points", what);
	if (n < RX_REGISTER_MIN_POINTS)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "register: %s: %zu points, need at least %d", what, n,
		                RX_REGISTER_MIN_POINTS);
	if (n > RX_REGISTER_MAX_POINTS)
		return rx_error(ctx, RX_ERR_LIMIT, "register: %s: %zu points, at most %d", what, n,
		                RX_REGISTER_MAX_POINTS);
	for (size_t i = 0; i < n; i++)
		for (int a = 0; a < 2; a++) {
			if (!isfinite(p[i][a]))
				return rx_error(ctx, RX_ERR_INVALID_ARG,
				                "register: %s: point %zu is not finite", what, i);
			lo[a] = fmin(lo[a], p[i][a]);
			hi[a] = fmax(hi[a], p[i][a]);
		}
	if (!isfinite(hi[0] - lo[0]) || !isfinite(hi[1] - lo[1]))
		return rx_error(ctx, RX_ERR_LIMIT, "register: %s: coordinates too large", what);
	if (hi[0] == lo[0] && hi[1] == lo[1])
		return rx_error(ctx, RX_ERR_INVALID_ARG, "register: %s: all points are equal",
		                what);
	if (norm == RX_REGISTER_NORM_PER_AXIS) {
		if (hi[0] == lo[0] || hi[1] == lo[1])
			return rx_error(ctx, RX_ERR_INVALID_ARG,
			                "register: %s: points span no area (all x or all y equal)",
			                what);
		for (int a = 0; a < 2; a++) {
			off[a] = lo[a];
			scale[a] = hi[a] - lo[a];
		}
	} else {
		double s = fmax(hi[0] - lo[0], hi[1] - lo[1]);
		for (int a = 0; a < 2; a++) {
			off[a] = 0.5 * (lo[a] + hi[a]) - 0.5 * s;
			scale[a] = s;
		}
	}
	return RX_OK;
}

enum rx_status rx_register_prepare(struct rx_register *r, const double (*model)[2], size_t n_model,
                                   const double (*target)[2], size_t n_target,
                                   enum rx_register_norm norm)
{
	enum rx_status st;
	size_t m = n_model, n = n_target;

	if (!r)
		return RX_ERR_INVALID_ARG;
	free_sets(r);
	if (norm != RX_REGISTER_NORM_PER_AXIS && norm != RX_REGISTER_NORM_ISOTROPIC)
		return rx_error(r->ctx, RX_ERR_INVALID_ARG, "register: unknown normalisation %d",
		                (int)norm);
	if ((st = normalise(r->ctx, "model", model, m, norm, r->mo, r->ms)) != RX_OK ||
	    (st = normalise(r->ctx, "target", target, n, norm, r->to, r->ts)) != RX_OK)
		return st;
	r->ctrl = rx_alloc_array(2 * m, sizeof(double));
	r->target = rx_alloc_array(2 * n, sizeof(double));
	r->kmat = rx_alloc_array(m * m, sizeof(double));
	r->qr = rx_alloc_array(3 * m, sizeof(double));
	r->tpts = rx_alloc_array(2 * m, sizeof(double));
	r->gpts = rx_alloc_array(2 * m, sizeof(double));
	r->wq = rx_alloc_array(2 * m, sizeof(double));
	r->kw = rx_alloc_array(2 * m, sizeof(double));
	r->kv = rx_alloc_array(2 * m, sizeof(double));
	r->gsum = rx_alloc_array(RX_GSUM_N * m, sizeof(double));
	r->param = rx_alloc_array(2 * m, sizeof(double));
	if (!r->ctrl || !r->target || !r->kmat || !r->qr || !r->tpts || !r->gpts || !r->wq ||
	    !r->kw || !r->kv || !r->gsum || !r->param) {
		st = rx_error(r->ctx, RX_ERR_NOMEM, "register: %zu + %zu points: out of memory", m,
		              n);
		goto fail;
	}
	r->m = m;
	r->n = n;
	for (size_t i = 0; i < m; i++)
		for (int a = 0; a < 2; a++)
			r->ctrl[2 * i + a] = (model[i][a] - r->mo[a]) / r->ms[a];
	for (size_t j = 0; j < n; j++)
		for (int a = 0; a < 2; a++)
			r->target[2 * j + a] = (target[j][a] - r->to[a]) / r->ts[a];
	if ((st = rx_register_build_basis(r)) != RX_OK ||
	    (st = r->ops->set_target(r, r->target, n)) != RX_OK ||
	    (st = r->ops->set_kernel(r, r->kmat, m)) != RX_OK)
		goto fail;
	return RX_OK;
fail:
	free_sets(r);
	return st;
}

static enum rx_status check_level(struct rx_ctx *ctx, const struct rx_register_level *l, int i)
{
	if (!(l->sigma > 0) || !isfinite(l->sigma))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "register: level %d: sigma must be > 0",
		                i);
	if (!(l->lambda >= 0) || !isfinite(l->lambda))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "register: level %d: lambda must be >= 0",
		                i);
	if (l->max_evals < 1)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "register: level %d: max_evals must be >= 1", i);
	return RX_OK;
}

enum rx_status rx_register_cost(struct rx_register *r, const double *param,
                                const struct rx_register_level *level, double *cost, double *grad)
{
	const size_t m = r ? r->m : 0, n = r ? r->n : 0;
	double self = 0, cross = 0, bend = 0, c_self, c_cross, s2;
	enum rx_status st;

	if (!r || !param || !level || !cost)
		return RX_ERR_INVALID_ARG;
	if (!m)
		return rx_error(r->ctx, RX_ERR_INVALID_ARG, "register: cost before prepare");
	if ((st = check_level(r->ctx, level, 0)) != RX_OK)
		return st;
	s2 = level->sigma * level->sigma;
	if (r->self_sigma != level->sigma) {
		/* The constant target term, once per sigma (per level). */
		double *tmp = rx_alloc_array(RX_GSUM_N * n, sizeof(double)), sum = 0;
		if (!tmp)
			return rx_error(r->ctx, RX_ERR_NOMEM, "register: out of memory");
		rx_register_cpu_sums(rx_ctx_simd(r->ctx), rx_register_cpu_pool(r), r->target, n,
		                     r->target, n, level->sigma, tmp);
		for (size_t j = 0; j < n; j++)
			sum += tmp[j * RX_GSUM_N + RX_GSUM_SELF];
		free(tmp);
		r->self_target = sum / ((double)n * (double)n);
		r->self_sigma = level->sigma;
	}
	/* w = Q2 t, then T = [1 c] A + K w: the warped control points. */
	for (int a = 0; a < 2; a++) {
		double *col = r->wq + (size_t)a * m;
		col[0] = col[1] = col[2] = 0;
		for (size_t i = 3; i < m; i++)
			col[i] = param[2 * i + (size_t)a];
		rx_register_apply_q(r, 0, col);
	}
	if ((st = r->ops->kmul(r, r->wq, r->wq + m, r->kw, r->kw + m)) != RX_OK)
		return st;
	for (size_t i = 0; i < m; i++) {
		const double x = r->ctrl[2 * i], y = r->ctrl[2 * i + 1];
		r->tpts[2 * i] = param[0] + x * param[2] + y * param[4] + r->kw[i];
		r->tpts[2 * i + 1] = param[1] + x * param[3] + y * param[5] + r->kw[m + i];
		bend += r->wq[i] * r->kw[i] + r->wq[m + i] * r->kw[m + i]; /* wᵀ K w */
	}
	if ((st = r->ops->sums(r, r->tpts, m, level->sigma, r->gsum)) != RX_OK)
		return st;
	c_self = 1.0 / ((double)m * (double)m);
	c_cross = 1.0 / ((double)m * (double)n);
	for (size_t i = 0; i < m; i++) {
		const double *g = r->gsum + i * RX_GSUM_N;
		self += g[RX_GSUM_SELF];
		cross += g[RX_GSUM_CROSS];
		/* d/dT_i: the self term counts each pair twice; dG/da = −2(a−b)/σ² G. */
		r->gpts[2 * i] =
		        -4.0 / s2 * (c_self * g[RX_GSUM_SELF_X] - c_cross * g[RX_GSUM_CROSS_X]);
		r->gpts[2 * i + 1] =
		        -4.0 / s2 * (c_self * g[RX_GSUM_SELF_Y] - c_cross * g[RX_GSUM_CROSS_Y]);
	}
	*cost = c_self * self - 2.0 * c_cross * cross + r->self_target + level->lambda * bend;
	if (!isfinite(*cost))
		return rx_error(r->ctx, RX_ERR_NOT_CONVERGED,
		                "register: the cost is not finite (parameters diverged)");
	if (!grad)
		return RX_OK;
	/* Over A: [1 c]ᵀ dT. Over t: Q2ᵀ K (dT + 2λ w), the bending term folded in. */
	memset(grad, 0, 6 * sizeof(*grad));
	for (size_t i = 0; i < m; i++) {
		const double x = r->ctrl[2 * i], y = r->ctrl[2 * i + 1];
		for (int a = 0; a < 2; a++) {
			const double g = r->gpts[2 * i + (size_t)a];
			grad[a] += g;
			grad[2 + a] += x * g;
			grad[4 + a] += y * g;
			r->kv[(size_t)a * m + i] =
			        g + 2.0 * level->lambda * r->wq[(size_t)a * m + i];
		}
	}
	/* K needs its input apart from its output: tpts (T, no longer needed)
	 * holds the copy. */
	memcpy(r->tpts, r->kv, 2 * m * sizeof(double));
	if ((st = r->ops->kmul(r, r->tpts, r->tpts + m, r->kv, r->kv + m)) != RX_OK)
		return st;
	for (int a = 0; a < 2; a++) {
		double *col = r->kv + (size_t)a * m;
		rx_register_apply_q(r, 1, col);
		for (size_t i = 3; i < m; i++)
			grad[2 * i + (size_t)a] = col[i];
	}
	return RX_OK;
}

/* One level's L-BFGS state, seen by the callbacks. */
struct level_run {
	struct rx_register *r;
	const struct rx_register_level *level;
	int evals;
	enum rx_status st; /* the first failing evaluation */
};

static lbfgsfloatval_t eval_cb(void *inst, const lbfgsfloatval_t *x, lbfgsfloatval_t *g, int n,
                               const lbfgsfloatval_t step)
{
	struct level_run *lr = inst;
	double f = 0;

	(void)n;
	(void)step;
	lr->evals++;
	if (lr->st == RX_OK)
		lr->st = rx_register_cost(lr->r, x, lr->level, &f, g);
	if (lr->st != RX_OK) {
		/* Make the line search back off; progress_cb then cancels. */
		memset(g, 0, (size_t)n * sizeof(*g));
		return INFINITY;
	}
	return f;
}

static int progress_cb(void *inst, const lbfgsfloatval_t *x, const lbfgsfloatval_t *g,
                       const lbfgsfloatval_t fx, const lbfgsfloatval_t xnorm,
                       const lbfgsfloatval_t gnorm, const lbfgsfloatval_t step, int n, int k,
                       int ls)
{
	struct level_run *lr = inst;

	(void)x, (void)g, (void)fx, (void)xnorm, (void)gnorm, (void)step, (void)n, (void)k,
	        (void)ls;
	return lr->st != RX_OK || lr->evals >= lr->level->max_evals;
}

enum rx_status rx_register_run(struct rx_register *r, const double (*model)[2], size_t n_model,
                               const double (*target)[2], size_t n_target,
                               const struct rx_register_opts *opts, struct rx_register_stats *stats)
{
	struct rx_register_opts def;
	struct rx_register_stats s;
	lbfgs_parameter_t lp;
	lbfgsfloatval_t *x = NULL;
	enum rx_status st;

	if (!r)
		return RX_ERR_INVALID_ARG;
	if (!opts) {
		rx_register_defaults(&def);
		opts = &def;
	}
	memset(&s, 0, sizeof(s));
	if (opts->n_levels < 1 || opts->n_levels > RX_REGISTER_MAX_LEVELS)
		return rx_error(r->ctx, RX_ERR_INVALID_ARG, "register: %d levels, need 1..%d",
		                opts->n_levels, RX_REGISTER_MAX_LEVELS);
	for (int l = 0; l < opts->n_levels; l++)
		if ((st = check_level(r->ctx, &opts->level[l], l)) != RX_OK)
			return st;
	if (!(opts->stop_delta >= 0 && opts->stop_delta < 1))
		return rx_error(r->ctx, RX_ERR_INVALID_ARG,
		                "register: stop_delta must be in [0, 1)");
	if ((st = rx_register_prepare(r, model, n_model, target, n_target, opts->norm)) != RX_OK)
		return st;
	x = lbfgs_malloc((int)(2 * r->m));
	r->w = rx_alloc_array(2 * r->m, sizeof(double));
	if (!x || !r->w) {
		st = rx_error(r->ctx, RX_ERR_NOMEM, "register: out of memory");
		goto done;
	}
	rx_register_identity(r, x);
	lbfgs_parameter_init(&lp);
	/* 30 pairs: on the benchmark's warp the delta test ends level 2 after
	 * ~180 evaluations (10 pairs: ~270) at the same accuracy; the two-loop
	 * recursion's 4·30·2m flops are little beside one cost evaluation. */
	lp.m = 30;
	/* Stop on the evaluation budget or on a flat cost, not on the gradient
	 * norm: the cost's scale changes with sigma. */
	lp.epsilon = 1e-12;
	lp.past = opts->stop_delta > 0 ? 5 : 0;
	lp.delta = opts->stop_delta;
	lp.max_linesearch = 40;
	for (int l = 0; l < opts->n_levels; l++) {
		struct level_run lr = {r, &opts->level[l], 0, RX_OK};
		lbfgsfloatval_t fx = 0;
		int ret = lbfgs((int)(2 * r->m), x, &fx, eval_cb, progress_cb, &lr, &lp);
		if (lr.st != RX_OK) {
			st = lr.st;
			goto done;
		}
		if (ret == LBFGSERR_OUTOFMEMORY) {
			st = rx_error(r->ctx, RX_ERR_NOMEM, "register: L-BFGS: out of memory");
			goto done;
		}
		if (ret == LBFGSERR_UNKNOWNERROR || ret == LBFGSERR_LOGICERROR ||
		    (ret >= LBFGSERR_INVALID_N && ret <= LBFGSERR_INVALID_ORTHANTWISE_END)) {
			st = rx_error(r->ctx, RX_ERR_INTERNAL, "register: L-BFGS: bad setup (%d)",
			              ret);
			goto done;
		}
		/* Line-search failures leave x at the best point found: the cost
		 * is flat to rounding there, which is a normal end of a level. */
		if ((st = rx_register_cost(r, x, &opts->level[l], &fx, NULL)) != RX_OK)
			goto done;
		s.evals[l] = lr.evals;
		s.lbfgs_code[l] = ret;
		s.cost[l] = fx;
		s.final_cost = fx;
		s.n_levels = l + 1;
	}
	memcpy(r->param, x, 2 * r->m * sizeof(double));
	st = rx_register_make_w(r, r->param);
done:
	if (st != RX_OK) {
		free(r->w);
		r->w = NULL;
	}
	if (stats)
		*stats = s;
	lbfgs_free(x);
	return st;
}

enum rx_status rx_register_warp(struct rx_register *r, const double (*pts)[2], size_t n,
                                double (*out)[2])
{
	const double *A;

	if (!r || (n && (!pts || !out)))
		return r ? rx_error(r->ctx, RX_ERR_INVALID_ARG, "rx_register_warp: NULL argument")
		         : RX_ERR_INVALID_ARG;
	if (!r->w)
		return rx_error(r->ctx, RX_ERR_INVALID_ARG,
		                "register: warp before a successful run");
	A = r->param;
	for (size_t i = 0; i < n; i++) {
		double x = (pts[i][0] - r->mo[0]) / r->ms[0], y = (pts[i][1] - r->mo[1]) / r->ms[1];
		double tx = A[0] + x * A[2] + y * A[4], ty = A[1] + x * A[3] + y * A[5];
		for (size_t k = 0; k < r->m; k++) {
			double dx = x - r->ctrl[2 * k], dy = y - r->ctrl[2 * k + 1];
			double u = rx_register_tps_u(dx * dx + dy * dy);
			tx += u * r->w[2 * k];
			ty += u * r->w[2 * k + 1];
		}
		out[i][0] = tx * r->ts[0] + r->to[0];
		out[i][1] = ty * r->ts[1] + r->to[1];
	}
	return RX_OK;
}
