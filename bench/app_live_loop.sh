#!/usr/bin/env bash
# The live loop under load: a replay of 24 edits (12 annotation strokes, 12 colour dabs) on the
# bundled rising-smoke example (copied to a temporary folder), each followed by a wait for the
# retrain and the repainted quick preview, under Xvfb and llvmpipe. Prints the report's
# retrain and edit → preview times (median, p90) and the UI thread's frame times.
# Usage: bench/app_live_loop.sh [BUILD_DIR]. Uses resources/examples/rising-smoke/features when
# present (scripts/app-screenshots.sh or `plume-cli train` leave them), else computes them.
# KEEP=DIR keeps the report and the log there.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD="$(realpath "${1:-build}")"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
source bench/app_common.sh
copy_example "$TMP/proj"
{
  echo '[{"do": "open", "path": "'"$TMP/proj"'"}, {"do": "frame", "frame": 114}, {"do": "wait_idle", "timeout": 600},'
  awk 'BEGIN {
    srand(11);
    for (i = 0; i < 24; ++i) {
      x0 = 150 + int(rand() * 200); y0 = 100 + int(rand() * 300);
      x1 = x0 + int(rand() * 80) - 40; y1 = y0 + int(rand() * 80) - 40;
      if (i % 2 == 0) printf(" {\"do\": \"tool\", \"name\": \"stroke\"}, {\"do\": \"brush\", \"size\": 14},\n");
      else printf(" {\"do\": \"tool\", \"name\": \"brush\"}, {\"do\": \"brush\", \"size\": 40, \"color\": [%.2f, %.2f, %.2f]},\n", rand(), rand(), rand());
      printf(" {\"do\": \"drag\", \"from\": [%d, %d], \"to\": [%d, %d], \"steps\": 8}, {\"do\": \"wait_idle\", \"timeout\": 120},\n", x0, y0, x1, y1);
    }
  }'
  echo ' {"do": "quit"}]'
} > "$TMP/replay.json"
run_replay "$TMP/replay.json" "$TMP/report.json"
if [ -n "${KEEP:-}" ]; then mkdir -p "$KEEP" && cp "$TMP/report.json" "$TMP/err.txt" "$KEEP/"; fi
/usr/bin/python3 - "$TMP/report.json" <<'PY'
import json, statistics, sys
r = json.load(open(sys.argv[1]))
def q(v, p):
    v = sorted(v); return v[min(len(v) - 1, int(p * (len(v) - 1) + 0.5))] if v else float("nan")
app = r["app"]
retrain = app["retrain_seconds"][1:]        # the first one selects features at opening
edit = app["edit_to_preview_seconds"][1:]
print("| figure | median | p90 | n |\n|---|---|---|---|")
print(f"| retrain (selection reused) | {q(retrain, .5):.2f} s | {q(retrain, .9):.2f} s | {len(retrain)} |")
print(f"| edit -> retrained, repainted preview on screen | {q(edit, .5):.2f} s | {q(edit, .9):.2f} s | {len(edit)} |")
print(f"| first retrain at opening (features selected) | {app['retrain_seconds'][0]:.2f} s | | 1 |")
parts = app.get("edit_to_preview_parts", [])[1:]
if parts:
    keys = ["to_retrain", "retrain", "to_preview", "queued", "transfer", "strokes", "paint", "to_screen"]
    print("edit -> preview, median of each part: " + ", ".join(f"{k} {q([p[k] for p in parts], .5):.3f} s" for k in keys))
u = r["ui_thread"]
print(f"UI thread per frame: p50 {u['p50_ms']:.1f} ms, p99 {u['p99_ms']:.1f} ms, max {u['max_ms']:.1f} ms over {u['frames']} frames")
PY
