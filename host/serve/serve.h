/*
 * retex serve: the try-on over HTTP (docs/serving.md), on libmicrohttpd.
 * Warm state is kept across requests: one context and one engine
 * (include/retex.h) per worker, the garments decoded in the store
 * (serve/store.h). A request waits for a free worker in a bounded queue;
 * a full queue is 503 with Retry-After, never a hang.
 *
 * Library code: nothing here prints or touches signals; the command
 * (host/cli/cmd_serve.c) blocks SIGTERM, prints the address and drains.
 */
#ifndef RX_SERVE_SERVE_H
#define RX_SERVE_SERVE_H

#include <stddef.h>

#include "retex.h"

struct rx_serve_opts {
	const char *host;      /* IPv4 address to listen on ("127.0.0.1") */
	int port;              /* 0: any free port (rx_serve_port says which) */
	const char *catalogue; /* garment bundle folders; NULL: uploads only */
	const char *token;     /* bearer token for /v1/ (NULL: none; loopback only) */
	int workers;           /* try-ons at once (1) */
	int queue;             /* try-ons waiting beyond the workers (8) */
	size_t max_body;       /* bytes of a request body (64 MiB) */
	int timeout_s;         /* idle connection and whole-body deadline (15 s) */
	size_t cache_bytes;    /* garment store budget (256 MiB; 0: none) */
	const char *cache_dir; /* garments' parts and uploads kept as files (NULL: none) */
	/* A warning the command shows (a cache file refused); NULL: none. */
	void (*warn)(void *user, const char *msg);
	void *warn_user;
	struct rx_engine_opts engine;
};
void rx_serve_defaults(struct rx_serve_opts *o);

struct rx_serve;

/* Listens, then makes the workers' engines (/readyz is 503 until they are
 * made). Errors on ctx (borrowed; outlives the server). */
enum rx_status rx_serve_start(struct rx_ctx *ctx, const struct rx_serve_opts *o,
                              struct rx_serve **out);
int rx_serve_port(const struct rx_serve *s);
/* Stops accepting, waits up to timeout_s for the requests in flight, then
 * stops; returns the number still in flight when it gave up (0: drained). */
int rx_serve_drain(struct rx_serve *s, int timeout_s);
void rx_serve_destroy(struct rx_serve *s); /* NULL is fine; drains 0 s */

#endif
