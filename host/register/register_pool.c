/* A small persistent thread pool for the CPU registration: one evaluation
 * runs three parallel phases (two K products, the Gaussian sums), ~550 times
 * a run, and starting threads per phase cost more than a product. The
 * caller takes tasks too, and tasks are handed out one at a time under the
 * lock, so a worker that the scheduler has not woken yet (two cores shared
 * with other jobs) only means the caller does more of them; which thread
 * runs a task never changes its result. The caller takes tasks from the
 * front, workers from the back: with the same split each time, each core
 * keeps its part of K in its own cache. Workers spin briefly after a job
 * (the next phase usually follows within microseconds), then sleep. */
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>

#include "register/register_impl.h"

#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define RX_POOL_PAUSE() _mm_pause()
#else
#define RX_POOL_PAUSE() ((void)0)
#endif

/* Pause iterations before sleeping: ~340 µs on the 2-core Xeon (a pause
 * ~43 ns), longer than the L-BFGS step and line search between two
 * evaluations, so a worker is awake for the next phase. Quiet machine,
 * `retex bench register --runs 9`, cpu median: 500 pauses 56 ms (a sleeping
 * worker woke after the caller had done most tasks: 1 thread took 66 ms),
 * 2000 55 ms, 8000 45 ms, 20000 44 ms. Spinning costs other jobs time on a
 * loaded machine (2000 used ~8 % more CPU time there); a run ends its
 * spinning within a third of a millisecond. */
#define RX_POOL_SPIN 8000

struct rx_register_pool {
	pthread_mutex_t mu;
	pthread_cond_t wake, done;
	pthread_t tid[RX_REGISTER_MAX_THREADS];
	size_t nworkers;
	/* The job, under mu; gen and pending are also read without it while
	 * spinning. */
	atomic_uint gen;
	atomic_size_t pending; /* tasks not finished */
	void (*fn)(void *, size_t);
	void *arg;
	size_t lo, hi; /* tasks lo..hi−1 are not taken yet */
	int stop, sleepers;
};

/* Runs the current job's tasks until none is left, from the front or the
 * back; mu held on entry and exit. */
static void take_tasks(struct rx_register_pool *p, int front)
{
	while (p->lo < p->hi) {
		void (*fn)(void *, size_t) = p->fn;
		void *arg = p->arg;
		size_t t = front ? p->lo++ : --p->hi;
		pthread_mutex_unlock(&p->mu);
		fn(arg, t);
		pthread_mutex_lock(&p->mu);
		if (atomic_fetch_sub(&p->pending, 1) == 1)
			pthread_cond_signal(&p->done);
	}
}

static void *worker(void *arg)
{
	struct rx_register_pool *p = arg;
	unsigned seen = 0;

	for (;;) {
		for (int i = 0; i < RX_POOL_SPIN && atomic_load(&p->gen) == seen; i++)
			RX_POOL_PAUSE();
		pthread_mutex_lock(&p->mu);
		while (!p->stop && atomic_load(&p->gen) == seen) {
			p->sleepers++;
			pthread_cond_wait(&p->wake, &p->mu);
			p->sleepers--;
		}
		if (p->stop) {
			pthread_mutex_unlock(&p->mu);
			return NULL;
		}
		seen = atomic_load(&p->gen);
		take_tasks(p, 0);
		pthread_mutex_unlock(&p->mu);
	}
}

struct rx_register_pool *rx_register_pool_create(size_t nthreads)
{
	struct rx_register_pool *p;

	if (nthreads > RX_REGISTER_MAX_THREADS)
		nthreads = RX_REGISTER_MAX_THREADS;
	if (nthreads < 2 || !(p = rx_alloc_array(1, sizeof(*p))))
		return NULL;
	if (pthread_mutex_init(&p->mu, NULL)) {
		free(p);
		return NULL;
	}
	if (pthread_cond_init(&p->wake, NULL)) {
		pthread_mutex_destroy(&p->mu);
		free(p);
		return NULL;
	}
	if (pthread_cond_init(&p->done, NULL)) {
		pthread_cond_destroy(&p->wake);
		pthread_mutex_destroy(&p->mu);
		free(p);
		return NULL;
	}
	atomic_init(&p->gen, 0);
	atomic_init(&p->pending, 0);
	/* The caller is the first thread; a worker that cannot start leaves
	 * its share to the others. */
	while (p->nworkers + 1 < nthreads &&
	       pthread_create(&p->tid[p->nworkers], NULL, worker, p) == 0)
		p->nworkers++;
	if (!p->nworkers) {
		rx_register_pool_destroy(p);
		return NULL;
	}
	return p;
}

size_t rx_register_pool_threads(const struct rx_register_pool *p)
{
	return p ? p->nworkers + 1 : 1;
}

void rx_register_pool_run(struct rx_register_pool *p, void (*fn)(void *, size_t), void *arg,
                          size_t ntasks)
{
	if (!p || ntasks < 2) {
		for (size_t t = 0; t < ntasks; t++)
			fn(arg, t);
		return;
	}
	pthread_mutex_lock(&p->mu);
	p->fn = fn;
	p->arg = arg;
	p->lo = 0;
	p->hi = ntasks;
	atomic_store(&p->pending, ntasks);
	atomic_fetch_add(&p->gen, 1);
	if (p->sleepers)
		pthread_cond_broadcast(&p->wake);
	take_tasks(p, 1);
	/* The tasks still running are the workers'; they finish in about the
	 * time this thread took for its own. */
	pthread_mutex_unlock(&p->mu);
	for (int i = 0; i < RX_POOL_SPIN && atomic_load(&p->pending); i++)
		RX_POOL_PAUSE();
	pthread_mutex_lock(&p->mu);
	while (atomic_load(&p->pending))
		pthread_cond_wait(&p->done, &p->mu);
	pthread_mutex_unlock(&p->mu);
}

void rx_register_pool_destroy(struct rx_register_pool *p)
{
	if (!p)
		return;
	pthread_mutex_lock(&p->mu);
	p->stop = 1;
	pthread_cond_broadcast(&p->wake);
	pthread_mutex_unlock(&p->mu);
	for (size_t k = 0; k < p->nworkers; k++)
		pthread_join(p->tid[k], NULL);
	pthread_cond_destroy(&p->done);
	pthread_cond_destroy(&p->wake);
	pthread_mutex_destroy(&p->mu);
	free(p);
}
