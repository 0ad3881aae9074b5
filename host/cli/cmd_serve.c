/* retex serve: the try-on over HTTP until SIGTERM (host/serve/serve.h,
 * docs/serving.md). The signals are the command's: it blocks SIGTERM and
 * SIGINT in every thread, waits for one, then drains. */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "core/registry.h"
#include "core/fs.h"
#include "serve/serve.h"

void rx_usage_serve(void)
{
	printf("usage: retex serve [--listen HOST:PORT] [--catalogue DIR] [--workers N] [--queue "
	       "N]\n"
	       "                   [--token-file F] [--cache-mb N] [--cache-dir DIR]\n"
	       "                   [--max-body-mb N] [--timeout S]\n"
	       "                   [--device cpu|opencl] [--render auto|vulkan|cpu] [--method M]\n"
	       "\n"
	       "Serves try-ons over HTTP (docs/serving.md): GET /healthz, /readyz, /metrics,\n"
	       "GET and POST /v1/garments, POST /v1/tryon. --listen 127.0.0.1:8080 by default\n"
	       "(port 0: any free one; the address is printed); an address other than loopback\n"
	       "needs --token-file (the bearer token every /v1/ request must carry). --catalogue\n"
	       "DIR: its garment bundle folders by folder name, and photos NAME.png|.jpg typed\n"
	       "by NAME.json {\"type\": \"tshirt\"} (mask: NAME.mask.png). --workers 1,\n"
	       "--queue 8 (a full queue is 503 with Retry-After), --cache-mb 256 (garments kept\n"
	       "decoded), --cache-dir DIR (garments' prepared parts and uploads kept there as\n"
	       "files, read back at start: a restart is warm), --max-body-mb 64, --timeout 15\n"
	       "(idle connection and whole-body deadline).\n"
	       "SIGTERM or SIGINT: stops accepting, finishes what is in flight, exits 0.\n");
}

/* The server's warnings (a cache file refused): the command's to print. */
static void warn(void *user, const char *msg)
{
	(void)user;
	fprintf(stderr, "retex serve: warning: %s\n", msg);
}

static int parse_listen(const char *v, char *host, size_t n, int *port)
{
	const char *colon = strrchr(v, ':');
	char *end;
	long p;

	if (!colon || colon == v || (size_t)(colon - v) >= n)
		return -1;
	p = strtol(colon + 1, &end, 10);
	if (*end || end == colon + 1 || p < 0 || p > 65535)
		return -1;
	memcpy(host, v, (size_t)(colon - v));
	host[colon - v] = '\0';
	*port = (int)p;
	return 0;
}

static enum rx_status read_token(struct rx_ctx *ctx, const char *path, char **out)
{
	void *buf = NULL;
	size_t n = 0;
	enum rx_status st = rx_fs_read(ctx, path, 4096, &buf, &n);
	char *t = buf;

	if (st != RX_OK)
		return st;
	while (n && (t[n - 1] == '\n' || t[n - 1] == '\r' || t[n - 1] == ' '))
		t[--n] = '\0';
	if (n < 16) {
		free(buf);
		return rx_error(ctx, RX_ERR_INVALID_ARG, "%s: a token of at least 16 characters",
		                path);
	}
	*out = t;
	return RX_OK;
}

int rx_cmd_serve(struct rx_ctx *ctx, int argc, char **argv)
{
	struct rx_serve_opts o;
	struct rx_serve *srv = NULL;
	char host[256] = "127.0.0.1", *token = NULL;
	const char *token_file = NULL;
	double mb;
	sigset_t set;
	enum rx_status st;
	int sig, left;

	rx_serve_defaults(&o);
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		if (!v)
			return rx_cli_usage_error("serve", "%s needs a value", a);
		i++;
		if (!strcmp(a, "--listen")) {
			if (parse_listen(v, host, sizeof(host), &o.port))
				return rx_cli_usage_error("serve", "--listen takes HOST:PORT");
		} else if (!strcmp(a, "--catalogue"))
			o.catalogue = v;
		else if (!strcmp(a, "--cache-dir"))
			o.cache_dir = v;
		else if (!strcmp(a, "--token-file"))
			token_file = v;
		else if (!strcmp(a, "--workers") && !rx_cli_parse_double(v, &mb) && mb >= 1 &&
		         mb <= 64)
			o.workers = (int)mb;
		else if (!strcmp(a, "--queue") && !rx_cli_parse_double(v, &mb) && mb >= 0 &&
		         mb <= 4096)
			o.queue = (int)mb;
		else if (!strcmp(a, "--cache-mb") && !rx_cli_parse_double(v, &mb) && mb >= 0 &&
		         mb <= 1 << 20)
			o.cache_bytes = (size_t)(mb * 1048576.0);
		else if (!strcmp(a, "--max-body-mb") && !rx_cli_parse_double(v, &mb) && mb > 0 &&
		         mb <= 4096)
			o.max_body = (size_t)(mb * 1048576.0);
		else if (!strcmp(a, "--timeout") && !rx_cli_parse_double(v, &mb) && mb >= 1 &&
		         mb <= 3600)
			o.timeout_s = (int)mb;
		else if (!strcmp(a, "--device")) {
			/* The compute path: geodesic fields and spline alike. */
			const struct rx_impl_entry *e;
			if (rx_cli_impl("serve", a, &rx_tps_registry, v, &e))
				return 2;
			o.engine.compute = (enum rx_impl)e->impl;
		} else if (!strcmp(a, "--render") && !strcmp(v, "auto")) {
			o.engine.render_auto = 1;
			o.engine.render = RX_IMPL_VULKAN;
		} else if (!strcmp(a, "--render")) {
			const struct rx_impl_entry *e;
			if (rx_cli_impl("serve", a, &rx_render_registry, v, &e))
				return 2;
			o.engine.render_auto = 0;
			o.engine.render = (enum rx_impl)e->impl;
		} else if (!strcmp(a, "--method"))
			o.engine.method = v;
		else
			return rx_cli_usage_error("serve", "bad option or value: %s %s", a, v);
	}
	if (rx_cli_parse_only)
		return 0;
	o.host = host;
	o.warn = warn;
	if (token_file && (st = read_token(ctx, token_file, &token)) != RX_OK)
		return rx_cli_fail(ctx, st);
	o.token = token;
	/* Blocked before any thread starts, so every thread inherits it and
	 * only sigwait below sees the signal. */
	sigemptyset(&set);
	sigaddset(&set, SIGTERM);
	sigaddset(&set, SIGINT);
	pthread_sigmask(SIG_BLOCK, &set, NULL);
	signal(SIGPIPE, SIG_IGN);
	rx_cli_malloc(o.workers + 1 > 2 ? o.workers + 1 : 2);
	st = rx_serve_start(ctx, &o, &srv);
	free(token);
	if (st != RX_OK)
		return rx_cli_fail(ctx, st);
	printf("retex serve: listening on http://%s:%d/\n", host, rx_serve_port(srv));
	fflush(stdout);
	sigwait(&set, &sig);
	left = rx_serve_drain(srv, 30);
	rx_serve_destroy(srv);
	printf("retex serve: %s, stopped%s\n", sig == SIGTERM ? "SIGTERM" : "SIGINT",
	       left ? " with requests still in flight" : "");
	return left ? 1 : 0;
}
