/* Fork-join over the CPUs (par.h), on helper threads kept for the process.
 *
 * A frame of the default method forks ~60 times (its refinement's rounds);
 * starting and joining a thread each time took ~50 us here, and each new
 * thread faulted its stack in again. So a helper, once started, waits for
 * its next job instead of exiting. Helpers live in a static table (no
 * allocation: nothing for fault injection to count), are taken idle ones
 * first, and are started only when none is idle, up to POOL_MAX; past
 * that a job runs on its caller's thread, as when a thread cannot start. */
#include <pthread.h>
#include <string.h>

#include "core/par.h"

#define POOL_MAX 64

struct par_call {
	pthread_cond_t done;
	int left; /* jobs handed to helpers and not finished */
};

struct helper {
	pthread_cond_t wake;
	void (*fn)(void *job); /* the job to run; NULL while idle */
	void *job;
	struct par_call *call;
	struct helper *next; /* on the idle list */
};

/* One lock for the idle list, every helper's hand-over and every call's
 * count: a hand-over is a few stores, so one lock is never contended for
 * long. */
static pthread_mutex_t pool_lock = PTHREAD_MUTEX_INITIALIZER;
static struct helper pool[POOL_MAX];
static struct helper *idle;
static int started;
static pthread_once_t fork_once = PTHREAD_ONCE_INIT;

/* A child of fork() has none of the helpers: it starts its own. */
static void fork_prepare(void)
{
	pthread_mutex_lock(&pool_lock);
}

static void fork_parent(void)
{
	pthread_mutex_unlock(&pool_lock);
}

static void fork_child(void)
{
	pthread_mutex_init(&pool_lock, NULL);
	memset(pool, 0, sizeof(pool));
	idle = NULL;
	started = 0;
}

static void fork_register(void)
{
	pthread_atfork(fork_prepare, fork_parent, fork_child);
}

static void *helper_main(void *arg)
{
	struct helper *h = arg;

	pthread_mutex_lock(&pool_lock);
	for (;;) {
		void (*fn)(void *job);
		void *job;
		struct par_call *call;

		while (!h->fn)
			pthread_cond_wait(&h->wake, &pool_lock);
		fn = h->fn;
		job = h->job;
		call = h->call;
		h->fn = NULL;
		pthread_mutex_unlock(&pool_lock);
		fn(job);
		pthread_mutex_lock(&pool_lock);
		/* idle again before the caller hears: its next fork finds it */
		h->next = idle;
		idle = h;
		if (--call->left == 0)
			pthread_cond_signal(&call->done);
	}
	return NULL;
}

/* An idle helper, or a new one; NULL when none can be had. Under the lock. */
static struct helper *take_helper(void)
{
	struct helper *h = idle;
	pthread_attr_t attr;
	pthread_t tid;
	int ok;

	if (h) {
		idle = h->next;
		return h;
	}
	if (started == POOL_MAX)
		return NULL;
	h = &pool[started];
	if (pthread_cond_init(&h->wake, NULL))
		return NULL;
	if (pthread_attr_init(&attr)) {
		pthread_cond_destroy(&h->wake);
		return NULL;
	}
	pthread_attr_setdetachstate(&attr, PTHREAD_CREATE_DETACHED);
	/* it blocks on the lock the caller holds until its job is set */
	ok = pthread_create(&tid, &attr, helper_main, h) == 0;
	pthread_attr_destroy(&attr);
	if (!ok) {
		pthread_cond_destroy(&h->wake);
		return NULL;
	}
	started++;
	return h;
}

size_t rx_par_threads(const struct rx_ctx *ctx, size_t tasks)
{
	size_t nt = (size_t)rx_ctx_threads(ctx);

	if (nt > RX_PAR_MAX_THREADS)
		nt = RX_PAR_MAX_THREADS;
	if (nt > tasks)
		nt = tasks;
	return nt ? nt : 1;
}

void rx_par_run(size_t nt, void (*fn)(void *job), void *jobs, size_t job_size)
{
	struct par_call call = {.left = 0};
	int inline_job[RX_PAR_MAX_THREADS] = {0};
	char *base = jobs;

	if (nt > RX_PAR_MAX_THREADS)
		nt = RX_PAR_MAX_THREADS;
	if (nt <= 1) {
		if (nt)
			fn(base);
		return;
	}
	pthread_once(&fork_once, fork_register);
	if (pthread_cond_init(&call.done, NULL)) {
		for (size_t k = 0; k < nt; k++)
			fn(base + k * job_size);
		return;
	}
	pthread_mutex_lock(&pool_lock);
	for (size_t k = 1; k < nt; k++) {
		struct helper *h = take_helper();
		if (!h) {
			inline_job[k] = 1;
			continue;
		}
		h->fn = fn;
		h->job = base + k * job_size;
		h->call = &call;
		call.left++;
		pthread_cond_signal(&h->wake);
	}
	pthread_mutex_unlock(&pool_lock);
	fn(base);
	for (size_t k = 1; k < nt; k++)
		if (inline_job[k])
			fn(base + k * job_size);
	/* The last helper signals under the lock: once this thread holds it
	 * with nothing left, no helper touches call again. */
	pthread_mutex_lock(&pool_lock);
	while (call.left)
		pthread_cond_wait(&call.done, &pool_lock);
	pthread_mutex_unlock(&pool_lock);
	pthread_cond_destroy(&call.done);
}
