/*
 * Fork-join over the CPUs: the pattern of the stages that split independent
 * work (geodesic sources, spline rows) across threads. The threads are
 * helpers kept for the process (par.c says why), shared by every caller on
 * every thread; a helper that cannot be had (none idle and no more can
 * start) is not an error: its job runs on the caller's thread, so results
 * never depend on how many threads there were. A job may fork in turn.
 */
#ifndef RX_CORE_PAR_H
#define RX_CORE_PAR_H

#include <stddef.h>

#include "core/rx.h"

#define RX_PAR_MAX_THREADS 16

/* Threads for `tasks` independent pieces under ctx: rx_ctx_threads(ctx),
 * at most RX_PAR_MAX_THREADS and at most tasks; at least 1. */
size_t rx_par_threads(const struct rx_ctx *ctx, size_t tasks);

/* Calls fn(job k) for the nt (1..RX_PAR_MAX_THREADS) jobs of job_size bytes
 * at jobs, job 0 on the caller's thread and each other on a helper of its
 * own (or on the caller's, after job 0, where none can be had); returns
 * when all are done. jobs stays the caller's. Thread-safe. */
void rx_par_run(size_t nt, void (*fn)(void *job), void *jobs, size_t job_size);

#endif
