#!/usr/bin/env bash
# Installs, builds and runs the whole test suite (CPU, GL under OSMesa, UI, CLI).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
BUILD_DIR="${PLUME_BUILD_DIR:-build}"
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)" --timeout 1200
