#!/usr/bin/env bash
# The process-level fault tests at length (issue 18; ctest runs them briefly, label `fault`):
#   - plume-cli killed with SIGKILL at random moments of exemplar-from-render, import-exemplars,
#     train and render, KILLS times each (default 50: 200 kills) — after each the project must
#     reopen complete and a rerun must end with outputs identical to an uninterrupted run;
#   - SIGINT at random moments of each (within 1 s, exit 130, a message);
#   - the app killed while it draws, saves and autosaves, APP_KILLS times (default 50; needs
#     xvfb-run) — the project as last saved, the recovery copy whole and restorable.
# Usage: scripts/fault-test.sh [BUILD_DIR (default build)] [KILLS (default 50)] [APP_KILLS (default 50)]
# Prints the tests' summaries; on a failure the whole output, which also stays in
# $TMPDIR/plume-fault-test.log.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD="${1:-build}"
KILLS="${2:-50}"
APP_KILLS="${3:-50}"
LOG="${TMPDIR:-/tmp}/plume-fault-test.log"
export PLUME_CACHE_DIR="${PLUME_CACHE_DIR:-$PWD/$BUILD/test-cache}"
: >"$LOG"
status=0
PLUME_FAULT_KILLS="$KILLS" "$BUILD/tests/test_fault" -s >>"$LOG" 2>&1 || status=1
if [[ -x $BUILD/tests/test_app && $APP_KILLS -gt 0 ]]; then
  PLUME_KILL_ROUNDS="$APP_KILLS" "$BUILD/tests/test_app" -tc='*killed*' -s >>"$LOG" 2>&1 || status=1
fi
if [[ $status -eq 0 ]]; then
  grep -E "MESSAGE: .*(kills|SIGINT)|test cases|assertions" "$LOG" | sed 's/^.*MESSAGE: /  /'
else
  cat "$LOG"
  exit 1
fi
