/* Fork-join over the CPUs (par.h). */
#include <pthread.h>

#include "core/par.h"

size_t rx_par_threads(const struct rx_ctx *ctx, size_t tasks)
{
	size_t nt = (size_t)rx_ctx_threads(ctx);

	if (nt > RX_PAR_MAX_THREADS)
		nt = RX_PAR_MAX_THREADS;
	if (nt > tasks)
		nt = tasks;
	return nt ? nt : 1;
}

struct par_start {
	void (*fn)(void *job);
	void *job;
};

static void *par_thread(void *arg)
{
	struct par_start *s = arg;

	s->fn(s->job);
	return NULL;
}

void rx_par_run(size_t nt, void (*fn)(void *job), void *jobs, size_t job_size)
{
	struct par_start s[RX_PAR_MAX_THREADS];
	pthread_t tid[RX_PAR_MAX_THREADS];
	int started[RX_PAR_MAX_THREADS] = {0};
	char *base = jobs;

	if (nt > RX_PAR_MAX_THREADS)
		nt = RX_PAR_MAX_THREADS;
	for (size_t k = 1; k < nt; k++) {
		s[k] = (struct par_start){fn, base + k * job_size};
		started[k] = pthread_create(&tid[k], NULL, par_thread, &s[k]) == 0;
	}
	if (nt)
		fn(base);
	for (size_t k = 1; k < nt; k++) {
		if (started[k])
			pthread_join(tid[k], NULL);
		else
			fn(base + k * job_size);
	}
}
