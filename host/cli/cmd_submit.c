/* retex submit: one try-on job onto the Redis stream, its result from its
 * reply stream, the files retex run would write (docs/scaling.md). With
 * --jobs N it is also the queue's load generator: the same job N times, at
 * most --concurrency in flight, and the rates and latencies printed. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "cli/cli.h"
#include "core/fs.h"
#include "core/limits.h"
#include "worker/redis.h"

#define MAX_FIELDS 48

void rx_usage_submit(void)
{
	printf("usage: retex submit --redis URL (--scene DIR | --color F --depth F [--ir F] "
	       "[--mask "
	       "F]\n"
	       "                    [--intrinsics fx,fy,cx,cy] [--depth-unit M] [--joints FILE])\n"
	       "                    --garment ID [--garment ID ...] -o OUT [--method M]\n"
	       "                    [--stream retex:jobs] [--timeout S] [--jobs N] [--concurrency "
	       "K]\n"
	       "\n"
	       "Adds one job to the stream (docs/scaling.md), waits up to --timeout seconds (120)\n"
	       "for its result on a reply stream of its own, and writes what 'retex run' writes:\n"
	       "OUT/retextured.png (the same bytes), with several garments "
	       "OUT/N-ID/retextured.png,\n"
	       "and OUT/report.json (the worker's report: one entry a garment). No mapping.pfm:\n"
	       "the worker sends the frames only. A garment ID is one of the Redis catalogue's\n"
	       "('retex garments push'). An error result is printed and exits 2.\n"
	       "--jobs N: the same job N times, at most K (--concurrency, 1) in flight; prints\n"
	       "jobs/s and the p50 of the latency (enqueue to result), of the worker's time and "
	       "of\n"
	       "their difference (the queue's overhead); OUT holds the first result.\n");
}

struct fields {
	const char *argv[MAX_FIELDS];
	size_t len[MAX_FIELDS];
	int n;
	void *owned[8];
	int n_owned;
	char texts[4][512];
};

static void add(struct fields *f, const char *s, size_t len)
{
	if (f->n < MAX_FIELDS) {
		f->argv[f->n] = s;
		f->len[f->n++] = len;
	}
}

static enum rx_status add_file(struct rx_ctx *ctx, struct fields *f, const char *name,
                               const char *path)
{
	void *buf = NULL;
	size_t n = 0;
	enum rx_status st;

	if (f->n_owned >= 8)
		return rx_error(ctx, RX_ERR_LIMIT, "submit: too many files");
	if ((st = rx_fs_read(ctx, path, 256u << 20, &buf, &n)) != RX_OK)
		return st;
	f->owned[f->n_owned++] = buf;
	add(f, name, strlen(name));
	add(f, buf, n);
	return RX_OK;
}

static void add_text(struct fields *f, const char *name, const char *text)
{
	add(f, name, strlen(name));
	add(f, text, strlen(text));
}

/* A scene bundle as job fields: its images, intrinsics, depth unit, joints
 * (docs/formats.md), numbers printed so they read back the same. */
static enum rx_status scene_fields(struct rx_ctx *ctx, const char *dir, struct fields *f)
{
	static const char *const images[] = {"color", "depth", "ir", "mask"};
	char path[4096];
	void *text = NULL;
	size_t n = 0;
	cJSON *j = NULL;
	const cJSON *files, *k, *u, *jo;
	enum rx_status st;

	if ((st = rx_fs_join(ctx, path, sizeof(path), dir, "scene.json")) != RX_OK ||
	    (st = rx_fs_read(ctx, path, RX_JSON_MAX_BYTES, &text, &n)) != RX_OK)
		return st;
	if (!(j = cJSON_Parse(text))) {
		st = rx_error(ctx, RX_ERR_FORMAT, "%s: not JSON", path);
		goto out;
	}
	files = cJSON_GetObjectItemCaseSensitive(j, "files");
	for (int i = 0; i < 4 && st == RX_OK; i++) {
		const cJSON *nm = cJSON_GetObjectItemCaseSensitive(files, images[i]);
		char name[64];
		snprintf(name, sizeof(name), "%s.png", images[i]);
		if ((st = rx_fs_join(ctx, path, sizeof(path), dir,
		                     cJSON_IsString(nm) ? nm->valuestring : name)) != RX_OK)
			break;
		if (i < 2 || access(path, R_OK) == 0)
			st = add_file(ctx, f, images[i], path);
	}
	if (st != RX_OK)
		goto out;
	if (cJSON_IsObject(k = cJSON_GetObjectItemCaseSensitive(j, "intrinsics"))) {
		static const char *const kn[] = {"fx", "fy", "cx", "cy"};
		size_t len = 0;
		for (int i = 0; i < 4; i++) {
			const cJSON *v = cJSON_GetObjectItemCaseSensitive(k, kn[i]);
			len += (size_t)snprintf(f->texts[0] + len, sizeof(f->texts[0]) - len,
			                        "%s%.17g", i ? "," : "",
			                        cJSON_IsNumber(v) ? v->valuedouble : 0.0);
		}
		add_text(f, "intrinsics", f->texts[0]);
	}
	if (cJSON_IsNumber(u = cJSON_GetObjectItemCaseSensitive(j, "depth_unit_m"))) {
		snprintf(f->texts[1], sizeof(f->texts[1]), "%.17g", u->valuedouble);
		add_text(f, "depth_unit_m", f->texts[1]);
	}
	if (cJSON_IsObject(jo = cJSON_GetObjectItemCaseSensitive(j, "joints"))) {
		char *js = cJSON_PrintUnformatted(jo);
		if (!js || f->n_owned >= 8) {
			free(js);
			st = rx_error(ctx, RX_ERR_NOMEM, "submit: out of memory");
			goto out;
		}
		f->owned[f->n_owned++] = js;
		add_text(f, "joints", js);
	}
out:
	cJSON_Delete(j);
	free(text);
	return st;
}

struct opts {
	const char *redis, *stream, *scene, *out, *method, *joints;
	const char *img[4]; /* color, depth, ir, mask */
	const char *intrinsics, *depth_unit;
	const char *garments[16];
	int n_garments;
	long timeout_s, jobs, concurrency;
};

static int parse(int argc, char **argv, struct opts *o)
{
	static const char *const img_opt[] = {"--color", "--depth", "--ir", "--mask"};

	memset(o, 0, sizeof(*o));
	o->stream = "retex:jobs";
	o->timeout_s = 120;
	o->jobs = 1;
	o->concurrency = 1;
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		int k = 0;
		if (!v)
			return rx_cli_usage_error("submit", "%s needs a value", a);
		i++;
		while (k < 4 && strcmp(a, img_opt[k]))
			k++;
		if (k < 4)
			o->img[k] = v;
		else if (!strcmp(a, "--redis"))
			o->redis = v;
		else if (!strcmp(a, "--stream"))
			o->stream = v;
		else if (!strcmp(a, "--scene"))
			o->scene = v;
		else if (!strcmp(a, "-o") || !strcmp(a, "--output"))
			o->out = v;
		else if (!strcmp(a, "--method"))
			o->method = v;
		else if (!strcmp(a, "--joints"))
			o->joints = v;
		else if (!strcmp(a, "--intrinsics"))
			o->intrinsics = v;
		else if (!strcmp(a, "--depth-unit"))
			o->depth_unit = v;
		else if (!strcmp(a, "--garment")) {
			if (o->n_garments >= 16)
				return rx_cli_usage_error("submit", "at most 16 garments a job");
			o->garments[o->n_garments++] = v;
		} else if (!strcmp(a, "--timeout") &&
		           !rx_cli_parse_long(v, 1, 86400, &o->timeout_s))
			;
		else if (!strcmp(a, "--jobs") && !rx_cli_parse_long(v, 1, 1000000, &o->jobs))
			;
		else if (!strcmp(a, "--concurrency") &&
		         !rx_cli_parse_long(v, 1, 10000, &o->concurrency))
			;
		else
			return rx_cli_usage_error("submit", "bad option or value: %s %s", a, v);
	}
	if (!o->redis || !o->out || !o->n_garments || !!o->scene + !!o->img[0] != 1 ||
	    (!o->scene && !o->img[1]))
		return rx_cli_usage_error("submit", "--redis, --scene or --color with --depth, at "
		                                    "least one --garment and -o are required");
	return 0;
}

/* The job's fields from the options (reply last, added by the caller). */
static enum rx_status job_fields(struct rx_ctx *ctx, const struct opts *o, struct fields *f)
{
	static const char *const names[] = {"color", "depth", "ir", "mask"};
	enum rx_status st = RX_OK;

	if (o->scene)
		st = scene_fields(ctx, o->scene, f);
	for (int i = 0; i < 4 && st == RX_OK && !o->scene; i++)
		if (o->img[i])
			st = add_file(ctx, f, names[i], o->img[i]);
	if (st == RX_OK && o->joints && !o->scene)
		st = add_file(ctx, f, "joints", o->joints);
	if (st != RX_OK)
		return st;
	if (o->intrinsics)
		add_text(f, "intrinsics", o->intrinsics);
	if (o->depth_unit)
		add_text(f, "depth_unit_m", o->depth_unit);
	if (o->method)
		add_text(f, "method", o->method);
	for (int k = 0; k < o->n_garments; k++)
		add_text(f, "garment", o->garments[k]);
	return RX_OK;
}

/* A result entry's field (the first of that name after skip others), or NULL. */
static const redisReply *field(const redisReply *fv, const char *name, int skip)
{
	for (size_t i = 0; i + 1 < fv->elements; i += 2)
		if (fv->element[i]->type == REDIS_REPLY_STRING &&
		    !strcmp(fv->element[i]->str, name) &&
		    fv->element[i + 1]->type == REDIS_REPLY_STRING && skip-- == 0)
			return fv->element[i + 1];
	return NULL;
}

/* The first job's result as retex run's files; the exit code. */
static int write_outputs(struct rx_ctx *ctx, const struct opts *o, const redisReply *fv)
{
	const redisReply *status = field(fv, "status", 0), *rep = field(fv, "report", 0);
	struct rx_fs_stage stage = {{0}, {0}};
	char dir[4096], path[4200], name[128];
	enum rx_status st;

	if (!status || strcmp(status->str, "ok")) {
		const redisReply *e = field(fv, "error", 0), *fl = field(fv, "field", 0);
		fprintf(stderr, "retex: error: %s%s%s%s\n", e ? e->str : "no status in the result",
		        fl && fl->len ? " (field " : "", fl && fl->len ? fl->str : "",
		        fl && fl->len ? ")" : "");
		return 2;
	}
	if ((st = rx_fs_stage_begin(ctx, o->out, &stage)) != RX_OK)
		goto out;
	for (int k = 0; k < o->n_garments && st == RX_OK; k++) {
		const redisReply *png = field(fv, "png", k);
		if (!png) {
			st = rx_error(ctx, RX_ERR_FORMAT,
			              "submit: the result has %d png fields, not %d", k,
			              o->n_garments);
			break;
		}
		snprintf(dir, sizeof(dir), "%s", stage.tmp);
		if (o->n_garments > 1) {
			snprintf(name, sizeof(name), "%d-%.64s", k + 1, o->garments[k]);
			if ((st = rx_fs_join(ctx, dir, sizeof(dir), stage.tmp, name)) != RX_OK ||
			    (st = rx_fs_mkdir_p(ctx, dir)) != RX_OK)
				break;
		}
		if ((st = rx_fs_join(ctx, path, sizeof(path), dir, "retextured.png")) == RX_OK)
			st = rx_fs_write(ctx, path, png->str, png->len);
	}
	if (st == RX_OK && rep &&
	    (st = rx_fs_join(ctx, path, sizeof(path), stage.tmp, "report.json")) == RX_OK)
		st = rx_fs_write(ctx, path, rep->str, rep->len);
	if (st == RX_OK)
		st = rx_fs_stage_commit(ctx, &stage);
out:
	rx_fs_stage_abort(&stage);
	if (st != RX_OK)
		return rx_cli_fail(ctx, st);
	printf("retex submit: -> %s (report.json)\n", o->out);
	return 0;
}

struct job {
	char id[48];
	double t0, latency_ms, worker_ms;
	int done;
};

static int by_value(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y;
}

static double p50(double *v, long n)
{
	qsort(v, (size_t)n, sizeof(*v), by_value);
	return n ? v[n / 2] : 0;
}

static void print_rates(const struct job *jobs, long n, double total_ms, long dups)
{
	double *lat = malloc((size_t)n * sizeof(double)), *wk = malloc((size_t)n * sizeof(double)),
	       *ov = malloc((size_t)n * sizeof(double));

	if (lat && wk && ov) {
		for (long i = 0; i < n; i++) {
			lat[i] = jobs[i].latency_ms;
			wk[i] = jobs[i].worker_ms;
			ov[i] = jobs[i].latency_ms - jobs[i].worker_ms;
		}
		printf("retex submit: %ld jobs in %.3f s: %.2f jobs/s; p50 latency %.2f ms, worker "
		       "%.2f ms, queue overhead %.2f ms; %ld duplicate results\n",
		       n, total_ms / 1000.0, n / (total_ms / 1000.0), p50(lat, n), p50(wk, n),
		       p50(ov, n), dups);
	}
	free(lat), free(wk), free(ov);
}

/* Enqueues the job o->jobs times (at most o->concurrency in flight) and
 * reads the reply stream until every one has its result; the exit code. */
static int submit_wait(struct rx_ctx *ctx, struct rx_redis *r, const struct opts *o,
                       struct fields *f, const char *reply)
{
	struct job *jobs = calloc((size_t)o->jobs, sizeof(*jobs));
	const char *argv[MAX_FIELDS + 3];
	size_t len[MAX_FIELDS + 3];
	char last[64] = "0-0";
	long queued = 0, done = 0, dups = 0;
	double t_start = rx_now_ms(), t_progress = t_start;
	int rc = 1;
	redisReply *rep;

	if (!jobs)
		return rx_cli_fail(ctx, rx_error(ctx, RX_ERR_NOMEM, "submit: out of memory"));
	argv[0] = "XADD", len[0] = 4;
	argv[1] = o->stream, len[1] = strlen(o->stream);
	argv[2] = "*", len[2] = 1;
	memcpy(argv + 3, f->argv, (size_t)f->n * sizeof(*argv));
	memcpy(len + 3, f->len, (size_t)f->n * sizeof(*len));
	while (done < o->jobs) {
		for (; queued < o->jobs && queued - done < o->concurrency; queued++) {
			rep = rx_redis_argv(r, f->n + 3, argv, len);
			if (!rep || rep->type != REDIS_REPLY_STRING) {
				fprintf(stderr, "retex: error: XADD %s: %s\n", o->stream,
				        rep && rep->str ? rep->str : "connection lost");
				freeReplyObject(rep);
				goto out;
			}
			snprintf(jobs[queued].id, sizeof(jobs[queued].id), "%.47s", rep->str);
			jobs[queued].t0 = rx_now_ms();
			freeReplyObject(rep);
		}
		rep = rx_redis_cmd(r, "XREAD COUNT 100 BLOCK 1000 STREAMS %s %s", reply, last);
		if (!rep || rep->type == REDIS_REPLY_ERROR) {
			fprintf(stderr, "retex: error: XREAD %s: %s\n", reply,
			        rep && rep->str ? rep->str : "connection lost");
			freeReplyObject(rep);
			goto out;
		}
		/* [[reply, [[id, [field, value, ...]], ...]]] or nil. */
		if (rep->type == REDIS_REPLY_ARRAY && rep->elements == 1 &&
		    rep->element[0]->elements == 2) {
			const redisReply *es = rep->element[0]->element[1];
			for (size_t i = 0; i < es->elements; i++) {
				const redisReply *e = es->element[i], *fv = e->element[1], *id, *wm;
				long k = 0;
				snprintf(last, sizeof(last), "%.63s", e->element[0]->str);
				if (!(id = field(fv, "job", 0)))
					continue;
				while (k < queued && strcmp(jobs[k].id, id->str))
					k++;
				if (k == queued || jobs[k].done) {
					dups++; /* a redelivered job's second result: the first
					           counts */
					continue;
				}
				jobs[k].done = 1;
				jobs[k].latency_ms = rx_now_ms() - jobs[k].t0;
				wm = field(fv, "worker_ms", 0);
				jobs[k].worker_ms = wm ? strtod(wm->str, NULL) : 0;
				done++;
				t_progress = rx_now_ms();
				if (k == 0 && (rc = write_outputs(ctx, o, fv)) != 0) {
					freeReplyObject(rep);
					goto out;
				}
			}
		}
		freeReplyObject(rep);
		if (done < o->jobs && rx_now_ms() - t_progress > o->timeout_s * 1000.0) {
			fprintf(stderr,
			        "retex: error: no result for %ld of %ld jobs after %ld s (is a "
			        "retex worker running?)\n",
			        o->jobs - done, o->jobs, o->timeout_s);
			rc = 1;
			goto out;
		}
	}
	if (o->jobs > 1)
		print_rates(jobs, o->jobs, rx_now_ms() - t_start, dups);
out:
	freeReplyObject(rx_redis_cmd(r, "DEL %s", reply));
	free(jobs);
	return rc;
}

int rx_cmd_submit(struct rx_ctx *ctx, int argc, char **argv)
{
	struct opts o;
	struct fields f;
	struct rx_redis r;
	char reply[256], host[64] = "host";
	enum rx_status st;
	int rc;

	if ((rc = parse(argc, argv, &o)) != 0)
		return rc;
	if (rx_cli_parse_only)
		return 0;
	memset(&f, 0, sizeof(f));
	if ((st = rx_redis_init(ctx, &r, o.redis, 10000)) != RX_OK ||
	    (st = job_fields(ctx, &o, &f)) != RX_OK || (st = rx_redis_connect(ctx, &r)) != RX_OK) {
		rc = rx_cli_fail(ctx, st);
		goto out;
	}
	gethostname(host, sizeof(host) - 1);
	/* A reply stream of this submit's own: nobody else's results to skip. */
	snprintf(reply, sizeof(reply), "retex:reply:%.60s-%ld-%lx", host, (long)getpid(),
	         (unsigned long)(rx_now_ms() * 1000.0));
	add_text(&f, "reply", reply);
	rc = submit_wait(ctx, &r, &o, &f, reply);
out:
	rx_redis_close(&r);
	for (int i = 0; i < f.n_owned; i++)
		free(f.owned[i]);
	return rc;
}
