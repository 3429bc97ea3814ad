#!/usr/bin/env bash
# One step from a fresh clone: install the Debian packages, configure (Release) and build into
# build/. Extra arguments go to CMake's configure step (e.g. -DPLUME_SANITIZE=ON).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
BUILD_DIR="${PLUME_BUILD_DIR:-build}"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE="${PLUME_BUILD_TYPE:-Release}" "$@"
cmake --build "$BUILD_DIR" -j"$(nproc)"
