#!/usr/bin/env bash
# The autosave kill test at length: test_app's "killed app" case with 50 SIGKILLs (ctest runs 5).
# Usage: scripts/kill-test.sh [BUILD_DIR] [ROUNDS (default 50)]. Prints how many rounds had a
# recovery copy; on a failure (a corrupt project, a lost autosaved stroke, a replay that failed)
# the test's whole output, which also stays in $TMPDIR/plume-kill-test.log.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD="${1:-build}"
LOG="${TMPDIR:-/tmp}/plume-kill-test.log"
if PLUME_KILL_ROUNDS="${2:-50}" "$BUILD/tests/test_app" -tc='*killed*' -s >"$LOG" 2>&1; then
  grep -E "kills,|test cases|assertions" "$LOG"
else
  cat "$LOG"
  exit 1
fi
