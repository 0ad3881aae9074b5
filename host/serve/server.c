/* retex serve: the connection's callbacks, start and stop (serve.h). */
#include <arpa/inet.h>
#include <microhttpd.h>
#include <netinet/in.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "core/rx.h"
#include "serve/form.h"
#include "serve/serve_impl.h"
#include "serve/store.h"

void rx_serve_defaults(struct rx_serve_opts *o)
{
	memset(o, 0, sizeof(*o));
	o->host = "127.0.0.1";
	o->port = 8080;
	o->workers = 1;
	o->queue = 8;
	o->max_body = 64u << 20;
	o->timeout_s = 15;
	o->cache_bytes = 256u << 20;
	rx_engine_defaults(&o->engine);
}

/* ---- the connection's callbacks ----------------------------------------- */

static enum MHD_Result on_field(void *cls, enum MHD_ValueKind kind, const char *key,
                                const char *filename, const char *content_type,
                                const char *transfer_encoding, const char *data, uint64_t off,
                                size_t size)
{
	struct request *rq = cls;

	(void)kind, (void)filename, (void)content_type, (void)transfer_encoding;
	return rx_form_add(&rq->form, key, data, (size_t)off, size) ? MHD_NO : MHD_YES;
}

/*
 * The body is kept whole and given to the post processor in one call at its
 * end. libmicrohttpd 0.9.75's processor, given a short field's value in two
 * calls (wherever the network split the body there), reported the field
 * twice from offset 0: first empty, then whole, so a try-on's garment "g"
 * arrived as the two ids "" and "g" (test 911 met it under load; ~1 body
 * in 10^4 on loopback). The bodies' budget counts these bytes as they
 * come. Returns 0, or -1 with the refusal pending or the processor failed.
 */
static int feed(struct request *rq, const char *data, size_t n, int last)
{
	struct rx_serve *s = rq->srv;

	if (n) {
		/* The bodies being read hold at most (workers + queue) bodies'
		 * worth between them: beyond, this one is refused (503) and
		 * dropped. */
		rq->held += n;
		if (atomic_fetch_add(&s->body_bytes, n) + n > s->body_budget) {
			rq->pend_code = 503;
			rq->pend_msg = "the server is busy: try again";
			return -1;
		}
		if (rq->npbuf + n > s->o.max_body) {
			rq->pend_code = 413;
			rq->pend_msg = "the body is larger than the limit";
			return -1;
		}
		if (rq->npbuf + n > rq->cappbuf) {
			size_t cap = rq->cappbuf ? rq->cappbuf : 64 * 1024;
			char *p;
			while (cap < rq->npbuf + n)
				cap *= 2;
			if (!(p = rx_realloc_array(rq->pbuf, cap, 1))) {
				rq->pend_code = 503;
				rq->pend_msg = "out of memory";
				return -1;
			}
			rq->pbuf = p;
			rq->cappbuf = cap;
		}
		memcpy(rq->pbuf + rq->npbuf, data, n);
		rq->npbuf += n;
	}
	if (!last)
		return 0;
	n = rq->npbuf;
	rq->npbuf = 0;
	if (n && MHD_post_process(rq->pp, rq->pbuf, n) != MHD_YES)
		return -1;
	free(rq->pbuf); /* the form holds the fields now */
	rq->pbuf = NULL;
	rq->cappbuf = 0;
	return 0;
}

static enum MHD_Result refuse_later(struct request *rq, int code, const char *msg)
{
	rq->pend_code = code;
	rq->pend_msg = msg;
	return MHD_YES;
}

static enum MHD_Result begin(struct rx_serve *s, struct MHD_Connection *c, const char *url,
                             const char *method, void **con_cls)
{
	struct request *rq = rx_alloc_array(1, sizeof(*rq));
	const char *ct, *cl;

	if (!rq)
		return MHD_NO;
	rq->srv = s;
	rq->conn = c;
	rq->t0 = rx_now_ms();
	rq->route = rx_serve_route_of(method, url);
	rq->form.limit = s->o.max_body;
	rq->allow = rx_serve_allowed(rq->route);
	*con_cls = rq;
	/* Refusals wait for the end of the body (read and dropped, within the
	 * deadline): a reply sent over unread bytes would be lost to the reset
	 * that closing such a socket sends. A body beyond the limit is not
	 * worth reading: refused at once. */
	if (rq->route == RT_OTHER)
		return refuse_later(rq, 404, "no such route (see docs/serving.md)");
	if (!rx_serve_method_in(rq->allow, method))
		return refuse_later(rq, 405, "this route does not take that method (Allow)");
	if (!strcmp(method, "GET") || !strcmp(method, "HEAD"))
		return MHD_YES;
	cl = MHD_lookup_connection_value(c, MHD_HEADER_KIND, "Content-Length");
	if (cl && strtoull(cl, NULL, 10) > s->o.max_body)
		return rx_serve_error(rq, 413, "", "the body is larger than the limit");
	/* Before the body: an unauthorised client's bytes are never kept. */
	if (!rx_serve_authorised(rq))
		return refuse_later(rq, 401, "a bearer token is required");
	/* A full queue now is a 503 without parsing the body: under overload
	 * the refusals must stay cheap beside the try-ons. Admission proper
	 * comes after the body (rx_serve_admit). */
	if (rx_serve_full(s))
		return refuse_later(rq, 503, "the server is busy: try again");
	ct = MHD_lookup_connection_value(c, MHD_HEADER_KIND, "Content-Type");
	if (!ct || strncasecmp(ct, "multipart/form-data", 19))
		return refuse_later(rq, 415, "the body must be multipart/form-data");
	if (!(rq->pp = MHD_create_post_processor(c, 64 * 1024, on_field, rq)))
		return refuse_later(rq, 400, "multipart/form-data without a boundary");
	return MHD_YES;
}

static enum MHD_Result on_request(void *cls, struct MHD_Connection *c, const char *url,
                                  const char *method, const char *version, const char *upload_data,
                                  size_t *upload_data_size, void **con_cls)
{
	struct rx_serve *s = cls;
	struct request *rq = *con_cls;

	(void)version;
	if (!rq)
		return begin(s, c, url, method, con_cls);
	if (rq->answered) {
		*upload_data_size = 0; /* refused already: the rest is dropped */
		return MHD_YES;
	}
	if (*upload_data_size) {
		/* A client that sends a byte now and then has timeout_s for the
		 * whole body, not per byte. */
		if (rx_now_ms() - rq->t0 > 1000.0 * s->o.timeout_s) {
			*upload_data_size = 0;
			if (rq->form.refused == 413)
				return rx_serve_error(rq, 413, "",
				                      "the body is larger than the limit");
			if (rq->pend_code)
				return rx_serve_error(rq, rq->pend_code, "", rq->pend_msg);
			return rx_serve_error(rq, 408, "", "the body took too long");
		}
		/* A body refused part way is read to its end and dropped, then
		 * answered (as in begin); the deadline above bounds the reading. */
		if (rq->pp && !rq->pp_failed && !rq->pend_code &&
		    feed(rq, upload_data, *upload_data_size, 0))
			rq->pp_failed = 1;
		*upload_data_size = 0;
		return MHD_YES;
	}
	/* The whole body to the post processor (feed kept it). */
	if (rq->pp && !rq->pp_failed && !rq->pend_code && feed(rq, "", 0, 1))
		rq->pp_failed = 1;
	if (rq->pend_code)
		return rx_serve_error(rq, rq->pend_code, "", rq->pend_msg);
	if (!strcmp(method, "GET") || !strcmp(method, "HEAD"))
		return rx_serve_get_route(rq, url);
	/* A processor not in its final state: the body ended inside a part or
	 * before its closing boundary. */
	if (rq->pp && MHD_destroy_post_processor(rq->pp) != MHD_YES)
		rq->pp_failed = 1;
	rq->pp = NULL;
	return rx_serve_post_route(rq, url);
}

static void on_done(void *cls, struct MHD_Connection *c, void **con_cls,
                    enum MHD_RequestTerminationCode toe)
{
	struct request *rq = *con_cls;

	(void)cls, (void)c, (void)toe;
	if (!rq)
		return;
	if (rq->pp)
		MHD_destroy_post_processor(rq->pp);
	rx_form_free(&rq->form);
	free(rq->pbuf);
	atomic_fetch_sub(&rq->srv->body_bytes, rq->held);
	free(rq->report_hdr);
	free(rq);
	*con_cls = NULL;
}

/* ---- start and stop ----------------------------------------------------- */

static int loopback(const struct in_addr *a)
{
	return (ntohl(a->s_addr) >> 24) == 127;
}

enum rx_status rx_serve_start(struct rx_ctx *ctx, const struct rx_serve_opts *o,
                              struct rx_serve **out)
{
	struct sockaddr_in sa;
	struct rx_serve *s;
	enum rx_status st;
	unsigned limit;

	*out = NULL;
	memset(&sa, 0, sizeof(sa));
	sa.sin_family = AF_INET;
	sa.sin_port = htons((uint16_t)o->port);
	if (o->port < 0 || o->port > 65535 || inet_pton(AF_INET, o->host, &sa.sin_addr) != 1)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "--listen %s:%d: an IPv4 address and a port", o->host, o->port);
	/* Anyone who can reach the port can spend its CPUs and fill its store. */
	if (!loopback(&sa.sin_addr) && !(o->token && o->token[0]))
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "--listen %s: a non-loopback address needs --token-file", o->host);
	if (o->workers < 1 || o->workers > 64 || o->queue < 0 || o->queue > 4096)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "--workers 1..64, --queue 0..4096");
	if ((st = rx_serve_alloc(ctx, o, &s)) != RX_OK)
		return st;
	s->body_budget = (size_t)(o->workers + o->queue) * o->max_body;
	if ((st = rx_store_open_cached(ctx, o->catalogue, o->cache_bytes, &o->engine, o->cache_dir,
	                               o->warn, o->warn_user, &s->store)) != RX_OK)
		goto fail;
	/* Room for every admitted request, probes and refusals beside them: a
	 * client pool beyond the queue hears 503 with Retry-After on its
	 * connections rather than a reset at accept (each connection is a
	 * mostly idle thread). */
	limit = (unsigned)(o->workers + o->queue) * 2 + 128;
	s->d = MHD_start_daemon(MHD_USE_INTERNAL_POLLING_THREAD | MHD_USE_THREAD_PER_CONNECTION |
	                                MHD_USE_POLL | MHD_USE_ITC,
	                        0, NULL, NULL, on_request, s, MHD_OPTION_SOCK_ADDR, &sa,
	                        MHD_OPTION_CONNECTION_TIMEOUT, (unsigned)o->timeout_s,
	                        MHD_OPTION_CONNECTION_LIMIT, limit, MHD_OPTION_NOTIFY_COMPLETED,
	                        on_done, s, MHD_OPTION_END);
	if (!s->d) {
		st = rx_error(ctx, RX_ERR_IO, "--listen %s:%d: cannot listen (in use?)", o->host,
		              o->port);
		goto fail;
	}
	{
		const union MHD_DaemonInfo *i =
		        MHD_get_daemon_info(s->d, MHD_DAEMON_INFO_BIND_PORT);
		s->port = i ? i->port : o->port;
	}
	if ((st = rx_serve_workers(ctx, s)) != RX_OK)
		goto fail;
	atomic_store(&s->ready, 1);
	*out = s;
	return RX_OK;
fail:
	rx_serve_destroy(s);
	return st;
}

int rx_serve_port(const struct rx_serve *s)
{
	return s ? s->port : 0;
}

int rx_serve_drain(struct rx_serve *s, int timeout_s)
{
	double end = rx_now_ms() + 1000.0 * timeout_s;
	int left;

	if (!s || !s->d)
		return 0;
	atomic_store(&s->ready, 0);
	MHD_quiesce_daemon(s->d); /* no new connections; those open finish */
	while ((left = rx_serve_in_flight(s)) > 0 && rx_now_ms() < end) {
		struct timespec ts = {0, 20 * 1000 * 1000};
		nanosleep(&ts, NULL);
	}
	MHD_stop_daemon(s->d);
	s->d = NULL;
	return left;
}

void rx_serve_destroy(struct rx_serve *s)
{
	if (!s)
		return;
	rx_serve_drain(s, 0);
	rx_serve_free(s);
}
