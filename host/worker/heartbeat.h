/*
 * retex worker's heartbeat: while a job runs, a thread of its own resets
 * the job's idle time in the pending list every claim_ms / 3 (XCLAIM ...
 * JUSTID on its own connection, which counts no delivery), so XAUTOCLAIM
 * takes a job only from a worker that stopped beating: a dead one, not a
 * slow one. For host/worker only; begin/end from the worker's thread.
 */
#ifndef RX_WORKER_HEARTBEAT_H
#define RX_WORKER_HEARTBEAT_H

#include <pthread.h>

#include "worker/redis.h"

struct rx_heartbeat {
	pthread_t th;
	pthread_mutex_t m;
	pthread_cond_t cv;
	int started, quit, active, period_ms;
	struct rx_redis r; /* the thread's own */
	char stream[256], group[256], consumer[128], id[64];
	unsigned long beats;
};

/* Starts the thread (errors on ctx). */
enum rx_status rx_heartbeat_start(struct rx_ctx *ctx, struct rx_heartbeat *hb, const char *url,
                                  const char *stream, const char *group, const char *consumer,
                                  int claim_ms);
/* Beats for job id from now until rx_heartbeat_end. */
void rx_heartbeat_begin(struct rx_heartbeat *hb, const char *id);
void rx_heartbeat_end(struct rx_heartbeat *hb);
/* Stops and joins the thread (a heartbeat never started is fine). */
void rx_heartbeat_stop(struct rx_heartbeat *hb);

#endif
