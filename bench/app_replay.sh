#!/usr/bin/env bash
# The app under load: a replay of colour dabs, annotation strokes and undos on a 1024² exemplar,
# under Xvfb and llvmpipe, printing the replay's report (UI-thread time per frame from NewFrame
# to RenderDrawData, the swap's wait excluded; first-view time; job latencies; idle CPU).
# Usage: bench/app_replay.sh [BUILD_DIR] [EDITS]   (defaults build, 240 edits: 1/3 each)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD="$(realpath "${1:-build}")"
EDITS="${2:-240}"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
"$BUILD/app/plume-cli" new 'builtin:rising-smoke?res=32&frames=24' "$TMP/proj" --width 1024 -q
"$BUILD/app/plume-cli" exemplar-from-render "$TMP/proj" -q
FRAME=$(sed -n 's/.*"frame": \([0-9]*\).*/\1/p' "$TMP/proj/project.json" | head -1)
{
  echo '[{"do": "open", "path": "'"$TMP/proj"'"}, {"do": "wait_idle", "timeout": 600},'
  echo ' {"do": "frame", "frame": '"$FRAME"'}, {"do": "frames", "count": 5}, {"do": "idle", "seconds": 10},'
  awk -v n="$EDITS" 'BEGIN {
    srand(7);
    for (i = 0; i < n; ++i) {
      x0 = 100 + int(rand() * 824); y0 = 100 + int(rand() * 824);
      x1 = 100 + int(rand() * 824); y1 = 100 + int(rand() * 824);
      k = i % 3;
      if (k == 0) printf(" {\"do\": \"tool\", \"name\": \"brush\"}, {\"do\": \"brush\", \"size\": %d, \"hardness\": 0.6, \"color\": [%.2f, %.2f, %.2f]},\n", 20 + int(rand() * 80), rand(), rand(), rand());
      if (k == 0) printf(" {\"do\": \"drag\", \"from\": [%d, %d], \"to\": [%d, %d], \"steps\": 12},\n", x0, y0, x1, y1);
      if (k == 1) printf(" {\"do\": \"tool\", \"name\": \"stroke\"}, {\"do\": \"drag\", \"from\": [%d, %d], \"to\": [%d, %d], \"steps\": 12},\n", x0, y0, x1, y1);
      if (k == 2) printf(" {\"do\": \"key\", \"key\": \"ctrl+z\"},\n");
    }
  }'
  echo ' {"do": "save"}, {"do": "wait_idle"}, {"do": "quit"}]'
} > "$TMP/replay.json"
XDG_CONFIG_HOME="$TMP/config" xvfb-run -a -s "-screen 0 1600x1000x24" "$BUILD/app/plume" --replay "$TMP/replay.json" \
  --size 1500x920 --report "$TMP/report.json" >/dev/null
cat "$TMP/report.json"
echo
