/* retex serve: responses and routes (serve_impl.h). */
#include <microhttpd.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/rx.h"
#include "serve/form.h"
#include "serve/serve_impl.h"
#include "serve/store.h"

/* ---- responses ---------------------------------------------------------- */

static enum MHD_Result send_buf(struct request *rq, int code, const char *type, void *buf,
                                size_t len, int owned)
{
	struct MHD_Response *r =
	        buf ? MHD_create_response_from_buffer(
	                      len, buf, owned ? MHD_RESPMEM_MUST_FREE : MHD_RESPMEM_PERSISTENT)
	            : NULL;
	enum MHD_Result ok;

	if (!r) {
		if (owned)
			free(buf);
		return MHD_NO;
	}
	MHD_add_response_header(r, "Content-Type", type);
	if (code == 503)
		MHD_add_response_header(r, "Retry-After", "1");
	if (code == 401)
		MHD_add_response_header(r, "WWW-Authenticate", "Bearer");
	if (code == 405)
		MHD_add_response_header(r, "Allow", rq->allow);
	if (rq->report_hdr)
		MHD_add_response_header(r, "X-Retex-Report", rq->report_hdr);
	ok = MHD_queue_response(rq->conn, (unsigned)code, r);
	MHD_destroy_response(r);
	rx_serve_count(rq->srv, rq->route, code, rx_now_ms() - rq->t0);
	rq->answered = 1;
	return ok;
}

static enum MHD_Result send_text(struct request *rq, int code, const char *type, const char *s)
{
	return send_buf(rq, code, type, (void *)s, strlen(s), 0);
}

/* {"error": msg, "field": field}, msg escaped. */
enum MHD_Result rx_serve_error(struct request *rq, int code, const char *field, const char *msg)
{
	size_t n = strlen(msg), len = 0, cap = 2 * n + 96 + strlen(field);
	char *s = rx_malloc_array(cap, 1);

	if (!s)
		return send_text(rq, 503, "application/json", "{\"error\":\"out of memory\"}");
	len += (size_t)snprintf(s, cap, "{\"error\":\"");
	for (size_t i = 0; i < n && len + 8 < cap; i++) {
		unsigned char c = (unsigned char)msg[i];
		if (c == '"' || c == '\\')
			s[len++] = '\\', s[len++] = (char)c;
		else if (c >= 0x20 && c < 0x7f)
			s[len++] = (char)c;
		else
			s[len++] = ' '; /* control or non-ASCII: the message stays one line */
	}
	len += (size_t)snprintf(s + len, cap - len, "\",\"field\":\"%s\"}", field);
	return send_buf(rq, code, "application/json", s, len, 1);
}

/* ---- routes ------------------------------------------------------------- */

int rx_serve_authorised(struct request *rq)
{
	const char *h;
	size_t n;

	if (!rq->srv->token)
		return 1;
	h = MHD_lookup_connection_value(rq->conn, MHD_HEADER_KIND, "Authorization");
	n = strlen(rq->srv->token);
	/* Compared in full, whatever differs first: no timing hint. */
	if (!h || strncmp(h, "Bearer ", 7) || strlen(h + 7) != n)
		return 0;
	{
		unsigned char d = 0;
		for (size_t i = 0; i < n; i++)
			d |= (unsigned char)(h[7 + i] ^ rq->srv->token[i]);
		return d == 0;
	}
}

enum MHD_Result rx_serve_get_route(struct request *rq, const char *url)
{
	if (!strcmp(url, "/healthz"))
		return send_text(rq, 200, "text/plain", "ok\n");
	if (!strcmp(url, "/readyz"))
		return atomic_load(&rq->srv->ready)
		               ? send_text(rq, 200, "text/plain", "ready\n")
		               : send_text(rq, 503, "text/plain", "starting\n");
	if (!strcmp(url, "/metrics")) {
		char *m = rx_serve_metrics(rq->srv);
		return m ? send_buf(rq, 200, "text/plain; version=0.0.4", m, strlen(m), 1)
		         : rx_serve_error(rq, 503, "", "out of memory");
	}
	if (!strcmp(url, "/v1/garments")) {
		char *j;
		if (!rx_serve_authorised(rq))
			return rx_serve_error(rq, 401, "", "a bearer token is required");
		j = rx_store_list_json(rq->srv->store);
		return j ? send_buf(rq, 200, "application/json", j, strlen(j), 1)
		         : rx_serve_error(rq, 503, "", "out of memory");
	}
	return rx_serve_error(rq, 405, "", "this route does not take that method (Allow)");
}

static enum MHD_Result post_garment(struct request *rq)
{
	struct rx_blob photo, mask;
	struct rx_form_error fe;
	const char *type;
	char id[24], body[64];
	int created = 0;
	struct worker *w;
	struct slot *sl;
	enum rx_status st;
	enum MHD_Result r;

	if (rx_form_garment(&rq->form, &photo, &type, &mask, &fe))
		return rx_serve_error(rq, fe.http, fe.field, fe.msg);
	if (!(sl = rx_serve_admit(rq->srv)))
		return rx_serve_error(rq, 503, "", "the server is busy: try again");
	w = rx_serve_turn(rq->srv); /* preparing the garment's part: a try-on's work */
	st = rx_store_add(rq->srv->store, w->ctx, &photo, type, mask.data ? &mask : NULL, id,
	                  &created);
	if (st != RX_OK) {
		const char *msg = rx_ctx_errmsg(w->ctx);
		const char *f = !strncmp(msg, "mask", 4)                                  ? "mask"
		                : !strncmp(msg, "type", 4) || strstr(msg, "garment type") ? "type"
		                                                                          : "photo";
		r = rx_serve_error(rq, rx_serve_http_status(st), f, msg);
	} else {
		snprintf(body, sizeof(body), "{\"id\":\"%s\"}", id);
		r = send_buf(rq, created ? 201 : 200, "application/json", rx_strdup(body),
		             strlen(body), 1);
	}
	rx_serve_release(rq->srv, w);
	rx_serve_leave(rq->srv, sl);
	return r;
}

enum MHD_Result rx_serve_post_route(struct request *rq, const char *url)
{
	if (rq->form.refused == 413)
		return rx_serve_error(rq, 413, "", "the body is larger than the limit");
	if (rq->form.refused == 503)
		return rx_serve_error(rq, 503, "", "out of memory");
	if (rq->form.refused)
		return rx_serve_error(rq, 400, "", rq->form.why);
	if (rq->pp_failed)
		return rx_serve_error(rq, 400, "",
		                      "a malformed or truncated multipart/form-data body");
	if (!strcmp(url, "/v1/garments"))
		return post_garment(rq);
	return rx_serve_tryon(rq);
}

const char *rx_serve_allowed(int route)
{
	switch (route) {
	case RT_HEALTHZ:
	case RT_READYZ:
	case RT_METRICS: return "GET, HEAD";
	case RT_GARMENTS_GET:
	case RT_GARMENTS_POST: return "GET, HEAD, POST";
	case RT_TRYON: return "POST";
	default: return "";
	}
}

/* 1 when method is one of the list's ("GET, HEAD"), whole. */
int rx_serve_method_in(const char *list, const char *method)
{
	size_t n = strlen(method);

	for (const char *p = list; *p; p += strspn(p, ", ")) {
		size_t k = strcspn(p, ", ");
		if (k == n && !strncmp(p, method, n))
			return 1;
		p += k;
	}
	return 0;
}

int rx_serve_route_of(const char *method, const char *url)
{
	int post = !strcmp(method, "POST");

	if (!strcmp(url, "/healthz"))
		return RT_HEALTHZ;
	if (!strcmp(url, "/readyz"))
		return RT_READYZ;
	if (!strcmp(url, "/metrics"))
		return RT_METRICS;
	if (!strcmp(url, "/v1/garments"))
		return post ? RT_GARMENTS_POST : RT_GARMENTS_GET;
	if (!strcmp(url, "/v1/tryon"))
		return RT_TRYON;
	return RT_OTHER;
}

/* Answered once the body is read (on_request). */
