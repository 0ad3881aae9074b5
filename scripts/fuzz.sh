#!/bin/sh
# Builds the libFuzzer targets (clang, -fsanitize=fuzzer,address,undefined,
# build-fuzz/) and runs each one for SECONDS (default 60) on a scratch copy
# of its corpus in tests/fuzz/corpus/ with the dictionary. Any finding
# (crash, leak, sanitizer report, timeout, out-of-memory) fails the script;
# the reproducer is left in build-fuzz/findings/NAME/ (copy it into the
# corpus as regress-NAME after fixing). docs/fuzzing.md.
# Usage: scripts/fuzz.sh [SECONDS] [TARGET ...]
set -eu
cd "$(dirname "$0")/.."
secs=${1:-60}
[ $# -gt 0 ] && shift
targets=${*:-"scene_json garment_json truth_json png pfm ply obj oni cli form"}
jobs=$(nproc 2>/dev/null || echo 2)

# Debian's clang-14 package installs clang-14; the clang package adds clang.
cc=${FUZZ_CC:-$(command -v clang-14 || command -v clang || echo clang)}
cxx=${FUZZ_CXX:-$(command -v clang++-14 || command -v clang++ || echo clang++)}
# -O1 -g with assertions kept: what libFuzzer's documentation suggests, and
# quicker to compile than -O2 (the build is part of the CI stage's time).
CC=$cc CXX=$cxx cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=Debug -DRETEX_FUZZ=ON \
	-DCMAKE_C_FLAGS_DEBUG="-O1 -g" -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" >/dev/null
cmake --build build-fuzz -j "$jobs" >/dev/null

status=0
for t in $targets; do
	work=build-fuzz/corpus-run/$t
	found=build-fuzz/findings/$t
	rm -rf "$work" "$found"
	mkdir -p "$work" "$found"
	cp tests/fuzz/corpus/"$t"/* "$work"/
	dict=
	[ -f tests/fuzz/dict/"$t".dict ] && dict=-dict=tests/fuzz/dict/"$t".dict
	log=build-fuzz/fuzz-$t.log
	# New inputs go to the scratch copy, so the committed corpus only
	# changes through scripts/fuzz-corpus.sh (minimised).
	if ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=1" \
		UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
		build-fuzz/fuzz/fuzz_"$t" $dict -max_total_time="$secs" -timeout=20 \
		-rss_limit_mb=2048 -malloc_limit_mb=1024 -max_len=65536 -close_fd_mask=3 \
		-print_final_stats=1 -artifact_prefix="$found"/ "$work" >"$log" 2>&1; then
		runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
		echo "fuzz: $t: ${runs:-?} runs in ${secs} s, no finding"
	else
		echo "fuzz: $t: FINDING (log $log, input in $found/):" >&2
		grep -E "ERROR|SUMMARY|runtime error|Test unit written" "$log" | head -5 >&2
		status=1
	fi
done
exit $status
