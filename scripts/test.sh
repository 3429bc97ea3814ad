#!/usr/bin/env bash
# Installs, builds and runs the whole test suite (CPU, GL under OSMesa, UI, CLI, app, fault
# tests), then the same suite under AddressSanitizer + UBSan and a short run of every fuzz target
# (scripts/test-sanitized.sh; PLUME_SKIP_SANITIZED=1 skips that half).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
BUILD_DIR="${PLUME_BUILD_DIR:-build}"
start=$(date +%s)
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)" --timeout 1200
echo "test: suite in $(($(date +%s) - start)) s"
if [[ ${PLUME_SKIP_SANITIZED:-0} != 1 ]]; then
  scripts/test-sanitized.sh
fi
