/* retex serve's insides, for host/serve only. */
#ifndef RX_SERVE_IMPL_H
#define RX_SERVE_IMPL_H

#include <microhttpd.h>
#include <pthread.h>
#include <stdatomic.h>

#include "serve/form.h"
#include "serve/serve.h"

enum route {
	RT_HEALTHZ,
	RT_READYZ,
	RT_METRICS,
	RT_GARMENTS_GET,
	RT_GARMENTS_POST,
	RT_TRYON,
	RT_OTHER,
	RT_COUNT
};

#define RX_SERVE_CODES   16 /* distinct status codes counted per route */
#define RX_SERVE_BUCKETS 10

struct worker {
	struct rx_ctx *ctx;
	struct rx_engine *e;
	int busy;
};

/* An admitted request's own context, for the work outside a worker's turn
 * (decoding its images, encoding its answer) and that work's errors. */
struct slot {
	struct rx_ctx *ctx;
	int busy;
};

struct rx_serve {
	struct rx_serve_opts o;
	char *token; /* owned copy; NULL: none */
	struct MHD_Daemon *d;
	int port;
	atomic_int ready;
	atomic_size_t body_bytes; /* held by the bodies being read, at most body_budget */
	size_t body_budget;
	struct rx_store *store;
	/* Admission: admitted (each with a slot) = running + the rest (waiting
	 * for a worker, decoding or encoding), at most workers + queue. */
	pthread_mutex_t lock;
	pthread_cond_t free_worker;
	struct worker *w;
	struct slot *slots;
	int n_workers, n_slots, admitted, running, waiting;
	unsigned long next_ticket, started; /* the turns in order: tickets given, started */
	/* Metrics, under lock. */
	int codes[RT_COUNT][RX_SERVE_CODES];
	unsigned long counts[RT_COUNT][RX_SERVE_CODES];
	unsigned long tryon_buckets[RX_SERVE_BUCKETS + 1];
	double tryon_sum_s;
	unsigned long tryon_n;
	double stage_s[8];
};

struct request {
	struct rx_serve *srv;
	struct MHD_Connection *conn;
	struct MHD_PostProcessor *pp;
	struct rx_form form;
	double t0;
	int route, answered, pp_failed;
	char *report_hdr;  /* X-Retex-Report value, owned */
	const char *allow; /* the route's methods (a 405's Allow), static */
	int pend_code;     /* a refusal answered at the body's end (0: none) */
	size_t held;       /* body bytes counted in srv->body_bytes */
	const char *pend_msg;
	/* Body bytes not yet given to the post processor (server.c, feed). */
	char *pbuf;
	size_t npbuf, cappbuf;
};

enum rx_status rx_serve_alloc(struct rx_ctx *ctx, const struct rx_serve_opts *o,
                              struct rx_serve **out);
enum rx_status rx_serve_workers(struct rx_ctx *ctx, struct rx_serve *s);
void rx_serve_free(struct rx_serve *s);
int rx_serve_in_flight(struct rx_serve *s);
/* Admission in two steps: a slot (NULL when the queue is full: the caller
 * answers 503), then, once the request's images are decoded on the slot's
 * context, a worker, first come (decoded), first served. The worker goes
 * back as soon as the try-on is done, the slot after the answer is encoded,
 * so one request's decode and encode overlap another's try-on. */
struct slot *rx_serve_admit(struct rx_serve *s);
struct worker *rx_serve_turn(struct rx_serve *s);
void rx_serve_release(struct rx_serve *s, struct worker *w);
void rx_serve_leave(struct rx_serve *s, struct slot *sl);
/* 1 when a request arriving now would find the queue full. */
int rx_serve_full(struct rx_serve *s);
int rx_serve_http_status(enum rx_status st);
void rx_serve_count(struct rx_serve *s, int route, int code, double ms);
void rx_serve_stages(struct rx_serve *s, const char *report);
char *rx_serve_metrics(struct rx_serve *s);
/* serve_routes.c: responses and routes. */
enum MHD_Result rx_serve_error(struct request *rq, int code, const char *field, const char *msg);
int rx_serve_authorised(struct request *rq);
/* A GET or HEAD, a POST whose body is in (rq->form). */
enum MHD_Result rx_serve_get_route(struct request *rq, const char *url);
enum MHD_Result rx_serve_post_route(struct request *rq, const char *url);
/* The route of a URL (RT_*), the methods it takes ("GET, HEAD"), and
 * whether method is one of a list. */
int rx_serve_route_of(const char *method, const char *url);
const char *rx_serve_allowed(int route);
int rx_serve_method_in(const char *list, const char *method);
enum MHD_Result rx_serve_tryon(struct request *rq);

#endif
