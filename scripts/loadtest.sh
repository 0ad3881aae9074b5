#!/bin/sh
# Drives retex serve with wrk on loopback (docs/serving.md): one synthetic
# 512x424 scene and its garment (the bench frame's).
#   scripts/loadtest.sh [BUILD_DIR] [SECONDS] [RENDER]
#     concurrency 1, 2, 8 and 32 for SECONDS each (10 by default), then the
#     same frame through `retex bench pipeline --runs 15 --method default` (the
#     server's method) for the comparison,
#     and the two ratios of issue 17's goals: throughput at 8 / the bench's
#     frame rate, p99 at 1 / the frame median. Each round also prints the
#     server's CPU time per answered try-on.
#   scripts/loadtest.sh --overload [BUILD_DIR] [SECONDS] [RENDER]
#     64 connections for SECONDS (60 by default) against --queue 4: whether
#     the server stayed up, its peak resident memory (VmRSS each second),
#     the 503s and how many carried Retry-After, wrk's time-outs.
#   scripts/loadtest.sh --paired [BUILD_DIR] [ROUNDS] [RENDER]
#     ROUNDS (5 by default) rounds of: the bench's frame (--runs 30), wrk at
#     concurrency 1 for 10 s, wrk at 8 for 10 s. Each round's two ratios use
#     that round's own frame median, taken the same half-minute, and the
#     medians of the rounds' ratios are printed last, with the frame's own
#     slowest run over its median beside them: on a shared machine the
#     frame moved 89-181 ms between minutes (docs/serving.md, session 10), so
#     a bench a few minutes after the load measured the host more than the
#     server.
# WORKERS and QUEUE set the server's --workers and --queue. Each figure is
# printed with the load average beside it (a shared machine is noisy).
# Prints numbers; judges nothing. Needs wrk (scripts/deps.sh).
set -eu
MODE=ramp
case "${1:-}" in
--overload) MODE=overload; shift ;;
--paired) MODE=paired; shift ;;
esac
BUILD=${1:-build}
case $MODE in
overload) SECS=${2:-60} ;;
paired) ROUNDS=${2:-5}; SECS=${SECS:-10} ;;
*) SECS=${2:-10} ;;
esac
RENDER=${3:-cpu}
[ $MODE = overload ] && QUEUE=${QUEUE:-4}
BIN="$BUILD/retex"
HERE=$(cd "$(dirname "$0")" && pwd)
TMP=$(mktemp -d)
PID=
SAMPLER=
cleanup() {
	[ -n "$SAMPLER" ] && kill "$SAMPLER" 2>/dev/null || true
	[ -n "$PID" ] && kill -TERM "$PID" 2>/dev/null && wait "$PID" 2>/dev/null || true
	rm -rf "$TMP"
}
trap cleanup EXIT INT TERM

load() { # the 1, 5 and 15 minute load averages
	printf 'load %s' "$(cut -d' ' -f1-3 /proc/loadavg)"
}

# Seed 1's scene and its own garment: the frame `retex bench pipeline`
# times, so that the ratios below compare the same work (seed 7's scene
# took ~25 % longer a frame than seed 1's, which the ratios counted as the
# server's overhead).
"$BIN" synth --garment tshirt --seed 1 -o "$TMP/a" >/dev/null
mkdir "$TMP/cat" && cp -r "$TMP/a/garment" "$TMP/cat/g"
"$BIN" serve --listen 127.0.0.1:0 --catalogue "$TMP/cat" --render "$RENDER" \
	--workers "${WORKERS:-1}" --queue "${QUEUE:-8}" >"$TMP/srv.out" 2>"$TMP/srv.err" &
PID=$!
i=0
until grep -q listening "$TMP/srv.out" 2>/dev/null; do
	i=$((i + 1)); [ $i -gt 600 ] && { cat "$TMP/srv.err"; exit 1; }
	sleep 0.1
done
URL=$(sed -n 's/.*listening on \(http[^ ]*\)\/$/\1/p' "$TMP/srv.out")
echo "loadtest: $URL, render $RENDER, workers ${WORKERS:-1}, queue ${QUEUE:-8}, $(nproc) CPUs:" \
	"$(lscpu | sed -n 's/^Model name: *//p'), SIMD" \
	"$(grep -qw avx512f /proc/cpuinfo && echo avx512f || (grep -qw avx2 /proc/cpuinfo && echo avx2 || echo none))"

cpu_ticks() { # the server's user + system time so far, in clock ticks
	awk '{ print $14 + $15 }' /proc/$PID/stat
}

drive() { # concurrency seconds -> the wrk summary on one line, into $TMP/c$1
	before=$(load)
	t0=$(cpu_ticks)
	RETEX_SCENE="$TMP/a/scene" RETEX_GARMENT=g wrk -t 1 -c "$1" -d "$2s" --timeout 30s \
		-s "$HERE/loadtest.lua" "$URL" | grep -E 'Requests/sec|loadtest:|Non-2xx' |
		tr '\n' ' ' | tr -s ' ' >"$TMP/c$1"
	# CPU time per answered try-on: what the other loads on a shared
	# machine change least (wall times stretch with them).
	ok=$(sed -n 's/.* 200:\([0-9]*\).*/\1/p' "$TMP/c$1")
	cpu=$(awk -v a="$t0" -v b="$(cpu_ticks)" -v n="${ok:-0}" -v hz="$(getconf CLK_TCK)" \
		'BEGIN { if (n > 0) printf "%.1f ms", (b - a) * 1000 / hz / n; else printf "-" }')
	echo "concurrency $1 ($before before, $(load) after): $(cat "$TMP/c$1") server CPU per 200: $cpu"
}

if [ $MODE = overload ]; then
	# Resident memory each second while wrk runs.
	(while kill -0 "$PID" 2>/dev/null; do
		sed -n 's/^VmRSS:[[:space:]]*\([0-9]*\).*/\1/p' /proc/$PID/status; sleep 1
	done) >"$TMP/rss" 2>/dev/null &
	SAMPLER=$!
	drive 64 "$SECS"
	kill "$SAMPLER" 2>/dev/null || true; SAMPLER=
	if kill -0 "$PID" 2>/dev/null && curl -fsS "$URL/healthz" >/dev/null 2>&1; then
		echo "overload: the server stayed up (healthz 200 after it)"
	else
		echo "overload: the server is DOWN"
	fi
	echo "overload: peak VmRSS $(sort -n "$TMP/rss" | tail -1) kB over $(wc -l <"$TMP/rss") samples;" \
		"VmHWM $(sed -n 's/^VmHWM:[[:space:]]*//p' /proc/$PID/status); $(load) after"
	kill -TERM "$PID"; wait "$PID" && echo "serve: drained and exited 0"; PID=
	exit 0
fi

bench() { # runs -> the bench's frame line, into $TMP/bench
	"$BIN" bench pipeline --impl "$RENDER" --case frame --runs "$1" --method default 2>/dev/null |
		grep -E '^ *frame' >"$TMP/bench" || true
}

ratios() { # label -> the two ratios of $TMP/bench, $TMP/c8 and $TMP/c1
	MED=$(sed -n 's/.* median *\([0-9.]*\) ms.*/\1/p' "$TMP/bench")
	RPS8=$(sed -n 's/.*Requests\/sec: *\([0-9.]*\).*/\1/p' "$TMP/c8")
	MAX=$(sed -n 's/.* max *\([0-9.]*\) ms.*/\1/p' "$TMP/bench")
	P99=$(sed -n 's/.*p99 \([0-9.]*\) ms.*/\1/p' "$TMP/c1")
	[ -n "$MED" ] && [ -n "$RPS8" ] && [ -n "$P99" ] || { echo "$1: no figures"; return 0; }
	awk -v m="$MED" -v r="$RPS8" -v p="$P99" -v x="${MAX:-0}" -v l="$1" 'BEGIN {
		printf "%s: throughput at 8 / bench frame rate: %.2f (%.2f req/s / %.2f frames/s; goal >= 0.9)\n", l, r * m / 1000, r, 1000 / m
		printf "%s: p99 at 1 / frame median: %.2f (%.1f ms / %.1f ms; goal <= 1.3)\n", l, p / m, p, m
		printf "%s: the bench frame, its own max / median: %.2f (the host alone, no server)\n", l, x / m }' |
		tee -a "$TMP/ratios"
}

if [ $MODE = paired ]; then
	r=1
	while [ $r -le "$ROUNDS" ]; do
		echo "round $r: bench pipeline frame ($(load) before): $(bench "${BENCH_RUNS:-30}"; tr -s ' ' <"$TMP/bench")"
		drive 1 "$SECS"; sleep 3
		drive 8 "$SECS"; sleep 3
		ratios "round $r"
		r=$((r + 1))
	done
	for what in "throughput at 8" "p99 at 1" "its own max"; do
		grep "$what" "$TMP/ratios" | sed 's/.*: \([0-9.]*\) (.*/\1/' | sort -n |
			awk -v w="$what" '{ v[NR] = $1 } END {
				printf "median over %d rounds, %s ratio: %.2f (min %.2f, max %.2f)\n", NR, w,
					NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2, v[1], v[NR] }'
	done
	echo "serve peak resident: $(sed -n 's/^VmHWM:[[:space:]]*//p' /proc/$PID/status)"
	kill -TERM "$PID"; wait "$PID" && echo "serve: drained and exited 0"; PID=
	exit 0
fi

for c in 1 2 8 32; do
	drive "$c" "$SECS"
	# Requests wrk left in flight finish before the next round counts.
	sleep 3
done
echo "serve peak resident: $(sed -n 's/^VmHWM:[[:space:]]*//p' /proc/$PID/status)"
kill -TERM "$PID"; wait "$PID" && echo "serve: drained and exited 0"; PID=
echo "bench pipeline frame (same machine, in-process; $(load) before):"
# 15 runs: the ratios' denominator; 5 runs' median moved 80-99 ms between
# runs a minute apart (docs/serving.md, session 9).
bench "${BENCH_RUNS:-15}"
cat "$TMP/bench"
# The goals' ratios (issue 17): >= 0.9 and <= 1.3.
ratios ramp
