/* retex serve: the workers, admission and metrics (serve_impl.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "core/rx.h"
#include "serve/serve_impl.h"
#include "serve/store.h"

static const char *const route_names[RT_COUNT] = {
        "healthz", "readyz", "metrics", "garments_get", "garments_post", "tryon", "other"};
static const double bucket_s[RX_SERVE_BUCKETS] = {0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 30, 60};
static const char *const stage_names[8] = {"segment",  "mesh", "geodesic", "segment_garment",
                                           "register", "tps",  "render",   NULL};

enum rx_status rx_serve_alloc(struct rx_ctx *ctx, const struct rx_serve_opts *o,
                              struct rx_serve **out)
{
	struct rx_serve *s = rx_alloc_array(1, sizeof(*s));

	*out = NULL;
	if (!s)
		return rx_error(ctx, RX_ERR_NOMEM, "serve: out of memory");
	s->o = *o;
	if (pthread_mutex_init(&s->lock, NULL)) {
		free(s);
		return rx_error(ctx, RX_ERR_NOMEM, "serve: no lock");
	}
	if (pthread_cond_init(&s->free_worker, NULL)) {
		pthread_mutex_destroy(&s->lock);
		free(s);
		return rx_error(ctx, RX_ERR_NOMEM, "serve: no condition");
	}
	if ((o->token && !(s->token = rx_strdup(o->token))) ||
	    !(s->w = rx_alloc_array((size_t)o->workers, sizeof(*s->w))) ||
	    !(s->slots = rx_alloc_array((size_t)(o->workers + o->queue), sizeof(*s->slots)))) {
		rx_serve_free(s);
		return rx_error(ctx, RX_ERR_NOMEM, "serve: out of memory");
	}
	s->o.token = NULL; /* the copy is s->token */
	*out = s;
	return RX_OK;
}

enum rx_status rx_serve_workers(struct rx_ctx *ctx, struct rx_serve *s)
{
	int share = rx_ctx_threads(ctx) / s->o.workers;
	enum rx_status st;

	for (int i = 0; i < s->o.workers; i++) {
		struct worker *w = &s->w[i];
		if ((st = rx_ctx_create(&w->ctx)) != RX_OK)
			return rx_error(ctx, st, "serve: out of memory");
		s->n_workers = i + 1;
		rx_ctx_set_threads(w->ctx, share > 1 ? share : 1);
		if ((st = rx_engine_create(w->ctx, &s->o.engine, &w->e)) != RX_OK)
			return rx_error(ctx, st, "serve: worker %d: %s", i, rx_ctx_errmsg(w->ctx));
	}
	for (int i = 0; i < s->o.workers + s->o.queue; i++) {
		if ((st = rx_ctx_create(&s->slots[i].ctx)) != RX_OK)
			return rx_error(ctx, st, "serve: out of memory");
		s->n_slots = i + 1;
		/* PNG decode (the colour beside the rest) and encode */
		rx_ctx_set_threads(s->slots[i].ctx, rx_ctx_threads(ctx) > 1 ? 2 : 1);
	}
	return RX_OK;
}

void rx_serve_free(struct rx_serve *s)
{
	if (!s)
		return;
	for (int i = 0; i < s->n_workers; i++) {
		rx_engine_destroy(s->w[i].e);
		rx_ctx_destroy(s->w[i].ctx);
	}
	for (int i = 0; i < s->n_slots; i++)
		rx_ctx_destroy(s->slots[i].ctx);
	rx_store_close(s->store);
	pthread_cond_destroy(&s->free_worker);
	pthread_mutex_destroy(&s->lock);
	free(s->w);
	free(s->slots);
	free(s->token);
	free(s);
}

int rx_serve_in_flight(struct rx_serve *s)
{
	int n;

	pthread_mutex_lock(&s->lock);
	n = s->admitted;
	pthread_mutex_unlock(&s->lock);
	return n;
}

int rx_serve_full(struct rx_serve *s)
{
	int full;

	pthread_mutex_lock(&s->lock);
	full = s->admitted >= s->n_workers + s->o.queue;
	pthread_mutex_unlock(&s->lock);
	return full;
}

struct slot *rx_serve_admit(struct rx_serve *s)
{
	struct slot *sl = NULL;

	pthread_mutex_lock(&s->lock);
	/* admitted < n_slots: a slot is free. n_slots is 0 until the workers
	 * are up. */
	if (s->admitted < s->n_workers + s->o.queue && s->admitted < s->n_slots) {
		for (int i = 0; i < s->n_slots && !sl; i++)
			if (!s->slots[i].busy)
				sl = &s->slots[i];
		sl->busy = 1;
		s->admitted++;
	}
	pthread_mutex_unlock(&s->lock);
	return sl;
}

struct worker *rx_serve_turn(struct rx_serve *s)
{
	struct worker *w = NULL;
	unsigned long ticket;

	pthread_mutex_lock(&s->lock);
	ticket = s->next_ticket++;
	/* First come, first served: a condition variable wakes any waiter, so
	 * without tickets a request could wait behind later ones (a p99 many
	 * times the queue's length). */
	s->waiting++;
	while (s->running >= s->n_workers || ticket != s->started)
		pthread_cond_wait(&s->free_worker, &s->lock);
	s->waiting--;
	s->started++;
	for (int i = 0; i < s->n_workers && !w; i++)
		if (!s->w[i].busy)
			w = &s->w[i];
	w->busy = 1;
	s->running++;
	/* With another worker free, the next ticket may start too. */
	if (s->running < s->n_workers)
		pthread_cond_broadcast(&s->free_worker);
	pthread_mutex_unlock(&s->lock);
	return w;
}

void rx_serve_release(struct rx_serve *s, struct worker *w)
{
	pthread_mutex_lock(&s->lock);
	rx_ctx_clear_error(w->ctx);
	w->busy = 0;
	s->running--;
	/* Every waiter checks its ticket; only the next one runs. */
	pthread_cond_broadcast(&s->free_worker);
	pthread_mutex_unlock(&s->lock);
}

void rx_serve_leave(struct rx_serve *s, struct slot *sl)
{
	pthread_mutex_lock(&s->lock);
	rx_ctx_clear_error(sl->ctx);
	sl->busy = 0;
	s->admitted--;
	pthread_mutex_unlock(&s->lock);
}

/* Bad input is the client's (4xx); the rest is the server's (5xx). */
int rx_serve_http_status(enum rx_status st)
{
	switch (st) {
	case RX_ERR_INVALID_ARG:
	case RX_ERR_FORMAT:
	case RX_ERR_UNSUPPORTED: return 422;
	case RX_ERR_LIMIT: return 413;
	case RX_ERR_NOT_CONVERGED:
	case RX_ERR_SINGULAR: return 422; /* inputs the method cannot map (a degenerate contour) */
	case RX_ERR_NOMEM: return 503;
	default: return 500;
	}
}

void rx_serve_count(struct rx_serve *s, int route, int code, double ms)
{
	pthread_mutex_lock(&s->lock);
	for (int i = 0; i < RX_SERVE_CODES; i++)
		if (s->codes[route][i] == code || !s->codes[route][i]) {
			s->codes[route][i] = code;
			s->counts[route][i]++;
			break;
		}
	if (route == RT_TRYON && code == 200) {
		int b = 0;
		while (b < RX_SERVE_BUCKETS && ms / 1000.0 > bucket_s[b])
			b++;
		s->tryon_buckets[b]++;
		s->tryon_sum_s += ms / 1000.0;
		s->tryon_n++;
	}
	pthread_mutex_unlock(&s->lock);
}

/* The stage times of one result's report into the totals. */
void rx_serve_stages(struct rx_serve *s, const char *report)
{
	cJSON *j = cJSON_Parse(report);
	const cJSON *g = cJSON_GetObjectItemCaseSensitive(j, "stages_ms");
	const cJSON *sc = cJSON_GetObjectItemCaseSensitive(
	        cJSON_GetObjectItemCaseSensitive(j, "scene"), "stages_ms");

	pthread_mutex_lock(&s->lock);
	for (int i = 0; stage_names[i]; i++) {
		const cJSON *v = cJSON_GetObjectItemCaseSensitive(i < 3 ? sc : g, stage_names[i]);
		if (cJSON_IsNumber(v))
			s->stage_s[i] += v->valuedouble / 1000.0;
	}
	pthread_mutex_unlock(&s->lock);
	cJSON_Delete(j);
}

static double resident_mb(void)
{
	FILE *f = fopen("/proc/self/status", "r");
	char line[256];
	double kb = 0;

	if (!f)
		return 0;
	while (fgets(line, sizeof(line), f))
		if (!strncmp(line, "VmRSS:", 6))
			kb = strtod(line + 6, NULL);
	fclose(f);
	return kb * 1024.0;
}

char *rx_serve_metrics(struct rx_serve *s)
{
	size_t cap = 16384, len = 0;
	char *m = rx_malloc_array(cap, 1);
	unsigned long hits, misses, fhits, fmisses, frejected, cum = 0;
	size_t bytes, n;

#define P(...) (len += (size_t)snprintf(m + len, len < cap ? cap - len : 0, __VA_ARGS__))
	if (!m)
		return NULL;
	rx_store_stats(s->store, &hits, &misses, &bytes, &n);
	rx_store_file_stats(s->store, &fhits, &fmisses, &frejected);
	pthread_mutex_lock(&s->lock);
	P("# TYPE retex_requests_total counter\n");
	for (int r = 0; r < RT_COUNT; r++)
		for (int i = 0; i < RX_SERVE_CODES && s->codes[r][i]; i++)
			P("retex_requests_total{route=\"%s\",code=\"%d\"} %lu\n", route_names[r],
			  s->codes[r][i], s->counts[r][i]);
	P("# TYPE retex_tryon_seconds histogram\n");
	for (int b = 0; b < RX_SERVE_BUCKETS; b++) {
		cum += s->tryon_buckets[b];
		P("retex_tryon_seconds_bucket{le=\"%g\"} %lu\n", bucket_s[b], cum);
	}
	cum += s->tryon_buckets[RX_SERVE_BUCKETS];
	P("retex_tryon_seconds_bucket{le=\"+Inf\"} %lu\n", cum);
	P("retex_tryon_seconds_sum %.6f\nretex_tryon_seconds_count %lu\n", s->tryon_sum_s,
	  s->tryon_n);
	P("# TYPE retex_stage_seconds_total counter\n");
	for (int i = 0; stage_names[i]; i++)
		P("retex_stage_seconds_total{stage=\"%s\"} %.6f\n", stage_names[i], s->stage_s[i]);
	P("# TYPE retex_queue_depth gauge\nretex_queue_depth %d\n", s->waiting);
	P("# TYPE retex_in_flight gauge\nretex_in_flight %d\n", s->running);
	pthread_mutex_unlock(&s->lock);
	P("# TYPE retex_garment_cache_hits_total counter\nretex_garment_cache_hits_total %lu\n",
	  hits);
	P("# TYPE retex_garment_cache_misses_total counter\nretex_garment_cache_misses_total %lu\n",
	  misses);
	P("# TYPE retex_garment_cache_bytes gauge\nretex_garment_cache_bytes %zu\n", bytes);
	P("# TYPE retex_garments gauge\nretex_garments %zu\n", n);
	P("# TYPE retex_garment_part_file_hits_total counter\n"
	  "retex_garment_part_file_hits_total %lu\n",
	  fhits);
	P("# TYPE retex_garment_part_file_misses_total counter\n"
	  "retex_garment_part_file_misses_total %lu\n",
	  fmisses);
	P("# TYPE retex_garment_part_file_rejected_total counter\n"
	  "retex_garment_part_file_rejected_total %lu\n",
	  frejected);
	P("# TYPE retex_request_body_bytes gauge\nretex_request_body_bytes %zu\n",
	  atomic_load(&s->body_bytes));
	P("# TYPE retex_resident_bytes gauge\nretex_resident_bytes %.0f\n", resident_mb());
#undef P
	if (len >= cap) {
		free(m);
		return NULL;
	}
	return m;
}
