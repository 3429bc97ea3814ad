#!/usr/bin/env bash
# The sanitized half of the test path (issue 18; scripts/test.sh runs it after the normal suite):
#   1. installs clang and its runtimes (scripts/install-deps.sh --sanitize);
#   2. builds everything with AddressSanitizer + UBSan and libFuzzer's coverage (cmake --preset
#      sanitize → build-sanitize/);
#   3. runs the whole ctest suite there (GL under OSMesa included; the sanitizer options and
#      suppressions are in each test's environment, tests/CMakeLists.txt), which also holds the
#      leak check of `plume-cli run builtin:rising-smoke?res=32&frames=12` (leak_check_run, features
#      256 px wide, canvas 512);
#   4. runs each fuzz target for FUZZ_SECONDS (scripts/fuzz.sh; default 20), from the committed
#      seeds with a fixed libFuzzer seed (PLUME_FUZZ_SEED, default 18): CI checks that no known
#      input regresses; finding new ones is the long runs' job (docs/reliability.md).
# Usage: scripts/test-sanitized.sh [FUZZ_SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
FUZZ_SECONDS="${1:-20}"
scripts/install-deps.sh --sanitize
[[ -f build-sanitize/build.ninja ]] || cmake --preset sanitize
start=$(date +%s)
cmake --build build-sanitize -j"$(nproc)"
echo "test-sanitized: built in $(($(date +%s) - start)) s"
start=$(date +%s)
ctest --test-dir build-sanitize --output-on-failure -j"$(nproc)" --timeout 1800
echo "test-sanitized: suite in $(($(date +%s) - start)) s"
start=$(date +%s)
PLUME_FUZZ_SEED="${PLUME_FUZZ_SEED:-18}" scripts/fuzz.sh "$FUZZ_SECONDS"
echo "test-sanitized: fuzzing in $(($(date +%s) - start)) s"
