/* retex worker against a real Redis: three workers, jobs over two garments
 * (one job with both), one worker SIGKILLed in the middle of a job. Every
 * job ends with its result (one distinct result by job id, byte for byte
 * retex run's retextured.png), none lost, none dead, nothing left pending;
 * retex submit writes retex run's file; SIGTERM: exit 0. RETEX_WORKER_JOBS
 * sets the number of jobs (12; the full run is 60). */
#include "rxtest.h"
#include "rxtest_redis.h"

#define MAX_JOBS 1000

static char ids[MAX_JOBS][48];

int main(void)
{
	const char *env = getenv("RETEX_WORKER_JOBS");
	int n = env ? atoi(env) : 12, total = 0;
	struct rxr_job job;
	redisContext *c;
	redisReply *r;
	pid_t w[3];
	char args[4096], *sub;
	size_t nsub;

	bin = getenv("RETEX_BIN");
	if (!bin)
		RXT_SKIP("RETEX_BIN not set (run through ctest)");
	rxr_need_redis();
	if (n < 2 || n > MAX_JOBS)
		n = 12;
	RXT_REQUIRE(mkdtemp(tmp) != NULL, "tmpdir");
	atexit(rxr_cleanup);
	RXT_REQUIRE(rxr_fixture() == 0, "fixture");
	/* claim-ms well past a job's time (even under ASan): a live worker's
	 * job is not taken from it; only the dead one's is. */
	w[0] = rxr_worker("w1", "5000", "--max-deliveries", "5", (char *)NULL);
	w[1] = rxr_worker("w2", "5000", "--max-deliveries", "5", (char *)NULL);
	w[2] = rxr_worker("w3", "5000", "--max-deliveries", "5", (char *)NULL);
	RXT_REQUIRE(rxr_printed("w1", "ready", 120) && rxr_printed("w2", "ready", 120) &&
	                    rxr_printed("w3", "ready", 120),
	            "workers ready");
	RXT_REQUIRE((c = rxr_connect()) != NULL, "connect");
	RXT_REQUIRE(rxr_job_scene(&job, "s3/scene") == 0, "job fields");
	{
		/* Job 0: both garments, one png each in order. */
		struct rxr_job two = job;
		rxr_add(&two, "garment", 0), rxr_add(&two, "g3", 0);
		RXT_REQUIRE(rxr_enqueue(c, &two, "g4", "test:results", ids[0]) == 0, "enqueue 0");
	}
	for (int k = 1; k < n; k++)
		RXT_REQUIRE(rxr_enqueue(c, &job, k % 2 ? "g4" : "g3", "test:results", ids[k]) == 0,
		            "enqueue %d", k);
	/* w1 holds a job (it is in w1's pending list while it runs): kill it. */
	{
		int held = 0;
		for (int t = 0; t < 6000 && !held; t++) {
			r = redisCommand(c, "XPENDING retex:jobs retex - + 1 w1");
			held = r && r->type == REDIS_REPLY_ARRAY && r->elements == 1;
			freeReplyObject(r);
			if (!held)
				usleep(5000);
		}
		RXT_CHECK(held, "w1 never held a job");
		rxr_kill(w[0], SIGKILL);
	}
	RXT_REQUIRE((r = rxr_results(c, "test:results", ids, n, 300)) != NULL,
	            "every job's result within 300 s");
	{
		char *both[2] = {ref[0], ref[1]};
		total += rxr_check_job(r, ids[0], both, nref, 2);
	}
	for (int k = 1; k < n; k++)
		total += rxr_check_job(r, ids[k], &ref[k % 2], &nref[k % 2], 1);
	RXT_CHECK(r->elements == (size_t)total, "results for other jobs: %zu of %d", r->elements,
	          total);
	freeReplyObject(r);
	fprintf(stderr, "%d jobs, %d results (%d again after a takeover)\n", n, total, total - n);
	snprintf(args, sizeof(args),
	         "submit --redis %s --scene '%s/s3/scene' --garment g3 -o '%s/sub'", redis_url, tmp,
	         tmp);
	RXT_CHECK(run(args) == 0, "retex submit");
	sub = slurp("sub/retextured.png", &nsub);
	RXT_CHECK(sub && nsub == nref[0] && !memcmp(sub, ref[0], nsub),
	          "retex submit's retextured.png is retex run's");
	free(sub);
	RXT_CHECK(rxr_xlen(c, "retex:dead") == 0, "dead letters: %lld", rxr_xlen(c, "retex:dead"));
	{
		long long pend = rxr_pending_settled(c);
		RXT_CHECK(pend == 0, "pending after all results: %lld", pend);
	}
	kill(w[1], SIGTERM);
	kill(w[2], SIGTERM);
	RXT_CHECK(rxr_wait(w[1], 60) == 0 && rxr_wait(w[2], 60) == 0, "SIGTERM: exit 0");
	RXT_CHECK(rxr_printed("w2", "retex_worker_jobs_total{outcome=\"ok\"}", 1),
	          "the counters at exit");
	redisFree(c);
	rxr_job_free(&job);
	free(ref[0]), free(ref[1]);
	return rxt_done();
}
