#!/usr/bin/env bash
# The painted timeline: the bundled rising-smoke example (copied to a temporary folder) opened,
# its coherent sequence painted at preview quality (512², the project's style) once the shot's
# features are in the cache, then scrubbed over all 120 frames. Prints frames per second of the
# sequence and the UI thread's time per frame while scrubbing, under Xvfb and llvmpipe.
# Usage: bench/app_timeline.sh [BUILD_DIR] [FRAMES]: the sequence's first FRAMES frames (default
# 20) are painted and scrubbed. Their features should be in resources/examples/rising-smoke/features
# to measure the painting alone (`plume-cli transfer resources/examples/rising-smoke --frames
# 1:FRAMES --out /tmp/t` puts them there; else the app computes them, on one thread, first).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD="$(realpath "${1:-build}")"
FRAMES="${2:-20}"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
source bench/app_common.sh
copy_example "$TMP/proj"
cat > "$TMP/replay.json" <<JSON
[{"do": "open", "path": "$TMP/proj"}, {"do": "frame", "frame": 114}, {"do": "preview", "name": "painted"},
 {"do": "wait_idle", "timeout": 600}, {"do": "wait_sequence", "count": $FRAMES, "timeout": 3000},
 {"do": "scrub", "first": 1, "last": $FRAMES}, {"do": "scrub", "first": $FRAMES, "last": 1}, {"do": "quit"}]
JSON
run_replay "$TMP/replay.json" "$TMP/report.json"
mkdir -p resources/examples/rising-smoke/features
cp -rn "$TMP/proj/features/"* resources/examples/rising-smoke/features/ 2>/dev/null || true
/usr/bin/python3 - "$TMP/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
s = r["ui_thread_during_scrub"]
print(f"coherent sequence: {r['app']['sequence_frames_per_second']:.2f} frames per second (512² canvas; the first frame, which sets the painter up, left out)")
print(f"scrubbing {s['frames']} frames: UI thread p50 {s['p50_ms']:.1f} ms, p99 {s['p99_ms']:.1f} ms, max {s['max_ms']:.1f} ms")
PY
