#!/bin/sh
# The NEON kernels on AArch64 (issue 16): cross-compiles tests/arm/arm_kernels.c
# with the library's kernel objects (Debian's gcc-aarch64-linux-gnu, -static)
# and runs it under qemu-user (Debian's qemu-user: qemu-aarch64). Prints one
# PASS/FAIL/SKIP line per kernel; exit 0 when none failed. About a minute on
# 2 cores (most of it the compile). Usage: scripts/arm.sh [BUILD_DIR]
# (default build-arm/). Needs scripts/deps.sh's packages.
set -eu

ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=${1:-"$ROOT/build-arm"}
CC=${ARM_CC:-aarch64-linux-gnu-gcc}
QEMU=${ARM_QEMU:-qemu-aarch64}

for tool in "$CC" "$QEMU"; do
	if ! command -v "$tool" >/dev/null 2>&1; then
		echo "arm: $tool not found (scripts/deps.sh installs gcc-aarch64-linux-gnu and qemu-user)" >&2
		exit 1
	fi
done

# The kernels and what their drivers call, with the library's warnings; the
# devices, LAPACK and cJSON are tests/arm/arm_stubs.c.
SRC="host/core/ctx.c host/core/fault.c host/core/par.c host/core/registry.c
host/core/simd.c host/core/status.c
host/register/register_cpu.c host/register/register_pool.c
host/register/register_simd.c host/register/register_tps.c
host/tps/tps.c host/tps/tps_dist.c host/tps/tps_simd.c
host/geodesic/geodesic.c host/geodesic/geodesic_fmm.c
host/geodesic/geodesic_sweep.c host/geodesic/geodesic_tiles.c
host/mesh/mesh.c
tests/arm/arm_stubs.c tests/arm/arm_kernels.c"

mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
cd "$ROOT"
# shellcheck disable=SC2086
"$CC" -std=c11 -D_GNU_SOURCE -DCL_TARGET_OPENCL_VERSION=120 -O2 -g0 -Wall -Wextra -Wpedantic -Werror \
	-Ihost -Iinclude -I. -static -pthread -o "$OUT/arm_kernels" $SRC -lm
echo "arm: built $OUT/arm_kernels ($($CC --version | head -n 1))"
"$QEMU" "$OUT/arm_kernels"
