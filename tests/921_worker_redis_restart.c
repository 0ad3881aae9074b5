/* retex worker when Redis itself goes away: two workers, jobs enqueued, the
 * redis-server SIGKILLed after the first results and started again on its
 * append-only file (every write fsynced before its reply). The workers
 * reconnect and finish: every job Redis had acknowledged gets its result,
 * byte for byte retex run's, none dead, nothing pending; SIGUSR1 prints the
 * counters. */
#include "rxtest.h"
#include "rxtest_redis.h"

#define N_JOBS 8

static char ids[N_JOBS][48];

int main(void)
{
	struct rxr_job job;
	redisContext *c;
	redisReply *r;
	pid_t w[2];
	int total = 0;

	bin = getenv("RETEX_BIN");
	if (!bin)
		RXT_SKIP("RETEX_BIN not set (run through ctest)");
	rxr_need_redis();
	RXT_REQUIRE(mkdtemp(tmp) != NULL, "tmpdir");
	atexit(rxr_cleanup);
	RXT_REQUIRE(rxr_fixture() == 0, "fixture");
	w[0] = rxr_worker("w1", "5000", (char *)NULL);
	w[1] = rxr_worker("w2", "5000", (char *)NULL);
	RXT_REQUIRE(rxr_printed("w1", "ready", 120) && rxr_printed("w2", "ready", 120),
	            "workers ready");
	RXT_REQUIRE((c = rxr_connect()) != NULL, "connect");
	RXT_REQUIRE(rxr_job_scene(&job, "s3/scene") == 0, "job fields");
	for (int k = 0; k < N_JOBS; k++)
		RXT_REQUIRE(rxr_enqueue(c, &job, k % 2 ? "g4" : "g3", "test:results", ids[k]) == 0,
		            "enqueue %d", k);
	/* The first result in: Redis goes, then comes back on its files. */
	for (int t = 0; t < 3000 && rxr_xlen(c, "test:results") < 1; t++)
		usleep(20000);
	RXT_CHECK(rxr_xlen(c, "test:results") >= 1, "a first result");
	redisFree(c);
	rxr_kill(redis_pid, SIGKILL);
	usleep(300000); /* the workers meet a closed port for a while */
	RXT_REQUIRE(rxr_redis_start() == 0, "redis-server again");
	RXT_REQUIRE((c = rxr_connect()) != NULL, "connect again");
	RXT_REQUIRE(rxr_xlen(c, "retex:jobs") == N_JOBS, "the jobs survived the restart: %lld",
	            rxr_xlen(c, "retex:jobs"));
	RXT_REQUIRE((r = rxr_results(c, "test:results", ids, N_JOBS, 300)) != NULL,
	            "every job's result within 300 s");
	for (int k = 0; k < N_JOBS; k++)
		total += rxr_check_job(r, ids[k], &ref[k % 2], &nref[k % 2], 1);
	freeReplyObject(r);
	fprintf(stderr, "%d jobs, %d results\n", N_JOBS, total);
	RXT_CHECK(rxr_xlen(c, "retex:dead") == 0, "dead letters: %lld", rxr_xlen(c, "retex:dead"));
	{
		long long pend = rxr_pending_settled(c);
		RXT_CHECK(pend == 0, "pending: %lld", pend);
	}
	/* SIGUSR1: the counters, the worker serving on. */
	kill(w[0], SIGUSR1);
	RXT_CHECK(rxr_printed("w1", "retex_worker_jobs_total{outcome=\"ok\"}", 30) &&
	                  kill(w[0], 0) == 0,
	          "SIGUSR1 prints the counters");
	kill(w[0], SIGTERM);
	kill(w[1], SIGTERM);
	RXT_CHECK(rxr_wait(w[0], 60) == 0 && rxr_wait(w[1], 60) == 0, "SIGTERM: exit 0");
	{
		char *o1 = slurp("w1.out", NULL), *o2 = slurp("w2.out", NULL);
		RXT_CHECK(o1 && o2 && !strstr(o1, "retex_worker_reconnects_total 0") &&
		                  !strstr(o2, "retex_worker_reconnects_total 0") &&
		                  strstr(o1, "retex_worker_reconnects_total"),
		          "both workers counted a reconnect");
		free(o1), free(o2);
	}
	redisFree(c);
	rxr_job_free(&job);
	free(ref[0]), free(ref[1]);
	return rxt_done();
}
