/* retex worker: try-ons from a Redis stream until SIGTERM (host/worker/,
 * docs/scaling.md). The signals are the command's: SIGTERM and SIGINT set a
 * flag the worker polls between jobs (the job in hand is finished and
 * acknowledged first); SIGUSR1 prints the counters. */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "core/registry.h"
#include "worker/worker.h"

void rx_usage_worker(void)
{
	printf("usage: retex worker --redis redis://HOST:PORT[/DB] [--stream retex:jobs] [--group "
	       "retex]\n"
	       "                    [--consumer NAME] [--claim-ms 30000] [--max-deliveries 3]\n"
	       "                    [--dead retex:dead] [--garments retex:garments] [--cache-mb "
	       "256]\n"
	       "                    [--max-job-mb 64] [--threads N] [--block-ms 500]\n"
	       "                    [--device cpu|opencl]"
	       " [--render auto|vulkan|cpu] [--method M]\n"
	       "\n"
	       "Serves try-on jobs from a Redis stream through a consumer group\n"
	       "(docs/scaling.md): a job is an entry with color, depth, optional ir, mask,\n"
	       "intrinsics, depth_unit_m, joints, method, one or more garment ids and reply (the\n"
	       "result stream's key). The result (job, status ok with one png a garment and\n"
	       "report, or status error with error and field) is added to the reply stream\n"
	       "before the job is acknowledged. Jobs another consumer left pending for\n"
	       "--claim-ms are taken over; a job delivered more than --max-deliveries times goes\n"
	       "to --dead with its error. Garments come from the hash --garments (ID: photo\n"
	       "bytes, ID:type, ID:mask; 'retex garments push'), kept decoded within --cache-mb.\n"
	       "A job whose fields pass --max-job-mb is answered with an error. Redis going away\n"
	       "is waited out (reconnects with backoff). --consumer: HOST-PID by default;\n"
	       "--threads: the online CPUs. SIGTERM or SIGINT: finishes and acknowledges the job\n"
	       "in hand, exits 0. SIGUSR1: prints the counters (Prometheus text) to stdout.\n");
}

static volatile sig_atomic_t stop_sig, dump_sig;

static void on_signal(int sig)
{
	if (sig == SIGUSR1)
		dump_sig = 1;
	else
		stop_sig = sig;
}

struct poll_state {
	struct rx_worker *w;
};

static int poll_signals(void *user)
{
	struct poll_state *ps = user;

	if (dump_sig && ps->w) {
		char *m = rx_worker_metrics(ps->w);
		dump_sig = 0;
		if (m) {
			fputs(m, stdout);
			fflush(stdout);
		}
		free(m);
	}
	return stop_sig != 0;
}

static int number(const char *v, long lo, long hi, long *out)
{
	return rx_cli_parse_long(v, lo, hi, out) == 0;
}

int rx_cmd_worker(struct rx_ctx *ctx, int argc, char **argv)
{
	struct rx_worker_opts o;
	struct rx_worker *w = NULL;
	struct poll_state ps = {NULL};
	struct sigaction sa;
	enum rx_status st;
	long v;

	rx_worker_defaults(&o);
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
		if (!val)
			return rx_cli_usage_error("worker", "%s needs a value", a);
		i++;
		if (!strcmp(a, "--redis"))
			o.redis = val;
		else if (!strcmp(a, "--stream"))
			o.stream = val;
		else if (!strcmp(a, "--group"))
			o.group = val;
		else if (!strcmp(a, "--consumer"))
			o.consumer = val;
		else if (!strcmp(a, "--dead"))
			o.dead = val;
		else if (!strcmp(a, "--garments"))
			o.garments = val;
		else if (!strcmp(a, "--claim-ms") && number(val, 1, 86400000, &v))
			o.claim_ms = (int)v;
		else if (!strcmp(a, "--max-deliveries") && number(val, 1, 1000, &v))
			o.max_deliveries = (int)v;
		else if (!strcmp(a, "--block-ms") && number(val, 1, 60000, &v))
			o.block_ms = (int)v;
		else if (!strcmp(a, "--cache-mb") && number(val, 0, 1 << 20, &v))
			o.cache_bytes = (size_t)v << 20;
		else if (!strcmp(a, "--max-job-mb") && number(val, 1, 4096, &v))
			o.max_job_bytes = (size_t)v << 20;
		else if (!strcmp(a, "--threads") && number(val, 1, 1024, &v))
			rx_ctx_set_threads(ctx, (int)v);
		else if (!strcmp(a, "--device")) {
			/* The compute path: geodesic fields and spline alike. */
			const struct rx_impl_entry *e;
			if (rx_cli_impl("worker", a, &rx_tps_registry, val, &e))
				return 2;
			o.engine.compute = (enum rx_impl)e->impl;
		} else if (!strcmp(a, "--render") && !strcmp(val, "auto")) {
			o.engine.render_auto = 1;
			o.engine.render = RX_IMPL_VULKAN;
		} else if (!strcmp(a, "--render")) {
			const struct rx_impl_entry *e;
			if (rx_cli_impl("worker", a, &rx_render_registry, val, &e))
				return 2;
			o.engine.render_auto = 0;
			o.engine.render = (enum rx_impl)e->impl;
		} else if (!strcmp(a, "--method"))
			o.engine.method = val;
		else
			return rx_cli_usage_error("worker", "bad option or value: %s %s", a, val);
	}
	if (!o.redis)
		return rx_cli_usage_error("worker", "--redis redis://HOST:PORT[/DB] is required");
	if (rx_cli_parse_only)
		return 0;
	memset(&sa, 0, sizeof(sa));
	sa.sa_handler = on_signal;
	sigemptyset(&sa.sa_mask);
	sigaction(SIGTERM, &sa, NULL);
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGUSR1, &sa, NULL);
	signal(SIGPIPE, SIG_IGN);
	o.poll = poll_signals;
	o.user = &ps;
	if ((st = rx_worker_create(ctx, &o, &w)) != RX_OK)
		return rx_cli_fail(ctx, st);
	ps.w = w;
	printf("retex worker: ready on %s, stream %s, group %s\n", o.redis, o.stream, o.group);
	fflush(stdout);
	st = rx_worker_run(w);
	if (st == RX_OK) {
		char *m = rx_worker_metrics(w);
		printf("retex worker: %s, stopped\n%s", stop_sig == SIGINT ? "SIGINT" : "SIGTERM",
		       m ? m : "");
		free(m);
	}
	rx_worker_destroy(w);
	return st == RX_OK ? 0 : rx_cli_fail(ctx, st);
}
