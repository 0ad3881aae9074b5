/* retex worker: the loop, the connection and the counters (worker.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "core/rx.h"
#include "worker/worker_impl.h"

const char *const rx_worker_methods[RX_WORKER_METHODS] = {
        "default", "geodesic", "euclidean", "region", "cpd", "nricp", "isometric"};

void rx_worker_defaults(struct rx_worker_opts *o)
{
	memset(o, 0, sizeof(*o));
	o->stream = "retex:jobs";
	o->group = "retex";
	o->dead = "retex:dead";
	o->garments = "retex:garments";
	o->claim_ms = 30000;
	o->max_deliveries = 3;
	o->block_ms = 500;
	o->result_ttl_s = 3600;
	o->max_job_bytes = 64u << 20;
	o->cache_bytes = 256u << 20;
	rx_engine_defaults(&o->engine);
}

/* The store's loader: HMGET garments ID ID:type ID:mask, then the photo's
 * item. A lost connection is RX_ERR_IO (the job is tried again). */
static enum rx_status load_garment(void *user, struct rx_ctx *ctx, const char *id,
                                   struct rx_item **out)
{
	struct rx_worker *w = user;
	redisReply *rep =
	        rx_redis_cmd(&w->r, "HMGET %s %s %s:type %s:mask", w->o.garments, id, id, id);
	struct rx_blob photo = {0}, mask = {0};
	enum rx_status st;

	if (!rep)
		return rx_error(ctx, RX_ERR_IO, "garment '%s': redis connection lost", id);
	if (rep->type != REDIS_REPLY_ARRAY || rep->elements != 3) {
		st = rx_error(ctx, RX_ERR_IO, "garment '%s': %s: %s", id, w->o.garments,
		              rep->type == REDIS_REPLY_ERROR ? rep->str : "not a hash");
	} else if (rep->element[0]->type != REDIS_REPLY_STRING ||
	           rep->element[1]->type != REDIS_REPLY_STRING) {
		st = rx_error(ctx, RX_ERR_INVALID_ARG, "garment '%s': no such garment in %s", id,
		              w->o.garments);
	} else {
		photo.data = rep->element[0]->str;
		photo.size = rep->element[0]->len;
		if (rep->element[2]->type == REDIS_REPLY_STRING) {
			mask.data = rep->element[2]->str;
			mask.size = rep->element[2]->len;
		}
		st = rx_item_from_photo(ctx, &photo, rep->element[1]->str, &mask, out);
		if (st != RX_OK)
			rx_ctx_prefix_error(ctx, "garment '%s': ", id);
	}
	freeReplyObject(rep);
	return st;
}

enum rx_status rx_worker_create(struct rx_ctx *ctx, const struct rx_worker_opts *o,
                                struct rx_worker **out)
{
	struct rx_worker *w;
	enum rx_status st;
	char host[64] = "worker";

	*out = NULL;
	if (o->claim_ms < 1 || o->max_deliveries < 1 || o->block_ms < 1 || !o->stream ||
	    !o->group || !o->dead || !o->garments)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "worker: claim_ms, max_deliveries and block_ms must be >= 1");
	if (!(w = rx_alloc_array(1, sizeof(*w))))
		return rx_error(ctx, RX_ERR_NOMEM, "worker: out of memory");
	w->o = *o;
	w->ctx = ctx;
	/* The reply time-out outlasts a BLOCK, so a quiet queue is not a lost
	 * connection. */
	if ((st = rx_redis_init(ctx, &w->r, o->redis, o->block_ms + 5000)) != RX_OK)
		goto fail;
	gethostname(host, sizeof(host) - 1);
	if (o->consumer)
		snprintf(w->consumer, sizeof(w->consumer), "%.127s", o->consumer);
	else
		snprintf(w->consumer, sizeof(w->consumer), "%.63s-%ld", host, (long)getpid());
	snprintf(w->errors, sizeof(w->errors), "%.200s:errors", o->stream);
	snprintf(w->cursor, sizeof(w->cursor), "0-0");
	if ((st = rx_heartbeat_start(ctx, &w->hb, o->redis, o->stream, o->group, w->consumer,
	                             o->claim_ms)) != RX_OK)
		goto fail;
	if ((st = rx_ctx_create(&w->jctx)) != RX_OK) {
		st = rx_error(ctx, st, "worker: out of memory");
		goto fail;
	}
	rx_ctx_set_threads(w->jctx, rx_ctx_threads(ctx));
	/* The default method's engine now: devices and kernels warm before the
	 * first job, and a bad device is the command's error, not a job's. */
	while (w->def < RX_WORKER_METHODS - 1 && o->engine.method &&
	       strcmp(o->engine.method, rx_worker_methods[w->def]))
		w->def++;
	if (o->engine.method && strcmp(o->engine.method, rx_worker_methods[w->def])) {
		st = rx_error(ctx, RX_ERR_INVALID_ARG,
		              "worker: method '%.64s': default, geodesic, euclidean, region, cpd "
		              "or nricp",
		              o->engine.method);
		goto fail;
	}
	if ((st = rx_engine_create(w->jctx, &o->engine, &w->eng[w->def])) != RX_OK) {
		st = rx_error(ctx, st, "worker: %s", rx_ctx_errmsg(w->jctx));
		goto fail;
	}
	if ((st = rx_store_open(ctx, NULL, o->cache_bytes, &o->engine, &w->store)) != RX_OK)
		goto fail;
	rx_store_set_loader(w->store, load_garment, w);
	*out = w;
	return RX_OK;
fail:
	rx_worker_destroy(w);
	return st;
}

void rx_worker_destroy(struct rx_worker *w)
{
	if (!w)
		return;
	rx_heartbeat_stop(&w->hb);
	rx_store_close(w->store);
	for (int i = 0; i < RX_WORKER_METHODS; i++)
		rx_engine_destroy(w->eng[i]);
	rx_ctx_destroy(w->jctx);
	rx_redis_close(&w->r);
	free(w);
}

static int poll_stop(struct rx_worker *w)
{
	if (!w->stopping && w->o.poll && w->o.poll(w->o.user))
		w->stopping = 1;
	return w->stopping;
}

static void sleep_ms(int ms)
{
	struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
	nanosleep(&ts, NULL);
}

int rx_worker_reconnect(struct rx_worker *w)
{
	int backoff = 50;

	for (;;) {
		redisReply *rep;
		if (poll_stop(w))
			return 1;
		if (rx_redis_connect(w->jctx, &w->r) == RX_OK) {
			/* The group from the stream's start: jobs added before the
			 * first worker came are served too. */
			rep = rx_redis_cmd(&w->r, "XGROUP CREATE %s %s 0 MKSTREAM", w->o.stream,
			                   w->o.group);
			if (rep && (rep->type != REDIS_REPLY_ERROR ||
			            rx_redis_is_error(rep, "BUSYGROUP"))) {
				freeReplyObject(rep);
				rx_ctx_clear_error(w->jctx);
				if (w->r.connects > 1)
					w->reconnects++;
				return 0;
			}
			if (rep) {
				rx_error(w->ctx, RX_ERR_INVALID_ARG,
				         "worker: XGROUP CREATE %s %s: %s", w->o.stream, w->o.group,
				         rep->str);
				freeReplyObject(rep);
				return -1;
			}
		}
		/* Redis away: try again, less often the longer it stays away. */
		for (int t = 0; t < backoff && !poll_stop(w); t += 50)
			sleep_ms(50);
		backoff = backoff < 2000 ? backoff * 2 : 2000;
	}
}

/* The first entry of an XREADGROUP or XAUTOCLAIM entry list: id and fields. */
static const redisReply *first_entry(const redisReply *list)
{
	const redisReply *e;

	if (!list || list->type != REDIS_REPLY_ARRAY || list->elements < 1)
		return NULL;
	e = list->element[0];
	if (e->type != REDIS_REPLY_ARRAY || e->elements != 2 ||
	    e->element[0]->type != REDIS_REPLY_STRING)
		return NULL;
	return e;
}

/* A job some dead consumer left pending for claim_ms, if any: taken over. */
static enum rx_job_end take_over(struct rx_worker *w, int *got)
{
	char min_idle[32];
	redisReply *rep, *pend;
	const redisReply *e;
	long long deliveries = 1;
	enum rx_job_end end = RX_JOB_DONE;

	*got = 0;
	snprintf(min_idle, sizeof(min_idle), "%d", w->o.claim_ms);
	rep = rx_redis_cmd(&w->r, "XAUTOCLAIM %s %s %s %s %s COUNT 1", w->o.stream, w->o.group,
	                   w->consumer, min_idle, w->cursor);
	if (!rep)
		return RX_JOB_LOST;
	if (rep->type == REDIS_REPLY_ARRAY && rep->elements >= 2 &&
	    rep->element[0]->type == REDIS_REPLY_STRING) {
		snprintf(w->cursor, sizeof(w->cursor), "%.63s", rep->element[0]->str);
		if ((e = first_entry(rep->element[1])) &&
		    e->element[1]->type == REDIS_REPLY_ARRAY) {
			*got = 1;
			w->claimed++;
			/* XAUTOCLAIM counted this delivery; XPENDING says how many. */
			pend = rx_redis_cmd(&w->r, "XPENDING %s %s %s %s 1", w->o.stream,
			                    w->o.group, e->element[0]->str, e->element[0]->str);
			if (!pend) {
				freeReplyObject(rep);
				return RX_JOB_LOST;
			}
			if (pend->type == REDIS_REPLY_ARRAY && pend->elements == 1 &&
			    pend->element[0]->elements == 4 &&
			    pend->element[0]->element[3]->type == REDIS_REPLY_INTEGER)
				deliveries = pend->element[0]->element[3]->integer;
			freeReplyObject(pend);
			end = rx_worker_job(w, e->element[0]->str, e->element[1], deliveries);
		}
	}
	freeReplyObject(rep);
	return end;
}

/* A new job, waiting up to block_ms for one. */
static enum rx_job_end read_new(struct rx_worker *w, int *nogroup)
{
	char block[32];
	redisReply *rep;
	const redisReply *s, *e;
	enum rx_job_end end = RX_JOB_DONE;

	*nogroup = 0;
	snprintf(block, sizeof(block), "%d", w->o.block_ms);
	rep = rx_redis_cmd(&w->r, "XREADGROUP GROUP %s %s COUNT 1 BLOCK %s STREAMS %s >",
	                   w->o.group, w->consumer, block, w->o.stream);
	if (!rep)
		return RX_JOB_LOST;
	*nogroup = rx_redis_is_error(rep, "NOGROUP");
	/* [[stream, [[id, [field, value, ...]]]]]; nil after an empty wait. */
	if (rep->type == REDIS_REPLY_ARRAY && rep->elements == 1 &&
	    rep->element[0]->type == REDIS_REPLY_ARRAY && rep->element[0]->elements == 2 &&
	    (s = rep->element[0]->element[1]) && (e = first_entry(s)) &&
	    e->element[1]->type == REDIS_REPLY_ARRAY)
		end = rx_worker_job(w, e->element[0]->str, e->element[1], 1);
	freeReplyObject(rep);
	return end;
}

enum rx_status rx_worker_run(struct rx_worker *w)
{
	for (;;) {
		enum rx_job_end end;
		int got = 0, nogroup = 0, rc;
		if (poll_stop(w))
			return RX_OK;
		if (!w->r.c) {
			if ((rc = rx_worker_reconnect(w)) != 0)
				return rc > 0 ? RX_OK : rx_ctx_errstatus(w->ctx);
			continue;
		}
		end = take_over(w, &got);
		if (end != RX_JOB_LOST && !got)
			end = read_new(w, &nogroup);
		/* The stream or group went (Redis restarted empty, a FLUSHALL):
		 * made again on the next round. */
		if (nogroup)
			rx_redis_close(&w->r);
		(void)end;
	}
}

char *rx_worker_metrics(struct rx_worker *w)
{
	size_t cap = 4096, len = 0, bytes, n;
	unsigned long hits, misses;
	char *m = rx_malloc_array(cap, 1);

	if (!m)
		return NULL;
	rx_store_stats(w->store, &hits, &misses, &bytes, &n);
#define P(...) (len += (size_t)snprintf(m + len, len < cap ? cap - len : 0, __VA_ARGS__))
	P("# TYPE retex_worker_jobs_total counter\n");
	P("retex_worker_jobs_total{outcome=\"ok\"} %lu\n", w->ok);
	P("retex_worker_jobs_total{outcome=\"error\"} %lu\n", w->failed);
	P("retex_worker_jobs_total{outcome=\"retry\"} %lu\n", w->retried);
	P("retex_worker_jobs_total{outcome=\"dead\"} %lu\n", w->dead);
	P("# TYPE retex_worker_claimed_total counter\nretex_worker_claimed_total %lu\n",
	  w->claimed);
	P("# TYPE retex_worker_reconnects_total counter\nretex_worker_reconnects_total %lu\n",
	  w->reconnects);
	P("# TYPE retex_worker_busy_seconds_total counter\nretex_worker_busy_seconds_total "
	  "%.6f\n",
	  w->busy_ms / 1000.0);
	P("# TYPE retex_worker_tryon_seconds_total counter\nretex_worker_tryon_seconds_total "
	  "%.6f\n",
	  w->tryon_ms / 1000.0);
	P("# TYPE retex_garment_cache_hits_total counter\nretex_garment_cache_hits_total %lu\n",
	  hits);
	P("# TYPE retex_garment_cache_misses_total counter\nretex_garment_cache_misses_total %lu\n",
	  misses);
	P("# TYPE retex_garment_cache_bytes gauge\nretex_garment_cache_bytes %zu\n", bytes);
#undef P
	if (len >= cap) {
		free(m);
		return NULL;
	}
	return m;
}
