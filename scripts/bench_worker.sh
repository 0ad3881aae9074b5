#!/bin/sh
# The Redis queue's throughput and overhead (docs/scaling.md): a Redis of its
# own on a loopback port, one synthetic scene and its garment pushed to the
# catalogue, then
#  - 1 worker (--threads = all CPUs) and 2 workers (--threads = half each):
#    JOBS jobs with CONC in flight, jobs/s from retex submit --jobs;
#  - 1 worker, one job in flight: the p50 of enqueue -> result minus the
#    worker's own time for the job (decode, try-on, PNG encode), i.e. what
#    the queue adds.
# GARMENTS=K puts K garments in each job. Prints numbers and the CPU; judges nothing. Needs redis-server (scripts/deps.sh).
#   scripts/bench_worker.sh [BUILD_DIR] [JOBS] [SIZE]    (SIZE: WxH of the scene, 512x424)
set -eu
BUILD=${1:-build}
JOBS=${2:-40}
SIZE=${3:-512x424}
CONC=${CONC:-4}
# GARMENTS per job (1): the scene's part is made once for all of them.
GARMENTS=${GARMENTS:-1}
GARGS=$(for k in $(seq 1 "$GARMENTS"); do printf -- '--garment g7 '; done)
RENDER=${RENDER:-cpu}
BIN="$BUILD/retex"
TMP=$(mktemp -d)
PIDS=
cleanup() {
	for p in $PIDS; do kill -TERM "$p" 2>/dev/null || true; done
	for p in $PIDS; do wait "$p" 2>/dev/null || true; done
	rm -rf "$TMP"
}
trap cleanup EXIT INT TERM

NCPU=$(nproc)
PORT=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
URL="redis://127.0.0.1:$PORT"
mkdir "$TMP/redis"
redis-server --port "$PORT" --bind 127.0.0.1 --dir "$TMP/redis" --appendonly yes --save '' \
	--logfile "$TMP/redis.log" &
PIDS="$!"
i=0
until redis-cli -p "$PORT" ping >/dev/null 2>&1; do
	i=$((i + 1)); [ $i -gt 100 ] && { echo "redis-server did not start"; exit 1; }
	sleep 0.1
done
"$BIN" synth --garment tshirt --seed 7 --size "$SIZE" -o "$TMP/a" >/dev/null
"$BIN" garments push --redis "$URL" "$TMP/a/garment/image.png" --mask "$TMP/a/garment/mask.png" \
	--type tshirt --id g7 >/dev/null

echo "bench_worker: $SIZE scene, $GARMENTS garment(s) a job, render $RENDER, $JOBS jobs, $CONC in flight, $NCPU CPUs:" \
	"$(lscpu | sed -n 's/^Model name: *//p'); load $(cut -d' ' -f1-3 /proc/loadavg)"

# N workers of T threads each, warmed by two jobs; prints submit's line.
round() {
	n=$1 threads=$2 jobs=$3 conc=$4
	WPIDS=
	for k in $(seq 1 "$n"); do
		"$BIN" worker --redis "$URL" --consumer "b$n-$k" --render "$RENDER" --threads "$threads" \
			>"$TMP/w$n-$k.out" 2>"$TMP/w$n-$k.err" &
		WPIDS="$WPIDS $!"
	done
	PIDS="$PIDS $WPIDS"
	"$BIN" submit --redis "$URL" --scene "$TMP/a/scene" $GARGS -o "$TMP/warm$n" \
		--jobs $((2 * n)) --concurrency "$n" >/dev/null
	"$BIN" submit --redis "$URL" --scene "$TMP/a/scene" $GARGS -o "$TMP/out$n-$conc" \
		--jobs "$jobs" --concurrency "$conc" | sed -n 's/^retex submit: //p' | grep jobs/s
	for p in $WPIDS; do kill -TERM "$p"; wait "$p" 2>/dev/null || true; done
}
printf '1 worker,  %d threads: ' "$NCPU"; round 1 "$NCPU" "$JOBS" "$CONC"
printf '2 workers, %d thread(s) each: ' $(( NCPU / 2 > 0 ? NCPU / 2 : 1 )); round 2 $(( NCPU / 2 > 0 ? NCPU / 2 : 1 )) "$JOBS" "$CONC"
printf 'overhead, 1 worker, 1 in flight: '; round 1 "$NCPU" "$JOBS" 1
