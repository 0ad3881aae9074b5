/* retex worker's insides, for host/worker only (worker.h). */
#ifndef RX_WORKER_IMPL_H
#define RX_WORKER_IMPL_H

#include "serve/store.h"
#include "worker/heartbeat.h"
#include "worker/redis.h"
#include "worker/worker.h"

#define RX_WORKER_METHODS                                                                          \
	7 /* default, geodesic, euclidean, region, cpd, nricp, isometric: an engine each, made on  \
	     use */

struct rx_worker {
	struct rx_worker_opts o;
	struct rx_ctx *ctx;  /* borrowed: setup errors and the one a run returns */
	struct rx_ctx *jctx; /* owned: each job's errors (cleared between jobs) */
	struct rx_engine *eng[RX_WORKER_METHODS]; /* by rx_worker_methods */
	int def;                                  /* the default method's */
	struct rx_store *store;
	struct rx_redis r;
	struct rx_heartbeat hb;          /* keeps the job in hand from a takeover */
	char consumer[128], errors[256]; /* errors: hash of the last error per pending job */
	char cursor[64];                 /* XAUTOCLAIM's, kept between calls */
	int stopping;
	unsigned long ok, failed, retried, dead, claimed, reconnects;
	double busy_ms, tryon_ms;
};

extern const char *const rx_worker_methods[RX_WORKER_METHODS];

/* How handling an entry ended. */
enum rx_job_end {
	RX_JOB_DONE, /* answered and acknowledged (or dead-lettered) */
	RX_JOB_LEFT, /* left pending for another delivery */
	RX_JOB_LOST, /* the connection went away before it was acknowledged */
};

/* One stream entry (id, its field/value array) delivered the deliveries-th
 * time (job.c). */
enum rx_job_end rx_worker_job(struct rx_worker *w, const char *id, const redisReply *fields,
                              long long deliveries);
/* Waits out a lost connection: reconnects with backoff, makes the group.
 * 0 when connected, 1 when poll() asked to stop first, -1 on an error a
 * retry cannot mend (on w->ctx). */
int rx_worker_reconnect(struct rx_worker *w);

#endif
