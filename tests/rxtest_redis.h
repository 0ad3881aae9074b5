/* Helpers for the tests of retex worker (92x): a redis-server of the test's
 * own on a free loopback port in the test's folder (appendonly, every write
 * fsynced before its reply), workers as child processes, jobs added and
 * results read through hiredis. Every process started here dies with the
 * test (PR_SET_PDEATHSIG) and is killed at exit; the folder goes too.
 * The test sets bin and creates tmp (rxtest_cli.h). */
#ifndef RX_TESTS_RXTEST_REDIS_H
#define RX_TESTS_RXTEST_REDIS_H

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <stdarg.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cjson/cJSON.h>
#include <hiredis/hiredis.h>

#include "rxtest_cli.h"

#define RXR_MAX_PROCS 32

static pid_t rxr_procs[RXR_MAX_PROCS];
static int rxr_nprocs;
static pid_t redis_pid = -1;
static int redis_port;
static char redis_url[64];

/* Skips where redis-server is missing, except in CI (a failure there). */
static void rxr_need_redis(void)
{
	if (system("command -v redis-server >/dev/null 2>&1") == 0)
		return;
	if (getenv("CI")) {
		fprintf(stderr, "FAIL: redis-server is missing in CI (scripts/deps.sh)\n");
		exit(1);
	}
	RXT_SKIP("redis-server not installed (scripts/deps.sh installs it)");
}

static void rxr_cleanup(void)
{
	for (int i = 0; i < rxr_nprocs; i++)
		if (rxr_procs[i] > 0) {
			kill(rxr_procs[i], SIGKILL);
			waitpid(rxr_procs[i], NULL, 0);
		}
	rxr_nprocs = 0;
	if (tmp[0] && strcmp(tmp, "/tmp/rxcli.XXXXXX"))
		rx_fs_remove_tree(NULL, tmp);
}

static void rxr_forget(pid_t pid)
{
	for (int i = 0; i < rxr_nprocs; i++)
		if (rxr_procs[i] == pid)
			rxr_procs[i] = -1;
}

/* argv[0] as a child: stdout and stderr to tmp/NAME.out, NAME.err. */
static pid_t rxr_spawn(const char *name, char *const *argv)
{
	char out[4200], err[4200];
	pid_t pid;

	if (rxr_nprocs >= RXR_MAX_PROCS)
		return -1;
	snprintf(out, sizeof(out), "%s/%s.out", tmp, name);
	snprintf(err, sizeof(err), "%s/%s.err", tmp, name);
	if ((pid = fork()) == 0) {
		prctl(PR_SET_PDEATHSIG, SIGKILL);
		if (!freopen(out, "a", stdout) || !freopen(err, "a", stderr))
			_exit(127);
		execvp(argv[0], argv);
		_exit(127);
	}
	if (pid > 0)
		rxr_procs[rxr_nprocs++] = pid;
	return pid;
}

/* Waits for pid to exit: its status (128 + signal if killed), -1 after
 * timeout_s. */
static int rxr_wait(pid_t pid, int timeout_s)
{
	for (int i = 0; i < timeout_s * 50; i++) {
		int status;
		if (waitpid(pid, &status, WNOHANG) == pid) {
			rxr_forget(pid);
			return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
		}
		usleep(20000);
	}
	return -1;
}

__attribute__((unused)) static void rxr_kill(pid_t pid, int sig)
{
	kill(pid, sig);
	if (sig == SIGKILL)
		rxr_wait(pid, 10);
}

static int rxr_free_port(void)
{
	struct sockaddr_in sa;
	socklen_t n = sizeof(sa);
	int fd = socket(AF_INET, SOCK_STREAM, 0), port = 0;

	memset(&sa, 0, sizeof(sa));
	sa.sin_family = AF_INET;
	sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	if (fd >= 0 && bind(fd, (struct sockaddr *)&sa, sizeof(sa)) == 0 &&
	    getsockname(fd, (struct sockaddr *)&sa, &n) == 0)
		port = ntohs(sa.sin_port);
	if (fd >= 0)
		close(fd);
	return port;
}

static redisContext *rxr_connect(void)
{
	struct timeval tv = {10, 0};
	redisContext *c = redisConnectWithTimeout("127.0.0.1", redis_port, tv);

	if (c && c->err) {
		redisFree(c);
		return NULL;
	}
	if (c)
		redisSetTimeout(c, tv);
	return c;
}

/* redis-server on redis_port (chosen on the first start, kept after) with
 * its files in tmp/redis; 0 once it answers PING. */
static int rxr_redis_start(void)
{
	char port[16], dir[4200];
	char *argv[] = {"redis-server",
	                "--port",
	                port,
	                "--bind",
	                "127.0.0.1",
	                "--dir",
	                dir,
	                "--save",
	                "",
	                "--appendonly",
	                "yes",
	                "--appendfsync",
	                "always",
	                "--daemonize",
	                "no",
	                "--logfile",
	                "",
	                NULL};

	if (!redis_port && !(redis_port = rxr_free_port()))
		return -1;
	snprintf(port, sizeof(port), "%d", redis_port);
	snprintf(dir, sizeof(dir), "%s/redis", tmp);
	snprintf(redis_url, sizeof(redis_url), "redis://127.0.0.1:%d", redis_port);
	mkdir(dir, 0755);
	if ((redis_pid = rxr_spawn("redis", argv)) < 0)
		return -1;
	for (int i = 0; i < 500; i++) {
		redisContext *c = rxr_connect();
		redisReply *r = c ? redisCommand(c, "PING") : NULL;
		int ok = r && r->type == REDIS_REPLY_STATUS;
		freeReplyObject(r);
		if (c)
			redisFree(c);
		if (ok)
			return 0;
		usleep(20000);
	}
	return -1;
}

/* retex worker NAME with the test's Redis, a CPU renderer, one thread,
 * and the extra options (NULL-terminated). */
static pid_t rxr_worker(const char *name, const char *claim_ms, ...)
{
	char *argv[40];
	int n = 0;
	va_list ap;
	const char *a;

	argv[n++] = (char *)bin;
	argv[n++] = "worker";
	argv[n++] = "--redis";
	argv[n++] = redis_url;
	argv[n++] = "--consumer";
	argv[n++] = (char *)name;
	argv[n++] = "--claim-ms";
	argv[n++] = (char *)claim_ms;
	argv[n++] = "--render";
	argv[n++] = "cpu";
	argv[n++] = "--threads";
	argv[n++] = "1";
	argv[n++] = "--block-ms";
	argv[n++] = "100";
	va_start(ap, claim_ms);
	while (n < 38 && (a = va_arg(ap, const char *)))
		argv[n++] = (char *)a;
	va_end(ap);
	argv[n] = NULL;
	return rxr_spawn(name, argv);
}

/* 1 once tmp/NAME.out holds text (a worker's "ready" line). */
static int rxr_printed(const char *name, const char *text, int timeout_s)
{
	char file[64];

	snprintf(file, sizeof(file), "%s.out", name);
	for (int i = 0; i < timeout_s * 50; i++) {
		char *o = slurp(file, NULL);
		int ok = o && strstr(o, text);
		free(o);
		if (ok)
			return 1;
		usleep(20000);
	}
	return 0;
}

/* A job's fields: a scene bundle's images, intrinsics, depth unit and
 * joints (as retex submit sends them), then the garments and the reply. */
struct rxr_job {
	const char *argv[64];
	size_t len[64];
	int n;
	char *owned[8], text[3][512];
	int n_owned;
};

static void rxr_add(struct rxr_job *j, const char *s, size_t len)
{
	j->argv[j->n] = s;
	j->len[j->n++] = len ? len : strlen(s);
}

static void rxr_job_free(struct rxr_job *j)
{
	for (int i = 0; i < j->n_owned; i++)
		free(j->owned[i]);
	memset(j, 0, sizeof(*j));
}

/* The fields of scene bundle tmp/SCENE (without garments or reply). */
static int rxr_job_scene(struct rxr_job *j, const char *scene)
{
	static const char *const img[] = {"color", "depth", "ir", "mask"};
	char path[4200], *json;
	cJSON *sj, *k;
	size_t n;

	memset(j, 0, sizeof(*j));
	rxr_add(j, "XADD", 0);
	rxr_add(j, "retex:jobs", 0);
	rxr_add(j, "*", 0);
	for (int i = 0; i < 4; i++) {
		snprintf(path, sizeof(path), "%s/%s.png", scene, img[i]);
		if (!(j->owned[j->n_owned] = slurp(path, &n)))
			return -1;
		rxr_add(j, img[i], 0);
		rxr_add(j, j->owned[j->n_owned++], n);
	}
	snprintf(path, sizeof(path), "%s/scene.json", scene);
	if (!(json = slurp(path, NULL)) || !(sj = cJSON_Parse(json))) {
		free(json);
		return -1;
	}
	free(json);
	k = cJSON_GetObjectItem(sj, "intrinsics");
	snprintf(j->text[0], sizeof(j->text[0]), "%.17g,%.17g,%.17g,%.17g",
	         cJSON_GetObjectItem(k, "fx")->valuedouble,
	         cJSON_GetObjectItem(k, "fy")->valuedouble,
	         cJSON_GetObjectItem(k, "cx")->valuedouble,
	         cJSON_GetObjectItem(k, "cy")->valuedouble);
	rxr_add(j, "intrinsics", 0);
	rxr_add(j, j->text[0], 0);
	snprintf(j->text[1], sizeof(j->text[1]), "%.17g",
	         cJSON_GetObjectItem(sj, "depth_unit_m")->valuedouble);
	rxr_add(j, "depth_unit_m", 0);
	rxr_add(j, j->text[1], 0);
	j->owned[j->n_owned] = cJSON_PrintUnformatted(cJSON_GetObjectItem(sj, "joints"));
	rxr_add(j, "joints", 0);
	rxr_add(j, j->owned[j->n_owned++], 0);
	cJSON_Delete(sj);
	return 0;
}

/* XADD of j's fields plus garment and reply: the job's id into id (48). */
static int rxr_enqueue(redisContext *c, const struct rxr_job *j, const char *garment,
                       const char *reply, char *id)
{
	struct rxr_job x = *j;
	redisReply *r;
	int ok;

	if (garment)
		rxr_add(&x, "garment", 0), rxr_add(&x, garment, 0);
	if (reply)
		rxr_add(&x, "reply", 0), rxr_add(&x, reply, 0);
	r = redisCommandArgv(c, x.n, x.argv, x.len);
	ok = r && r->type == REDIS_REPLY_STRING;
	if (ok)
		snprintf(id, 48, "%s", r->str);
	freeReplyObject(r);
	return ok ? 0 : -1;
}

/* An entry's field value (the skip-th of its name), or NULL. */
static const redisReply *rxr_field(const redisReply *fv, const char *name, int skip)
{
	for (size_t i = 0; i + 1 < fv->elements; i += 2)
		if (!strcmp(fv->element[i]->str, name) && skip-- == 0)
			return fv->element[i + 1];
	return NULL;
}

/* XLEN key, -1 on error. */
static long long rxr_xlen(redisContext *c, const char *key)
{
	redisReply *r = redisCommand(c, "XLEN %s", key);
	long long n = r && r->type == REDIS_REPLY_INTEGER ? r->integer : -1;
	freeReplyObject(r);
	return n;
}

/* The fixture: two small synthetic scenes (seeds 3 and 4, the fault walk's
 * size), retex run's retextured.png of scene 3 with garment 3 and with
 * garment 4 (ref[0], ref[1]), Redis started and both garments pushed as g3
 * and g4. 0 when all went well. */
static char *ref[2];
static size_t nref[2];

static int rxr_fixture(void)
{
	char args[4096];

	(void)lines;
	for (int s = 3; s <= 4; s++) {
		snprintf(args, sizeof(args),
		         "synth --garment tshirt --seed %d --size 128x106 --garment-size 160 "
		         "--supersample 1 -o '%s/s%d'",
		         s, tmp, s);
		if (run(args) != 0)
			return fprintf(stderr, "synth %d failed\n", s), -1;
		snprintf(args, sizeof(args),
		         "run --scene '%s/s3/scene' --garment '%s/s%d/garment' -o '%s/ref%d' "
		         "--render "
		         "cpu",
		         tmp, tmp, s, tmp, s);
		if (run(args) != 0)
			return fprintf(stderr, "retex run %d failed\n", s), -1;
		snprintf(args, sizeof(args), "ref%d/retextured.png", s);
		if (!(ref[s - 3] = slurp(args, &nref[s - 3])))
			return -1;
	}
	if (rxr_redis_start() != 0)
		return fprintf(stderr, "redis-server did not start\n"), -1;
	for (int s = 3; s <= 4; s++) {
		snprintf(args, sizeof(args),
		         "garments push --redis %s '%s/s%d/garment/image.png' --mask "
		         "'%s/s%d/garment/mask.png' --type tshirt --id g%d",
		         redis_url, tmp, s, tmp, s, s);
		if (run(args) != 0)
			return fprintf(stderr, "garments push %d failed\n", s), -1;
	}
	return 0;
}

/* Every job of ids[0 .. n-1] with its results on key: XRANGE's reply
 * (caller frees) once each has one, NULL after timeout_s. */
static redisReply *rxr_results(redisContext *c, const char *key, char (*ids)[48], int n,
                               int timeout_s)
{
	for (int t = 0; t < timeout_s * 10; t++) {
		redisReply *r = redisCommand(c, "XRANGE %s - +", key);
		int have = 0;
		for (int k = 0; r && r->type == REDIS_REPLY_ARRAY && k < n; k++)
			for (size_t i = 0; i < r->elements; i++) {
				const redisReply *job =
				        rxr_field(r->element[i]->element[1], "job", 0);
				if (job && !strcmp(job->str, ids[k])) {
					have++;
					break;
				}
			}
		if (have == n)
			return r;
		freeReplyObject(r);
		usleep(100000);
	}
	/* What is missing and what the workers said, for the failure's report. */
	{
		redisReply *r = redisCommand(c, "XRANGE %s - +", key), *p;
		for (int k = 0; r && r->type == REDIS_REPLY_ARRAY && k < n; k++) {
			int have = 0;
			for (size_t i = 0; i < r->elements && !have; i++) {
				const redisReply *job =
				        rxr_field(r->element[i]->element[1], "job", 0);
				have = job && !strcmp(job->str, ids[k]);
			}
			if (!have)
				fprintf(stderr, "no result for job %d (%s)\n", k, ids[k]);
		}
		freeReplyObject(r);
		p = redisCommand(c, "XPENDING retex:jobs retex - + 10");
		for (size_t i = 0; p && p->type == REDIS_REPLY_ARRAY && i < p->elements; i++)
			fprintf(stderr, "pending %s at %s, %lld deliveries\n",
			        p->element[i]->element[0]->str, p->element[i]->element[1]->str,
			        p->element[i]->element[3]->integer);
		freeReplyObject(p);
	}
	for (int i = 1; i <= 3; i++) {
		char name[16], *e;
		snprintf(name, sizeof(name), "w%d.err", i);
		if ((e = slurp(name, NULL)))
			fprintf(stderr, "--- %s:\n%s", name, e);
		free(e);
	}
	return NULL;
}

/* Checks job id's results on r: at least one, all alike (status, PNGs),
 * status ok, png k = want[k] (n_want of them). The number of results. */
static int rxr_check_job(const redisReply *r, const char *id, char **want, const size_t *nwant,
                         int n_want)
{
	const redisReply *first = NULL;
	int count = 0;

	for (size_t i = 0; i < r->elements; i++) {
		const redisReply *fv = r->element[i]->element[1], *job = rxr_field(fv, "job", 0);
		if (!job || strcmp(job->str, id))
			continue;
		count++;
		if (!first) {
			const redisReply *st = rxr_field(fv, "status", 0),
			                 *e = rxr_field(fv, "error", 0);
			first = fv;
			RXT_CHECK(st && !strcmp(st->str, "ok"), "job %s: status %s: %s", id,
			          st ? st->str : "none", e ? e->str : "");
			for (int k = 0; k < n_want; k++) {
				const redisReply *png = rxr_field(fv, "png", k);
				RXT_CHECK(png && png->len == nwant[k] &&
				                  !memcmp(png->str, want[k], nwant[k]),
				          "job %s: png %d is not retex run's (%zu bytes, want %zu)",
				          id, k, png ? png->len : 0, nwant[k]);
			}
			RXT_CHECK(!rxr_field(fv, "png", n_want), "job %s: more than %d png", id,
			          n_want);
			continue;
		}
		/* A redelivered job's result again: the same bytes. */
		for (int k = 0; k <= n_want; k++) {
			const redisReply *a = rxr_field(first, "png", k),
			                 *b = rxr_field(fv, "png", k);
			RXT_CHECK((!a && !b) || (a && b && a->len == b->len &&
			                         !memcmp(a->str, b->str, a->len)),
			          "job %s: a second result differs (png %d)", id, k);
		}
	}
	RXT_CHECK(count >= 1, "job %s: no result", id);
	return count;
}

/* XPENDING's count of the group's unacknowledged jobs, -1 on error. */
static long long rxr_pending(redisContext *c)
{
	redisReply *r = redisCommand(c, "XPENDING retex:jobs retex");
	long long n = r && r->type == REDIS_REPLY_ARRAY && r->elements >= 1 &&
	                              r->element[0]->type == REDIS_REPLY_INTEGER
	                      ? r->element[0]->integer
	                      : -1;
	freeReplyObject(r);
	return n;
}

/* Pending once settled: a worker writes a job's result before its XACK (so
 * a crash between the two repeats the job rather than loses it), so the
 * last ack may trail the last result a reader sees. Up to 5 s. */
static long long rxr_pending_settled(redisContext *c)
{
	long long n;
	for (int t = 0; (n = rxr_pending(c)) != 0 && t < 100; t++)
		usleep(50000);
	return n;
}

#endif
