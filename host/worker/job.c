/* retex worker: one job, from its stream entry to its acknowledged result
 * (worker_impl.h). The fields go through retex serve's decoder
 * (serve/form.h), so a job means what a POST /v1/tryon means. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/rx.h"
#include "serve/form.h"
#include "worker/worker_impl.h"

/* What a job's run left to write. */
struct outcome {
	int ok;
	int retry;         /* the failure may be the machine's: another delivery may mend it */
	char msg[512];     /* error */
	const char *field; /* the job field the error is about; "" when none */
	void *png[RX_FORM_MAX_GARMENTS];
	size_t png_size[RX_FORM_MAX_GARMENTS], n;
	char *report;
	double ms;
};

static void outcome_free(struct outcome *oc)
{
	for (size_t k = 0; k < oc->n; k++)
		rx_free(oc->png[k]);
	free(oc->report);
}

static void fail(struct outcome *oc, int retry, const char *field, const char *msg)
{
	oc->ok = 0;
	oc->retry = retry;
	oc->field = field;
	snprintf(oc->msg, sizeof(oc->msg), "%s", msg && *msg ? msg : "failed");
}

/* Input a retry cannot mend is answered at once; anything else (memory, a
 * device, an image that would not decode: a truncated transfer looks like
 * a broken file) is left for another delivery, up to max_deliveries. */
static int retryable(enum rx_status st)
{
	return st != RX_ERR_INVALID_ARG && st != RX_ERR_LIMIT && st != RX_ERR_UNSUPPORTED &&
	       st != RX_ERR_NOT_CONVERGED && st != RX_ERR_SINGULAR;
}

static struct rx_engine *engine_for(struct rx_worker *w, const char *method, struct outcome *oc)
{
	struct rx_engine_opts eo = w->o.engine;
	int i = 0;

	if (!method)
		return w->eng[w->def];
	while (i < RX_WORKER_METHODS && strcmp(rx_worker_methods[i], method))
		i++;
	if (i == RX_WORKER_METHODS) {
		fail(oc, 0, "method", "method: default, geodesic, euclidean, region, cpd or nricp");
		return NULL;
	}
	/* The default method's engine is made with the worker; the others on
	 * first use. */
	if (!w->eng[i]) {
		eo.method = rx_worker_methods[i];
		if (rx_engine_create(w->jctx, &eo, &w->eng[i]) != RX_OK) {
			fail(oc, 1, "method", rx_ctx_errmsg(w->jctx));
			return NULL;
		}
	}
	return w->eng[i];
}

/* The try-on of the fields in form: the PNGs and the report, or the error. */
static void run_job(struct rx_worker *w, const struct rx_form *form, struct outcome *oc)
{
	struct rx_capture_desc d;
	struct rx_form_error fe;
	const char *ids[RX_FORM_MAX_GARMENTS], *method;
	const struct rx_item *items[RX_FORM_MAX_GARMENTS];
	struct rx_result *res[RX_FORM_MAX_GARMENTS] = {0};
	int hit[RX_FORM_MAX_GARMENTS] = {0}, report;
	size_t n = 0, got = 0;
	struct rx_capture *cap = NULL;
	struct rx_engine *e;
	enum rx_status st;
	double t0;

	if (rx_form_tryon(form, &d, ids, &n, &report, &method, &fe)) {
		fail(oc, 0, fe.field, fe.msg);
		return;
	}
	if (!(e = engine_for(w, method, oc)))
		return;
	if ((st = rx_capture_create(w->jctx, &d, &cap)) != RX_OK) {
		fail(oc, retryable(st), rx_form_capture_field(rx_ctx_errmsg(w->jctx)),
		     rx_ctx_errmsg(w->jctx));
		goto out;
	}
	for (; got < n; got++)
		if ((st = rx_store_get(w->store, w->jctx, ids[got], &items[got], &hit[got])) !=
		    RX_OK) {
			fail(oc, retryable(st), "garment", rx_ctx_errmsg(w->jctx));
			goto out;
		}
	t0 = rx_now_ms();
	st = rx_engine_tryon(e, cap, items, n, res);
	w->tryon_ms += rx_now_ms() - t0;
	if (st != RX_OK) {
		fail(oc, retryable(st), "", rx_ctx_errmsg(w->jctx));
		goto out;
	}
	for (size_t k = 0; k < n; k++, oc->n++)
		if ((st = rx_result_png(w->jctx, res[k], &oc->png[k], &oc->png_size[k])) != RX_OK) {
			fail(oc, 1, "", rx_ctx_errmsg(w->jctx));
			goto out;
		}
	if (!(oc->report = rx_form_report_json(ids, hit, res, n))) {
		fail(oc, 1, "", "out of memory for the report");
		goto out;
	}
	oc->ok = 1;
out:
	for (size_t k = 0; k < n; k++)
		rx_result_destroy(res[k]);
	for (size_t k = 0; k < got; k++)
		rx_store_put(w->store, ids[k]);
	rx_capture_destroy(cap);
}

/* A command that must get through: across lost connections (reconnecting
 * with backoff) until it has a reply. NULL only when poll() asked to stop
 * while Redis was away: the job stays pending for another worker. */
static redisReply *must(struct rx_worker *w, int argc, const char **argv, const size_t *len)
{
	for (;;) {
		redisReply *rep = rx_redis_argv(&w->r, argc, argv, len);
		if (rep)
			return rep;
		if (rx_worker_reconnect(w) != 0)
			return NULL;
	}
}

/* XACK, then the job's error note goes. */
static enum rx_job_end ack(struct rx_worker *w, const char *id)
{
	const char *xack[] = {"XACK", w->o.stream, w->o.group, id};
	const char *hdel[] = {"HDEL", w->errors, id};
	redisReply *rep;

	if (!(rep = must(w, 4, xack, NULL)))
		return RX_JOB_LOST;
	freeReplyObject(rep);
	if (!(rep = must(w, 3, hdel, NULL)))
		return RX_JOB_LOST;
	freeReplyObject(rep);
	return RX_JOB_DONE;
}

/* The result (or the error) on the reply stream; rep_err gets a copy of an
 * error reply (the key is not a stream). 0 written, -1 stopped. */
static int write_result(struct rx_worker *w, const char *reply, const char *id,
                        const struct outcome *oc, long long deliveries, char *rep_err, size_t n_err)
{
	const char *argv[16 + 2 * RX_FORM_MAX_GARMENTS];
	size_t len[16 + 2 * RX_FORM_MAX_GARMENTS];
	char dv[32], ms[32], ttl[32];
	int argc = 0;
	redisReply *rep;

#define ARG(s, l) (argv[argc] = (s), len[argc] = (l), argc++)
#define STR(s)    ARG((s), strlen(s))
	snprintf(dv, sizeof(dv), "%lld", deliveries);
	snprintf(ms, sizeof(ms), "%.3f", oc->ms);
	STR("XADD"), STR(reply), STR("*"), STR("job"), STR(id), STR("status");
	if (oc->ok) {
		STR("ok");
		for (size_t k = 0; k < oc->n; k++)
			STR("png"), ARG(oc->png[k], oc->png_size[k]);
		STR("report"), STR(oc->report);
	} else {
		STR("error"), STR("error"), STR(oc->msg), STR("field"),
		        STR(oc->field ? oc->field : "");
	}
	STR("deliveries"), STR(dv), STR("worker_ms"), STR(ms);
#undef ARG
#undef STR
	rep_err[0] = '\0';
	if (!(rep = must(w, argc, argv, len)))
		return -1;
	if (rep->type == REDIS_REPLY_ERROR)
		snprintf(rep_err, n_err, "reply '%.200s': %s", reply, rep->str);
	freeReplyObject(rep);
	if (!rep_err[0] && w->o.result_ttl_s > 0) {
		/* Replies nobody reads (a client that gave up) do not pile up. */
		const char *ex[] = {"EXPIRE", reply, ttl};
		snprintf(ttl, sizeof(ttl), "%d", w->o.result_ttl_s);
		if (!(rep = must(w, 3, ex, NULL)))
			return -1;
		freeReplyObject(rep);
	}
	return 0;
}

/* To the dead letters with its error (the entry stays in the stream for a
 * replay), an error result where the job has a reply stream, then acked. */
static enum rx_job_end dead(struct rx_worker *w, const char *reply, const char *id, const char *msg,
                            const char *field, long long deliveries)
{
	char dv[32], rep_err[300];
	const char *argv[] = {"XADD",   w->o.dead,   "*",        "job", id,
	                      "stream", w->o.stream, "error",    msg,   "deliveries",
	                      dv,       "consumer",  w->consumer};
	struct outcome oc = {0};
	redisReply *rep;

	snprintf(dv, sizeof(dv), "%lld", deliveries);
	if (!(rep = must(w, 13, argv, NULL)))
		return RX_JOB_LOST;
	freeReplyObject(rep);
	fail(&oc, 0, field, msg);
	if (reply && write_result(w, reply, id, &oc, deliveries, rep_err, sizeof(rep_err)))
		return RX_JOB_LOST;
	w->dead++;
	return ack(w, id);
}

/* The entry's fields into form, the reply key apart; 0 or the refusal. */
static int to_form(const redisReply *fields, struct rx_form *form, const char **reply,
                   struct outcome *oc)
{
	/* The reply key first: a job refused below is still answered. */
	for (size_t i = 0; i + 1 < fields->elements; i += 2)
		if (fields->element[i]->type == REDIS_REPLY_STRING &&
		    fields->element[i + 1]->type == REDIS_REPLY_STRING &&
		    !strcmp(fields->element[i]->str, "reply"))
			*reply = fields->element[i + 1]->str;
	for (size_t i = 0; i + 1 < fields->elements; i += 2) {
		const redisReply *k = fields->element[i], *v = fields->element[i + 1];
		int refused;
		if (k->type != REDIS_REPLY_STRING || v->type != REDIS_REPLY_STRING ||
		    !strcmp(k->str, "reply"))
			continue;
		if ((refused = rx_form_add(form, k->str, v->str, 0, v->len)) != 0) {
			if (refused == 413)
				snprintf(oc->msg, sizeof(oc->msg),
				         "the job's fields pass %zu bytes", form->limit);
			else
				snprintf(oc->msg, sizeof(oc->msg),
				         refused == 400 ? "more than %d fields, or a field name of "
				                          "31 bytes or more"
				                        : "out of memory for %d fields",
				         RX_FORM_MAX_FIELDS);
			return refused;
		}
	}
	return 0;
}

/* The last error a failed delivery noted, or what a crash leaves. */
static void last_error(struct rx_worker *w, const char *id, long long deliveries, char *msg,
                       size_t n)
{
	const char *argv[] = {"HGET", w->errors, id};
	redisReply *rep = rx_redis_argv(&w->r, 3, argv, NULL);

	if (rep && rep->type == REDIS_REPLY_STRING)
		snprintf(msg, n, "%s (delivered %lld times)", rep->str, deliveries);
	else
		snprintf(msg, n, "delivered %lld times without a result (a worker died on it?)",
		         deliveries);
	freeReplyObject(rep);
}

enum rx_job_end rx_worker_job(struct rx_worker *w, const char *id, const redisReply *fields,
                              long long deliveries)
{
	struct rx_form form;
	struct outcome oc;
	const char *reply = NULL;
	char msg[700], rep_err[300];
	double t0 = rx_now_ms();
	enum rx_job_end end;

	memset(&form, 0, sizeof(form));
	memset(&oc, 0, sizeof(oc));
	form.limit = w->o.max_job_bytes;
	oc.field = "";
	rx_ctx_clear_error(w->jctx);
	if (deliveries > w->o.max_deliveries) {
		/* Fields looked at for the reply key only: this job is not run again. */
		to_form(fields, &form, &reply, &oc);
		last_error(w, id, deliveries, msg, sizeof(msg));
		end = dead(w, reply, id, msg, "", deliveries);
		goto out;
	}
	/* Beating while it runs: only a worker that died loses the job. */
	rx_heartbeat_begin(&w->hb, id);
	if (to_form(fields, &form, &reply, &oc) == 0)
		run_job(w, &form, &oc);
	else
		oc.field = "";
	rx_heartbeat_end(&w->hb);
	oc.ms = rx_now_ms() - t0;
	w->busy_ms += oc.ms;
	if (!reply) {
		snprintf(msg, sizeof(msg), "reply: missing (the result stream's key)%s%s",
		         oc.ok ? "" : "; ", oc.ok ? "" : oc.msg);
		end = dead(w, NULL, id, msg, "", deliveries);
	} else if (!oc.ok && oc.retry && deliveries < w->o.max_deliveries) {
		/* Left pending: XAUTOCLAIM hands it out again after claim_ms. */
		const char *argv[] = {"HSET", w->errors, id, oc.msg};
		redisReply *rep = must(w, 4, argv, NULL);
		end = rep ? RX_JOB_LEFT : RX_JOB_LOST;
		freeReplyObject(rep);
		w->retried++;
	} else if (!oc.ok && oc.retry) {
		snprintf(msg, sizeof(msg), "%s (delivered %lld times)", oc.msg, deliveries);
		end = dead(w, reply, id, msg, oc.field, deliveries);
	} else if (write_result(w, reply, id, &oc, deliveries, rep_err, sizeof(rep_err))) {
		end = RX_JOB_LOST;
	} else if (rep_err[0]) {
		end = dead(w, NULL, id, rep_err, "", deliveries);
	} else {
		if (oc.ok)
			w->ok++;
		else
			w->failed++;
		end = ack(w, id);
	}
out:
	outcome_free(&oc);
	rx_form_free(&form);
	return end;
}
