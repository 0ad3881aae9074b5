/* Fork-join (core/par.h) on its kept helper threads: every job runs exactly
 * once and before rx_par_run returns, when jobs fork in turn, when many
 * threads fork at once, past the helpers' cap (jobs on their caller), and
 * in a fork() child of a process whose helpers are started. */
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/par.h"
#include "rxtest.h"

#define CALLERS 24
#define ROUNDS  200

struct job {
	atomic_int *runs; /* this job's count */
	int depth;        /* forks below this one */
	pthread_t ran_on;
};

static void job_run(void *arg);

/* n jobs, each counted once; depth > 0: each forks n of its own. Returns
 * the jobs whose count is not 1 (their own and their children's). */
static int fork_n(size_t n, int depth)
{
	atomic_int runs[RX_PAR_MAX_THREADS];
	struct job jobs[RX_PAR_MAX_THREADS];
	int bad = 0;

	for (size_t k = 0; k < n; k++) {
		atomic_init(&runs[k], 0);
		jobs[k] = (struct job){&runs[k], depth, 0};
	}
	rx_par_run(n, job_run, jobs, sizeof(jobs[0]));
	for (size_t k = 0; k < n; k++)
		bad += atomic_load(&runs[k]) != 1;
	return bad;
}

static atomic_int nested_bad;

static void job_run(void *arg)
{
	struct job *j = arg;

	j->ran_on = pthread_self();
	if (j->depth > 0)
		atomic_fetch_add(&nested_bad, fork_n(3, j->depth - 1));
	/* a little work, so that a caller really waits on its helpers */
	for (volatile int i = 0; i < 2000; i++)
		;
	atomic_fetch_add(j->runs, 1);
}

static atomic_int caller_bad;

static void *caller(void *arg)
{
	(void)arg;
	for (int r = 0; r < ROUNDS; r++)
		atomic_fetch_add(&caller_bad,
		                 fork_n(1 + (size_t)r % RX_PAR_MAX_THREADS, r % 3 == 0));
	return NULL;
}

int main(void)
{
	pthread_t tid[CALLERS];
	int started = 0;

	/* one caller: all sizes, and job 0 on the caller's own thread */
	for (size_t n = 0; n <= RX_PAR_MAX_THREADS; n++) {
		atomic_int runs[RX_PAR_MAX_THREADS];
		struct job jobs[RX_PAR_MAX_THREADS];
		for (size_t k = 0; k < n; k++) {
			atomic_init(&runs[k], 0);
			jobs[k] = (struct job){&runs[k], 0, 0};
		}
		rx_par_run(n, job_run, jobs, sizeof(jobs[0]));
		for (size_t k = 0; k < n; k++)
			RXT_CHECK(atomic_load(&runs[k]) == 1, "n=%zu: job %zu ran %d times", n, k,
			          atomic_load(&runs[k]));
		RXT_CHECK(n == 0 || pthread_equal(jobs[0].ran_on, pthread_self()),
		          "n=%zu: job 0 not on the caller's thread", n);
	}
	/* forks inside forks, three deep */
	RXT_CHECK(fork_n(4, 3) == 0, "nested: a top-level job ran other than once");
	RXT_CHECK(atomic_load(&nested_bad) == 0, "nested: %d jobs ran other than once",
	          atomic_load(&nested_bad));
	/* many callers at once: more helpers wanted than the cap, so some jobs
	 * run on their callers */
	for (int i = 0; i < CALLERS; i++)
		started += pthread_create(&tid[i], NULL, caller, NULL) == 0;
	RXT_REQUIRE(started == CALLERS, "only %d of %d caller threads started", started, CALLERS);
	for (int i = 0; i < CALLERS; i++)
		pthread_join(tid[i], NULL);
	RXT_CHECK(atomic_load(&caller_bad) == 0 && atomic_load(&nested_bad) == 0,
	          "concurrent callers: %d jobs ran other than once (%d nested)",
	          atomic_load(&caller_bad), atomic_load(&nested_bad));
	/* a child of fork() has no helpers of its parent's: it must start its
	 * own, not wait on the parent's forever (killed by its alarm then) */
	{
		pid_t pid = fork();
		int status = 0;
		if (pid == 0) {
			alarm(30);
			_exit(fork_n(RX_PAR_MAX_THREADS, 1) || atomic_load(&nested_bad));
		}
		RXT_REQUIRE(pid > 0, "fork failed");
		RXT_CHECK(waitpid(pid, &status, 0) == pid && WIFEXITED(status) &&
		                  WEXITSTATUS(status) == 0,
		          "fork child: status %d", status);
	}
	return rxt_done();
}
