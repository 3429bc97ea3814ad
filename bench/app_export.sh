#!/usr/bin/env bash
# Export throughput: the app's export (File > Export, run by a replay under Xvfb) of the bundled
# rising-smoke example's first FRAMES frames at a 512-pixel canvas, beside `plume-cli render` of
# the same saved project with the same options, timed the same way (wall clock), in one run. The
# app's export saves, writes the style and runs that render as a child process, so the two
# should be within a few percent (target: 10 %).
# Usage: bench/app_export.sh [BUILD_DIR] [FRAMES (default 10)]. Uses the example's cached features.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD="$(realpath "${1:-build}")"
FRAMES="${2:-10}"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
source bench/app_common.sh
copy_example "$TMP/proj"
# Both renders read the same cached features: compute any missing ones first, outside the timing.
"$BUILD/app/plume-cli" train "$TMP/proj" -q >/dev/null
"$BUILD/app/plume-cli" transfer "$TMP/proj" --frames "1:$FRAMES" --out "$TMP/warm" -q >/dev/null
cat > "$TMP/replay.json" <<JSON
[{"do": "open", "path": "$TMP/proj"}, {"do": "preview", "name": "off"}, {"do": "wait_idle", "timeout": 600},
 {"do": "export", "path": "$TMP/app_out", "first": 1, "last": $FRAMES, "canvas": 512, "exr": false, "gif": false},
 {"do": "wait_idle", "timeout": 3000}, {"do": "quit"}]
JSON
run_replay "$TMP/replay.json" "$TMP/report.json"
t0=$(date +%s.%N)
"$BUILD/app/plume-cli" render "$TMP/proj" --frames "1:$FRAMES" --out "$TMP/cli_out" --canvas 512 --no-exr --no-gif -q >/dev/null
t1=$(date +%s.%N)
/usr/bin/python3 - "$TMP/report.json" "$t0" "$t1" "$FRAMES" <<'PY'
import json, sys
app = json.load(open(sys.argv[1]))["app"]["export_seconds"]
cli = float(sys.argv[3]) - float(sys.argv[2])
n = int(sys.argv[4])
print(f"| export of {n} frames at 512 px | seconds | frames per second |\n|---|---|---|")
print(f"| the app (File > Export: save, style, render as a child) | {app:.1f} | {n / app:.2f} |")
print(f"| plume-cli render of the saved project | {cli:.1f} | {n / cli:.2f} |")
print(f"the app takes {100.0 * (app / cli - 1.0):+.1f} % of the CLI's time")
PY
for f in $(seq -f "%04g" 1 "$FRAMES"); do
  cmp -s "$TMP/app_out/frames/frame_$f.png" "$TMP/cli_out/frames/frame_$f.png" || echo "frame $f differs between the app's export and the CLI's render"
done
