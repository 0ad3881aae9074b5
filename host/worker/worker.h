/*
 * retex worker: try-ons from a Redis stream with a consumer group
 * (docs/scaling.md). Each job is a stream entry (color, depth, optional ir,
 * mask, intrinsics, depth_unit_m, joints, method, one or more garment ids,
 * reply); its result goes to the job's reply stream (job, status, one png a
 * garment in order, report, or error and field) before the job is
 * acknowledged: at-least-once, and a job delivered again writes the same
 * result under the same job id. Jobs a dead consumer left pending are
 * taken over with XAUTOCLAIM after claim_ms; a job delivered more than
 * max_deliveries times goes to the dead-letter stream with its error.
 * Garments come from a Redis hash (id -> photo bytes, id:type, id:mask),
 * kept decoded in the worker's store (serve/store.h).
 *
 * Library code: nothing here prints or touches signals. The command
 * (host/cli/cmd_worker.c) turns SIGTERM and SIGUSR1 into poll()'s answers.
 * One worker is used by one thread.
 */
#ifndef RX_WORKER_WORKER_H
#define RX_WORKER_WORKER_H

#include <stddef.h>

#include "retex.h"

struct rx_worker_opts {
	const char *redis;    /* redis://HOST:PORT[/DB] */
	const char *stream;   /* "retex:jobs" */
	const char *group;    /* "retex" */
	const char *consumer; /* NULL: host name and process id */
	const char *dead;     /* "retex:dead" */
	const char *garments; /* "retex:garments" */
	int claim_ms;         /* a pending job idle this long is taken over (30000) */
	int max_deliveries;   /* deliveries before the dead letters (3) */
	int block_ms;         /* XREADGROUP BLOCK; also poll()'s period (500) */
	int result_ttl_s;     /* EXPIRE of a reply stream after each result (3600; 0: none) */
	size_t max_job_bytes; /* a job's fields together (64 MiB) */
	size_t cache_bytes;   /* garment store budget (256 MiB; 0: none) */
	struct rx_engine_opts engine;
	/* Called between jobs and after each empty wait: nonzero stops the
	 * worker (the job in hand is finished and acknowledged first). */
	int (*poll)(void *user);
	void *user;
};
void rx_worker_defaults(struct rx_worker_opts *o);

struct rx_worker;

/* Checks o, makes the engine and the store; connects on the first run.
 * Errors on ctx (borrowed; outlives the worker). */
enum rx_status rx_worker_create(struct rx_ctx *ctx, const struct rx_worker_opts *o,
                                struct rx_worker **out);
/* Serves jobs until poll() asks to stop; Redis going away is waited out
 * (reconnects with backoff). RX_OK after a stop; an error only for what a
 * retry cannot mend (the stream key holds another type). */
enum rx_status rx_worker_run(struct rx_worker *w);
/* Prometheus-style counters (jobs by outcome, takeovers, reconnects,
 * seconds busy, garment cache): a malloc'ed string, NULL without memory. */
char *rx_worker_metrics(struct rx_worker *w);
void rx_worker_destroy(struct rx_worker *w); /* NULL is fine */

/* redis://HOST:PORT[/DB] into host (n bytes), port, db: 0 or -1. */
int rx_redis_url_parse(const char *url, char *host, size_t n, int *port, int *db);

#endif
