#!/bin/sh
# Drives retex serve with wrk on loopback (docs/serving.md): one synthetic
# 512x424 scene and its garment, concurrency 1, 2, 8 and 32 for SECONDS each
# (10 by default), then the same frame through `retex bench pipeline` for
# the comparison (its catalogue20 case runs too). WORKERS and QUEUE set the
# server's --workers and --queue. Prints numbers; judges nothing. Needs wrk (scripts/deps.sh).
#   scripts/loadtest.sh [BUILD_DIR] [SECONDS] [RENDER]
set -eu
BUILD=${1:-build}
SECS=${2:-10}
RENDER=${3:-cpu}
BIN="$BUILD/retex"
HERE=$(cd "$(dirname "$0")" && pwd)
TMP=$(mktemp -d)
PID=
cleanup() {
	[ -n "$PID" ] && kill -TERM "$PID" 2>/dev/null && wait "$PID" 2>/dev/null || true
	rm -rf "$TMP"
}
trap cleanup EXIT INT TERM

"$BIN" synth --garment tshirt --seed 7 -o "$TMP/a" >/dev/null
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
	"$(lscpu | sed -n 's/^Model name: *//p')"
for c in 1 2 8 32; do
	printf 'concurrency %s: ' "$c"
	RETEX_SCENE="$TMP/a/scene" RETEX_GARMENT=g wrk -t 1 -c "$c" -d "${SECS}s" --timeout 30s \
		-s "$HERE/loadtest.lua" "$URL" | grep -E 'Requests/sec|loadtest:|Non-2xx' | tr '\n' ' '
	echo
	# Requests wrk left in flight finish before the next round counts.
	sleep 3
done
echo "serve peak resident: $(sed -n 's/^VmHWM: *//p' /proc/$PID/status)"
kill -TERM "$PID"; wait "$PID" && echo "serve: drained and exited 0"; PID=
echo "bench pipeline frame (same machine, in-process):"
"$BIN" bench pipeline --impl "$RENDER" --runs 5 2>/dev/null | grep -E '^ *frame' || true
