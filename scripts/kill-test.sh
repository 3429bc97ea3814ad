#!/usr/bin/env bash
# The autosave kill test at length: test_app's "killed app" case with 50 SIGKILLs (ctest runs 5).
# Usage: scripts/kill-test.sh [BUILD_DIR] [ROUNDS (default 50)]. Prints the rounds that had a
# recovery copy; fails on any corrupt project or lost autosaved stroke.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD="${1:-build}"
PLUME_KILL_ROUNDS="${2:-50}" "$BUILD/tests/test_app" -tc='*killed*' -s 2>&1 | grep -E "MESSAGE|ERROR|test cases|assertions" | grep -v "^$"
