/* One hiredis connection that knows how to come back (redis.h). */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/rx.h"
#include "worker/redis.h"
#include "worker/worker.h"

int rx_redis_url_parse(const char *url, char *host, size_t n, int *port, int *db)
{
	const char *p, *colon, *slash;
	char *end;
	long v;

	if (!url || strncmp(url, "redis://", 8))
		return -1;
	p = url + 8;
	slash = strchr(p, '/');
	colon = memchr(p, ':', slash ? (size_t)(slash - p) : strlen(p));
	if (!colon || colon == p || (size_t)(colon - p) >= n)
		return -1;
	v = strtol(colon + 1, &end, 10);
	if (end == colon + 1 || v < 1 || v > 65535 || (*end && *end != '/'))
		return -1;
	memcpy(host, p, (size_t)(colon - p));
	host[colon - p] = '\0';
	*port = (int)v;
	*db = 0;
	if (*end == '/' && end[1]) {
		const char *d = end + 1;
		v = strtol(d, &end, 10);
		if (end == d || *end || v < 0 || v > 1023)
			return -1;
		*db = (int)v;
	}
	return 0;
}

enum rx_status rx_redis_init(struct rx_ctx *ctx, struct rx_redis *r, const char *url,
                             int timeout_ms)
{
	memset(r, 0, sizeof(*r));
	if (rx_redis_url_parse(url, r->host, sizeof(r->host), &r->port, &r->db))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "--redis '%.200s': redis://HOST:PORT[/DB]",
		                url ? url : "");
	r->timeout_ms = timeout_ms;
	return RX_OK;
}

enum rx_status rx_redis_connect(struct rx_ctx *ctx, struct rx_redis *r)
{
	struct timeval tv = {r->timeout_ms / 1000, (r->timeout_ms % 1000) * 1000};
	redisReply *rep;

	rx_redis_close(r);
	r->c = redisConnectWithTimeout(r->host, r->port, tv);
	if (!r->c || r->c->err) {
		enum rx_status st = rx_error(ctx, RX_ERR_IO, "redis %s:%d: %s", r->host, r->port,
		                             r->c ? r->c->errstr : "out of memory");
		rx_redis_close(r);
		return st;
	}
	redisSetTimeout(r->c, tv);
	if (r->db) {
		rep = rx_redis_cmd(r, "SELECT %d", r->db);
		if (!rep || rep->type == REDIS_REPLY_ERROR) {
			enum rx_status st = rx_error(ctx, RX_ERR_IO, "redis: SELECT %d: %s", r->db,
			                             rep ? rep->str : "connection lost");
			freeReplyObject(rep);
			rx_redis_close(r);
			return st;
		}
		freeReplyObject(rep);
	}
	r->connects++;
	return RX_OK;
}

void rx_redis_close(struct rx_redis *r)
{
	if (r->c)
		redisFree(r->c);
	r->c = NULL;
}

/* A NULL reply means the connection is unusable (hiredis sets c->err). */
static redisReply *checked(struct rx_redis *r, void *rep)
{
	if (!rep)
		rx_redis_close(r);
	return rep;
}

redisReply *rx_redis_argv(struct rx_redis *r, int argc, const char **argv, const size_t *len)
{
	if (!r->c)
		return NULL;
	return checked(r, redisCommandArgv(r->c, argc, argv, len));
}

redisReply *rx_redis_cmd(struct rx_redis *r, const char *fmt, ...)
{
	va_list ap;
	void *rep;

	if (!r->c)
		return NULL;
	va_start(ap, fmt);
	rep = redisvCommand(r->c, fmt, ap);
	va_end(ap);
	return checked(r, rep);
}

int rx_redis_is_error(const redisReply *reply, const char *prefix)
{
	return reply && reply->type == REDIS_REPLY_ERROR && reply->str &&
	       !strncmp(reply->str, prefix, strlen(prefix));
}
