/* retex worker's heartbeat (heartbeat.h). */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "core/rx.h"
#include "worker/heartbeat.h"

static void deadline(struct timespec *ts, int ms)
{
	clock_gettime(CLOCK_REALTIME, ts);
	ts->tv_sec += ms / 1000;
	ts->tv_nsec += (long)(ms % 1000) * 1000000L;
	if (ts->tv_nsec >= 1000000000L) {
		ts->tv_sec++;
		ts->tv_nsec -= 1000000000L;
	}
}

static void *beat(void *arg)
{
	struct rx_heartbeat *hb = arg;
	sigset_t all;

	/* The command's signals are for its main thread. */
	sigfillset(&all);
	pthread_sigmask(SIG_BLOCK, &all, NULL);
	pthread_mutex_lock(&hb->m);
	while (!hb->quit) {
		struct timespec ts;
		char id[64];
		redisReply *rep;
		deadline(&ts, hb->period_ms);
		while (!hb->quit && pthread_cond_timedwait(&hb->cv, &hb->m, &ts) != ETIMEDOUT)
			;
		if (hb->quit || !hb->active)
			continue;
		snprintf(id, sizeof(id), "%s", hb->id);
		pthread_mutex_unlock(&hb->m);
		/* A lost connection is tried again at the next beat; a missed
		 * beat or two costs nothing while claim_ms is three beats. */
		if (!hb->r.c)
			rx_redis_connect(NULL, &hb->r);
		rep = rx_redis_cmd(&hb->r, "XCLAIM %s %s %s 0 %s JUSTID", hb->stream, hb->group,
		                   hb->consumer, id);
		freeReplyObject(rep);
		pthread_mutex_lock(&hb->m);
		hb->beats++;
	}
	pthread_mutex_unlock(&hb->m);
	return NULL;
}

enum rx_status rx_heartbeat_start(struct rx_ctx *ctx, struct rx_heartbeat *hb, const char *url,
                                  const char *stream, const char *group, const char *consumer,
                                  int claim_ms)
{
	enum rx_status st;

	memset(hb, 0, sizeof(*hb));
	if ((st = rx_redis_init(ctx, &hb->r, url, 5000)) != RX_OK)
		return st;
	snprintf(hb->stream, sizeof(hb->stream), "%s", stream);
	snprintf(hb->group, sizeof(hb->group), "%s", group);
	snprintf(hb->consumer, sizeof(hb->consumer), "%s", consumer);
	hb->period_ms = claim_ms / 3 > 10 ? claim_ms / 3 : 10;
	if (pthread_mutex_init(&hb->m, NULL))
		return rx_error(ctx, RX_ERR_NOMEM, "worker: no lock for the heartbeat");
	if (pthread_cond_init(&hb->cv, NULL)) {
		pthread_mutex_destroy(&hb->m);
		return rx_error(ctx, RX_ERR_NOMEM, "worker: no condition for the heartbeat");
	}
	if (pthread_create(&hb->th, NULL, beat, hb)) {
		pthread_cond_destroy(&hb->cv);
		pthread_mutex_destroy(&hb->m);
		return rx_error(ctx, RX_ERR_NOMEM, "worker: no heartbeat thread");
	}
	hb->started = 1;
	return RX_OK;
}

void rx_heartbeat_begin(struct rx_heartbeat *hb, const char *id)
{
	if (!hb->started)
		return;
	pthread_mutex_lock(&hb->m);
	snprintf(hb->id, sizeof(hb->id), "%s", id);
	hb->active = 1;
	pthread_mutex_unlock(&hb->m);
}

void rx_heartbeat_end(struct rx_heartbeat *hb)
{
	if (!hb->started)
		return;
	pthread_mutex_lock(&hb->m);
	hb->active = 0;
	pthread_mutex_unlock(&hb->m);
}

void rx_heartbeat_stop(struct rx_heartbeat *hb)
{
	if (!hb->started)
		return;
	pthread_mutex_lock(&hb->m);
	hb->quit = 1;
	pthread_cond_signal(&hb->cv);
	pthread_mutex_unlock(&hb->m);
	pthread_join(hb->th, NULL);
	pthread_cond_destroy(&hb->cv);
	pthread_mutex_destroy(&hb->m);
	rx_redis_close(&hb->r);
	hb->started = 0;
}
