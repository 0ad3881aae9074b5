#!/bin/sh
# Install what retex needs from Debian 12 packages. Idempotent: packages
# already present are skipped, so a second run costs only a dpkg query.
# Why each package is needed: docs/dependencies.md.
set -eu

PKGS="build-essential cmake pkg-config git
ocl-icd-opencl-dev opencl-c-headers pocl-opencl-icd clinfo
libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers vulkan-tools
glslang-tools spirv-tools
libopencv-dev
libopenni2-dev
liblapacke-dev libopenblas-dev
liblbfgs-dev
libsuitesparse-dev
libcjson-dev
libmicrohttpd-dev wrk
libhiredis-dev redis-server
libpng-dev libdeflate-dev
clang-14 libclang-rt-14-dev
gcc-aarch64-linux-gnu libc6-dev-arm64-cross qemu-user"
# The last line: scripts/arm.sh cross-builds the NEON kernels (the C library
# is a recommends of the compiler, so it is named) and runs them under
# qemu-aarch64.

missing=""
for p in $PKGS; do
	if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
		missing="$missing $p"
	fi
done

if [ -z "$missing" ]; then
	echo "deps: all packages present"
	exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
	SUDO=sudo
else
	SUDO=
fi
echo "deps: installing$missing"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
# shellcheck disable=SC2086
$SUDO apt-get install -y -q --no-install-recommends $missing
