#!/usr/bin/env bash
# Runs each libFuzzer target of the sanitized build over its corpus (issue 18).
#
# Usage: scripts/fuzz.sh [SECONDS per target (default 60)] [TARGET ...]
#
# Builds the `sanitize` preset (clang, ASan + UBSan, libFuzzer; build-sanitize/) if needed, seeds
# each target's working corpus from tests/fuzz/corpus/TARGET/ (committed, small) plus, when
# ../shared is present, real files (the shared VDBs and scene files), then runs the target for
# SECONDS. A finding (crash, sanitizer report, leak, an exception other than InputError, an
# allocation over 2 GB) stops that target: its input is left in build-sanitize/fuzz/findings/
# and the script exits 1. Prints per target the executions, the corpus size and the findings.
# PLUME_FUZZ_BIN=DIR runs the fuzz_TARGET executables in DIR instead (no build: copies keep
# fuzzing while build-sanitize/ is rebuilt); PLUME_FUZZ_SEED=N fixes libFuzzer's seed (CI).
set -euo pipefail
cd "$(dirname "$0")/.."

SECONDS_PER_TARGET="${1:-60}"
shift || true
TARGETS=("$@")
[[ ${#TARGETS[@]} -gt 0 ]] || TARGETS=(vdb scene_file annotations obj style image project release replay)
BUILD=build-sanitize
WORK="$BUILD/fuzz"
SHARED=../shared/data/scenes

BIN="${PLUME_FUZZ_BIN:-$BUILD/tests/fuzz}"

build() {
  [[ -z ${PLUME_FUZZ_BIN:-} ]] || return 0
  [[ -f $BUILD/build.ninja ]] || cmake --preset sanitize >/dev/null
  ninja -C "$BUILD" "${TARGETS[@]/#/fuzz_}" >/dev/null
}

# seed TARGET: the committed seeds plus real files for the target, into WORK/corpus/TARGET.
seed() {
  local target=$1 dir="$WORK/corpus/$1"
  mkdir -p "$dir" "$WORK/findings/$target"
  cp -n tests/fuzz/corpus/"$target"/* "$dir"/ 2>/dev/null || true
  [[ -d $SHARED ]] || return 0
  case "$target" in
    vdb) for s in "$SHARED"/*/vdb/*_0001.vdb "$SHARED"/*/vdb/*_0012.vdb; do cp -n "$s" "$dir"/; done ;;
    scene_file) for s in "$SHARED"/*/scene.json; do cp -n "$s" "$dir/$(basename "$(dirname "$s")").json"; done ;;
    obj) for s in "$SHARED"/*/*.obj; do [[ -f $s ]] && cp -n "$s" "$dir"/; done ;;
    image) for s in "$SHARED"/small_fire/render/*; do cp -n "$s" "$dir"/; done ;;
  esac
}

# run TARGET: fuzz it for SECONDS_PER_TARGET; prints its line of the report.
run() {
  local target=$1 log="$WORK/$1.log"
  local status=ok
  if ! ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=0 LSAN_OPTIONS="suppressions=$PWD/$WORK/lsan.supp" \
      "$BIN/fuzz_$target" "$WORK/corpus/$target" -max_total_time="$SECONDS_PER_TARGET" -seed="${PLUME_FUZZ_SEED:-0}" \
      -rss_limit_mb=4096 -malloc_limit_mb=2048 -timeout=10 -artifact_prefix="$WORK/findings/$target/" \
      -print_final_stats=1 >"$log" 2>&1; then
    status=FINDING
  fi
  local execs corpus
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  corpus=$(find "$WORK/corpus/$target" -type f | wc -l)
  printf '%-12s %8s runs  corpus %5d  %s\n' "$target" "$execs" "$corpus" "$status"
  if [[ $status != ok ]]; then
    grep -E 'ERROR|SUMMARY|terminate|what\(\)' "$log" | head -5 | sed 's/^/    /'
    ls "$WORK/findings/$target" | sed 's/^/    finding: /'
    return 1
  fi
}

build
mkdir -p "$WORK"
cat tests/sanitize/lsan.supp tests/fuzz/lsan.supp >"$WORK/lsan.supp"  # the suite's and the targets' own
failed=0
for t in "${TARGETS[@]}"; do
  seed "$t"
  run "$t" || failed=1
done
exit $failed
