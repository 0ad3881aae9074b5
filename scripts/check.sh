#!/bin/sh
# The whole test suite, as CI runs it: dependencies, a warnings-as-errors
# build with ctest, the NEON kernels under qemu-aarch64, then the same suite
# in an AddressSanitizer + UndefinedBehaviorSanitizer build, then a bounded
# run of the fuzzers. Run from anywhere; builds go to build/, build-arm/,
# build-asan/ and build-fuzz/ in the repository.
set -eu
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)

sh scripts/deps.sh

cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRETEX_WERROR=ON
cmake --build build -j "$jobs"
# Test 013 (the backend ops) runs every SIMD level this machine has, a
# printed SKIP for the others, so one ctest covers the machine's levels.
ctest --test-dir build --output-on-failure -j "$jobs"
# The NEON kernels, cross-built for AArch64 and run under qemu-user, once.
sh scripts/arm.sh build-arm

cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DRETEX_WERROR=ON -DRETEX_SANITIZE=ON \
	-DRETEX_FAULT_INJECTION=ON
cmake --build build-asan -j "$jobs"
# A sanitizer report exits 201 (ASan, LSan) or 202 (UBSan): never a code a
# test expects from retex (1-3 for its refusals), so a report in a child
# process run by a test fails that test too.
ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:exitcode=201" \
UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:exitcode=202" \
	ctest --test-dir build-asan --output-on-failure -j "$jobs"
# Fuzzing, bounded: every target for RETEX_FUZZ_SECONDS (50) on its corpus,
# any finding fails (scripts/fuzz.sh, docs/fuzzing.md; build-fuzz/).
sh scripts/fuzz.sh "${RETEX_FUZZ_SECONDS:-50}"
echo "check: all passed (build, build-asan and build-fuzz)"
