/* retex serve: POST /v1/tryon (serve_impl.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/rx.h"
#include "serve/serve_impl.h"
#include "serve/store.h"
#include "pipeline/map.h"

/* One PNG, or multipart/mixed with one PNG part a garment in request order. */
static enum MHD_Result send_pngs(struct request *rq, struct rx_ctx *ctx, const char **ids,
                                 struct rx_result **res, size_t n)
{
	static const char boundary[] = "retex-0f3a9c5e-part";
	void *png[RX_FORM_MAX_GARMENTS] = {0};
	size_t sz[RX_FORM_MAX_GARMENTS], total = 64;
	struct MHD_Response *r;
	enum MHD_Result ok = MHD_NO;
	char *body = NULL, type[96];
	size_t len = 0;

	for (size_t k = 0; k < n; k++) {
		if (rx_result_png(ctx, res[k], &png[k], &sz[k]) != RX_OK) {
			ok = rx_serve_error(rq, 500, "", rx_ctx_errmsg(ctx));
			goto out;
		}
		total += sz[k] + strlen(ids[k]) + 200;
	}
	if (n == 1) {
		body = png[0];
		len = sz[0];
		png[0] = NULL;
		snprintf(type, sizeof(type), "image/png");
	} else {
		if (!(body = rx_malloc_array(total, 1))) {
			ok = rx_serve_error(rq, 503, "", "out of memory");
			goto out;
		}
		for (size_t k = 0; k < n; k++) {
			len += (size_t)snprintf(
			        body + len, total - len,
			        "--%s\r\nContent-Type: image/png\r\nContent-Disposition: "
			        "attachment; name=\"garment\"; filename=\"%s.png\"\r\n\r\n",
			        boundary, ids[k]);
			memcpy(body + len, png[k], sz[k]);
			len += sz[k];
			len += (size_t)snprintf(body + len, total - len, "\r\n");
		}
		len += (size_t)snprintf(body + len, total - len, "--%s--\r\n", boundary);
		snprintf(type, sizeof(type), "multipart/mixed; boundary=%s", boundary);
	}
	if (!(r = MHD_create_response_from_buffer(len, body, MHD_RESPMEM_MUST_FREE))) {
		free(body);
		goto out;
	}
	MHD_add_response_header(r, "Content-Type", type);
	if (rq->report_hdr)
		MHD_add_response_header(r, "X-Retex-Report", rq->report_hdr);
	ok = MHD_queue_response(rq->conn, 200, r);
	MHD_destroy_response(r);
	rx_serve_count(rq->srv, rq->route, 200, rx_now_ms() - rq->t0);
	rq->answered = 1;
out:
	for (size_t k = 0; k < n; k++)
		rx_free(png[k]);
	return ok;
}

/* A request's method names the server's when both parse to one method
 * ("default" and what it stands for alike); NULL: the engine's default. */
static int same_method(const char *asked, const char *served)
{
	enum rx_map_method a, b;

	return rx_map_method_parse(asked, &a) == 0 &&
	       rx_map_method_parse(served ? served : "default", &b) == 0 && a == b;
}

enum MHD_Result rx_serve_tryon(struct request *rq)
{
	struct rx_serve *s = rq->srv;
	struct rx_capture_desc d;
	struct rx_form_error fe;
	const char *ids[RX_FORM_MAX_GARMENTS], *method;
	const struct rx_item *items[RX_FORM_MAX_GARMENTS];
	struct rx_result *res[RX_FORM_MAX_GARMENTS] = {0};
	int hit[RX_FORM_MAX_GARMENTS] = {0}, report;
	size_t n = 0, got = 0;
	struct rx_capture *cap = NULL;
	struct worker *w = NULL;
	struct slot *sl;
	enum MHD_Result ok;
	enum rx_status st;

	if (rx_form_tryon(&rq->form, &d, ids, &n, &report, &method, &fe))
		return rx_serve_error(rq, fe.http, fe.field, fe.msg);
	if (method && !same_method(method, s->o.engine.method))
		return rx_serve_error(rq, 400, "method",
		                      "method: this server maps with its --method only");
	if (!(sl = rx_serve_admit(s)))
		return rx_serve_error(rq, 503, "", "the server is busy: try again");
	/* Decoded before the worker's turn, beside another request's try-on. */
	if ((st = rx_capture_create(sl->ctx, &d, &cap)) != RX_OK) {
		ok = rx_serve_error(rq, rx_serve_http_status(st),
		                    rx_form_capture_field(rx_ctx_errmsg(sl->ctx)),
		                    rx_ctx_errmsg(sl->ctx));
		goto out;
	}
	w = rx_serve_turn(s);
	for (; got < n; got++)
		if ((st = rx_store_get(s->store, w->ctx, ids[got], &items[got], &hit[got])) !=
		    RX_OK) {
			ok = rx_serve_error(
			        rq, st == RX_ERR_INVALID_ARG ? 404 : rx_serve_http_status(st),
			        "garment", rx_ctx_errmsg(w->ctx));
			goto out;
		}
	if ((st = rx_engine_tryon(w->e, cap, items, n, res)) != RX_OK) {
		ok = rx_serve_error(rq, rx_serve_http_status(st), "", rx_ctx_errmsg(w->ctx));
		goto out;
	}
	/* The results are the request's own: the worker goes to the next
	 * request while this one encodes its answer. */
	for (; got > 0; got--)
		rx_store_put(s->store, ids[got - 1]);
	rx_serve_release(s, w);
	w = NULL;
	rx_capture_destroy(cap);
	cap = NULL;
	for (size_t k = 0; k < n; k++)
		rx_serve_stages(s, rx_result_report(res[k]));
	if (report || MHD_lookup_connection_value(rq->conn, MHD_HEADER_KIND, "X-Retex-Report"))
		rq->report_hdr = rx_form_report_json(ids, hit, res, n);
	ok = send_pngs(rq, sl->ctx, ids, res, n);
out:
	for (size_t k = 0; k < n; k++)
		rx_result_destroy(res[k]);
	for (size_t k = 0; k < got; k++)
		rx_store_put(s->store, ids[k]);
	rx_capture_destroy(cap);
	if (w)
		rx_serve_release(s, w);
	rx_serve_leave(s, sl);
	return ok;
}
