/* A catalogue's garments several at a time (tryon.h). */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/par.h"
#include "core/simd.h"
#include "pipeline/tryon.h"

struct rx_tryon_pool {
	struct rx_ctx *ctx;   /* the caller's, borrowed; rd reports on its own */
	struct rx_render *rd; /* borrowed, one garment at a time (lock) */
	pthread_mutex_t lock;
	int n;
	struct rx_ctx *wctx[RX_TRYON_MAX_WORKERS];
};

enum rx_status rx_tryon_pool_create(struct rx_ctx *ctx, int n_workers, struct rx_render *rd,
                                    struct rx_tryon_pool **out)
{
	struct rx_tryon_pool *p;

	if (!ctx || !rd || !out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_tryon_pool_create: NULL argument");
	*out = NULL;
	if (n_workers <= 0)
		n_workers = rx_ctx_threads(ctx);
	if (n_workers > RX_TRYON_MAX_WORKERS)
		n_workers = RX_TRYON_MAX_WORKERS;
	if (!(p = rx_alloc_array(1, sizeof(*p))))
		return rx_error(ctx, RX_ERR_NOMEM, "try-on pool: out of memory");
	if (pthread_mutex_init(&p->lock, NULL)) {
		free(p);
		return rx_error(ctx, RX_ERR_NOMEM, "try-on pool: no lock");
	}
	p->ctx = ctx;
	p->rd = rd;
	for (; p->n < n_workers; p->n++)
		if (rx_ctx_create(&p->wctx[p->n]) != RX_OK) {
			rx_tryon_pool_destroy(p);
			return rx_error(ctx, RX_ERR_NOMEM, "try-on pool: out of memory");
		} else {
			rx_ctx_set_simd(p->wctx[p->n], rx_ctx_simd(ctx)); /* ctx runs it */
		}
	*out = p;
	return RX_OK;
}

int rx_tryon_pool_workers(const struct rx_tryon_pool *p)
{
	return p ? p->n : 0;
}

void rx_tryon_pool_destroy(struct rx_tryon_pool *p)
{
	if (!p)
		return;
	for (int k = 0; k < p->n; k++)
		rx_ctx_destroy(p->wctx[k]);
	pthread_mutex_destroy(&p->lock);
	free(p);
}

/* One worker's garment; st and where its message is. */
struct pool_job {
	struct rx_tryon_pool *p;
	struct rx_ctx *ctx;
	struct rx_map_scene *ms;
	const struct rx_scene *s;
	const struct rx_garment *g;
	enum rx_map_method method;
	const struct rx_map_opts *o;
	const struct rx_render_params *rp;
	struct rx_tryon *out;
	enum rx_status st;
	char msg[1024];
};

static void pool_job_run(void *arg)
{
	struct pool_job *j = arg;

	if ((j->st = rx_tryon_map(j->ctx, j->ms, j->g, j->method, j->o, j->out)) != RX_OK) {
		snprintf(j->msg, sizeof(j->msg), "%s", rx_ctx_errmsg(j->ctx));
		return;
	}
	pthread_mutex_lock(&j->p->lock);
	if ((j->st = rx_tryon_render(j->p->rd, j->ms, j->s, j->g, j->rp, j->out)) != RX_OK)
		snprintf(j->msg, sizeof(j->msg), "%s", rx_ctx_errmsg(j->p->ctx));
	pthread_mutex_unlock(&j->p->lock);
}

enum rx_status rx_tryon_pool_run(struct rx_tryon_pool *p, struct rx_map_scene *ms,
                                 const struct rx_scene *s, const struct rx_garment *const *g,
                                 size_t n, enum rx_map_method method, const struct rx_map_opts *o,
                                 const struct rx_render_params *rp, struct rx_tryon *out,
                                 size_t *failed)
{
	struct pool_job jobs[RX_TRYON_MAX_WORKERS];
	enum rx_status st;
	int share;

	if (!p || !ms || !s || !g || !o || !out || n == 0 || n > (size_t)p->n)
		return rx_error(p ? p->ctx : NULL, RX_ERR_INVALID_ARG,
		                "try-on pool: %zu garments for %d workers", n, p ? p->n : 0);
	for (size_t k = 0; k < n; k++)
		memset(&out[k], 0, sizeof(out[k]));
	if (o->impl != RX_IMPL_CPU)
		return rx_error(p->ctx, RX_ERR_UNSUPPORTED,
		                "try-on pool: compute on %s; several garments at once need the CPU",
		                rx_impl_name(o->impl));
	if ((st = rx_map_scene_prepare(ms, method)) != RX_OK)
		return st;
	/* The CPUs of ctx shared among the garments of this call. */
	share = rx_ctx_threads(p->ctx) / (int)n;
	for (size_t k = 0; k < n; k++) {
		rx_ctx_set_threads(p->wctx[k], share > 1 ? share : 1);
		rx_ctx_clear_error(p->wctx[k]);
		jobs[k] = (struct pool_job){p, p->wctx[k], ms,      s,     g[k], method,
		                            o, rp,         &out[k], RX_OK, ""};
	}
	rx_par_run(n, pool_job_run, jobs, sizeof(jobs[0]));
	for (size_t k = 0; k < n; k++) {
		if (jobs[k].st == RX_OK)
			continue;
		st = rx_error(p->ctx, jobs[k].st, "%s", jobs[k].msg);
		if (failed)
			*failed = k;
		for (size_t i = 0; i < n; i++)
			rx_tryon_free(&out[i]);
		return st;
	}
	return RX_OK;
}
