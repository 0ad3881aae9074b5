/*
 * One hiredis connection that knows how to come back: retex worker, submit
 * and garments push talk to Redis through it. A command that loses the
 * connection returns NULL and leaves it closed; rx_redis_connect opens it
 * again (the caller waits between tries). One connection, one thread.
 */
#ifndef RX_WORKER_REDIS_H
#define RX_WORKER_REDIS_H

#include <stddef.h>

#include <hiredis/hiredis.h>

#include "retex.h"

struct rx_redis {
	char host[256];
	int port, db;
	int timeout_ms;  /* connect and reply time-out */
	redisContext *c; /* NULL while closed */
	unsigned long connects;
};

/* r from a redis://HOST:PORT[/DB] URL (RX_ERR_INVALID_ARG if malformed). */
enum rx_status rx_redis_init(struct rx_ctx *ctx, struct rx_redis *r, const char *url,
                             int timeout_ms);
/* Opens the connection (and SELECTs the db): one try, RX_ERR_IO on failure. */
enum rx_status rx_redis_connect(struct rx_ctx *ctx, struct rx_redis *r);
void rx_redis_close(struct rx_redis *r);
/* A command from argv (len[i] bytes each; len NULL: strlen). NULL when the
 * connection is lost (then closed); an error reply is a reply. Free the
 * reply with freeReplyObject. */
redisReply *rx_redis_argv(struct rx_redis *r, int argc, const char **argv, const size_t *len);
/* The same, printf-style (hiredis's %s and %b). */
redisReply *rx_redis_cmd(struct rx_redis *r, const char *fmt, ...);
/* 1 when reply is an error reply starting with prefix ("NOGROUP", "BUSYGROUP"). */
int rx_redis_is_error(const redisReply *reply, const char *prefix);

#endif
