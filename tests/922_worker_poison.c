/* retex worker and jobs that cannot be served: a poison job (a broken
 * depth image) is tried max-deliveries times, then goes to retex:dead with
 * its error and an error result; bad fields (no depth, an unknown garment,
 * an oversized value, NaN intrinsics, an unknown field) are answered with an
 * error result naming the field at once; a job without a reply stream, or
 * whose reply key is no stream, goes to the dead letters. The good jobs
 * among them finish; nothing is left pending; the workers live on. */
#include "rxtest.h"
#include "rxtest_redis.h"

enum { GOOD1, POISON, NO_DEPTH, NO_GARMENT, BIG, NAN_K, UNKNOWN, GOOD2, N_JOBS };

static char ids[N_JOBS][48], no_reply[48], bad_reply[48];

/* The job's one result on r: status, error and field. */
static const redisReply *result_of(const redisReply *r, const char *id, int *count)
{
	const redisReply *fv = NULL;

	*count = 0;
	for (size_t i = 0; i < r->elements; i++) {
		const redisReply *job = rxr_field(r->element[i]->element[1], "job", 0);
		if (job && !strcmp(job->str, id)) {
			(*count)++;
			fv = r->element[i]->element[1];
		}
	}
	return fv;
}

static void expect_error(const redisReply *r, int k, const char *field, const char *text)
{
	int count;
	const redisReply *fv = result_of(r, ids[k], &count), *st, *e, *f, *d;

	RXT_CHECK(fv && count == 1, "job %d: %d results", k, count);
	if (!fv)
		return;
	st = rxr_field(fv, "status", 0), e = rxr_field(fv, "error", 0);
	f = rxr_field(fv, "field", 0), d = rxr_field(fv, "deliveries", 0);
	RXT_CHECK(st && !strcmp(st->str, "error") && e && strstr(e->str, text) && f &&
	                  !strcmp(f->str, field),
	          "job %d: %s %s (field %s), want '%s' (field %s)", k, st ? st->str : "-",
	          e ? e->str : "-", f ? f->str : "-", text, field);
	RXT_CHECK(k == POISON || (d && !strcmp(d->str, "1")), "job %d: answered at delivery %s", k,
	          d ? d->str : "-");
}

int main(void)
{
	struct rxr_job job, j;
	redisContext *c;
	redisReply *r;
	pid_t w[2];
	char *big;
	size_t big_n = (2u << 20) + 1;
	const char *claim = getenv("RETEX_WORKER_CLAIM_MS");

	bin = getenv("RETEX_BIN");
	if (!bin)
		RXT_SKIP("RETEX_BIN not set (run through ctest)");
	rxr_need_redis();
	RXT_REQUIRE(mkdtemp(tmp) != NULL, "tmpdir");
	atexit(rxr_cleanup);
	RXT_REQUIRE(rxr_fixture() == 0, "fixture");
	/* The heartbeat keeps a running job from a takeover even where it
	 * outlasts claim-ms (RETEX_WORKER_CLAIM_MS=300: a good job takes
	 * longer), so only the poison is delivered again. */
	if (!claim)
		claim = "2000";
	w[0] = rxr_worker("w1", claim, "--max-deliveries", "3", "--max-job-mb", "1", (char *)NULL);
	w[1] = rxr_worker("w2", claim, "--max-deliveries", "3", "--max-job-mb", "1", (char *)NULL);
	RXT_REQUIRE(rxr_printed("w1", "ready", 120) && rxr_printed("w2", "ready", 120),
	            "workers ready");
	RXT_REQUIRE((c = rxr_connect()) != NULL, "connect");
	RXT_REQUIRE(rxr_job_scene(&job, "s3/scene") == 0, "job fields");
	RXT_REQUIRE((big = malloc(big_n)) != NULL, "memory");
	memset(big, ' ', big_n);
	big[0] = '{', big[big_n - 1] = '}';
	for (int k = 0; k < N_JOBS; k++) {
		j = job;
		switch (k) {
		case POISON: j.len[6] /= 2; break; /* depth: the PNG's first half */
		case NO_DEPTH:
			for (int i = 5; i + 2 < j.n; i++)
				j.argv[i] = j.argv[i + 2], j.len[i] = j.len[i + 2];
			j.n -= 2;
			break;
		case BIG: rxr_add(&j, "colour_profile", 0), rxr_add(&j, big, big_n); break;
		case NAN_K: j.argv[12] = "nan,91,63,50", j.len[12] = strlen(j.argv[12]); break;
		case UNKNOWN: rxr_add(&j, "colour", 0), rxr_add(&j, "x", 0); break;
		default: break;
		}
		RXT_REQUIRE(rxr_enqueue(c, &j, k == NO_GARMENT ? "nosuch" : "g3", "test:results",
		                        ids[k]) == 0,
		            "enqueue %d", k);
	}
	RXT_REQUIRE(!strcmp(job.argv[5], "depth") && !strcmp(job.argv[11], "intrinsics"),
	            "field layout");
	freeReplyObject(redisCommand(c, "SET test:string x"));
	RXT_REQUIRE(rxr_enqueue(c, &job, "g3", NULL, no_reply) == 0, "enqueue without reply");
	RXT_REQUIRE(rxr_enqueue(c, &job, "g3", "test:string", bad_reply) == 0,
	            "enqueue with a string for reply");
	RXT_REQUIRE((r = rxr_results(c, "test:results", ids, N_JOBS, 60)) != NULL,
	            "every job's result within 60 s");
	RXT_CHECK(rxr_check_job(r, ids[GOOD1], &ref[0], &nref[0], 1) == 1 &&
	                  rxr_check_job(r, ids[GOOD2], &ref[0], &nref[0], 1) == 1,
	          "a good job answered twice: taken over while it ran");
	expect_error(r, POISON, "depth", "delivered 3 times");
	expect_error(r, NO_DEPTH, "depth", "depth: missing");
	expect_error(r, NO_GARMENT, "garment", "no such garment");
	expect_error(r, BIG, "", "pass 1048576 bytes");
	expect_error(r, NAN_K, "intrinsics", "intrinsics");
	expect_error(r, UNKNOWN, "", "unknown field 'colour'");
	freeReplyObject(r);
	/* The dead letters: the poison, the two without a usable reply. */
	for (int t = 0; t < 300 && rxr_xlen(c, "retex:dead") < 3; t++)
		usleep(50000);
	r = redisCommand(c, "XRANGE retex:dead - +");
	RXT_REQUIRE(r && r->type == REDIS_REPLY_ARRAY, "dead letters");
	RXT_CHECK(r->elements == 3, "dead letters: %zu", r->elements);
	for (size_t i = 0; i < r->elements; i++) {
		const redisReply *fv = r->element[i]->element[1], *id = rxr_field(fv, "job", 0),
		                 *e = rxr_field(fv, "error", 0),
		                 *d = rxr_field(fv, "deliveries", 0);
		RXT_CHECK(id && e && d, "dead letter %zu: job, error, deliveries", i);
		if (!id || !e || !d)
			continue;
		if (!strcmp(id->str, ids[POISON]))
			RXT_CHECK(strstr(e->str, "depth") && !strcmp(d->str, "3"),
			          "the poison: %s, %s deliveries", e->str, d->str);
		else if (!strcmp(id->str, no_reply))
			RXT_CHECK(strstr(e->str, "reply: missing"), "no reply: %s", e->str);
		else
			RXT_CHECK(!strcmp(id->str, bad_reply) && strstr(e->str, "WRONGTYPE"),
			          "a string for reply: %s %s", id->str, e->str);
	}
	freeReplyObject(r);
	{
		long long pend = rxr_pending_settled(c);
		RXT_CHECK(pend == 0, "pending: %lld", pend);
	}
	RXT_CHECK(kill(w[0], 0) == 0 && kill(w[1], 0) == 0, "the workers are alive");
	kill(w[0], SIGTERM);
	kill(w[1], SIGTERM);
	RXT_CHECK(rxr_wait(w[0], 60) == 0 && rxr_wait(w[1], 60) == 0, "SIGTERM: exit 0");
	redisFree(c);
	free(big);
	rxr_job_free(&job);
	free(ref[0]), free(ref[1]);
	return rxt_done();
}
