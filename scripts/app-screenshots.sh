#!/usr/bin/env bash
# Screenshots of the app for docs/app.md: the bundled rising-smoke example project, copied into a
# temporary folder (never edited in resources/), opened and painted by a replay under Xvfb.
# Usage: scripts/app-screenshots.sh [BUILD_DIR] [OUT_DIR]   (defaults build, docs/images/app)
# The first run computes the exemplar's features (about a minute on 2 cores), and the painted
# timeline those of frames 1-20 (minutes, on one thread). SHOTS=toolbox makes only the toolbox's
# screenshots (the labelled exemplar, the file browser, the tools), which need no timeline.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD="${1:-build}"
OUT="$(realpath -m "${2:-docs/images/app}")"
mkdir -p "$OUT"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
cp -r resources/examples/rising-smoke "$TMP/rising-smoke"
# Reuse features a previous run of this script or `plume-cli train` left in the example's folder.
if [ -d resources/examples/rising-smoke/features ]; then cp -r resources/examples/rising-smoke/features "$TMP/rising-smoke/"; fi
cat > "$TMP/toolbox.json" <<JSON
[
 {"do": "open", "path": "$TMP/rising-smoke"},
 {"do": "wait_idle", "timeout": 600},
 {"do": "frame", "frame": 114},
 {"do": "preview", "name": "off"},
 {"do": "tool", "name": "region"},
 {"do": "frames", "count": 3},
 {"do": "brush", "size": 70},
 {"do": "drag", "from": [250, 280], "to": [270, 400], "steps": 20},
 {"do": "label", "action": "add", "name": "wisps"},
 {"do": "brush", "size": 36},
 {"do": "drag", "from": [170, 170], "to": [330, 130], "steps": 20},
 {"do": "drag", "from": [330, 150], "to": [300, 240], "steps": 20},
 {"do": "label", "action": "rename", "index": 0, "name": "core"},
 {"do": "layer", "name": "regions", "visible": true, "opacity": 0.6},
 {"do": "layer", "name": "colour", "visible": true, "opacity": 0.5},
 {"do": "swatch", "action": "add", "color": [0.95, 0.6, 0.25]},
 {"do": "swatch", "action": "add", "color": [0.1, 0.15, 0.4]},
 {"do": "swatch", "action": "add", "color": [0.85, 0.85, 0.8]},
 {"do": "frames", "count": 3},
 {"do": "screenshot", "path": "$OUT/labelled_exemplar.png"},
 {"do": "tool", "name": "select"},
 {"do": "drag", "from": [140, 200], "to": [300, 360], "steps": 10},
 {"do": "tool", "name": "comb"},
 {"do": "brush", "size": 60, "opacity": 0.8},
 {"do": "frames", "count": 3},
 {"do": "screenshot", "path": "$OUT/stroke_tools.png"},
 {"do": "key", "key": "ctrl+o"},
 {"do": "frames", "count": 4},
 {"do": "key", "key": "down"},
 {"do": "frames", "count": 3},
 {"do": "screenshot", "path": "$OUT/file_browser.png"},
 {"do": "key", "key": "escape"},
 {"do": "frames", "count": 2},
 {"do": "quit"}
]
JSON
run_replay() {
  XDG_CONFIG_HOME="$TMP/config" xvfb-run -a -s "-screen 0 1600x1000x24" "$BUILD/app/plume" --replay "$1" --size 1500x920
}
run_replay "$TMP/toolbox.json"
if [ "${SHOTS:-all}" = toolbox ]; then echo "screenshots in $OUT"; exit 0; fi
cp -r resources/examples/rising-smoke "$TMP/fresh" && rm -rf "$TMP/rising-smoke.edited" && mv "$TMP/rising-smoke" "$TMP/rising-smoke.edited" && mv "$TMP/fresh" "$TMP/rising-smoke"
cp -r "$TMP/rising-smoke.edited/features" "$TMP/rising-smoke/" 2>/dev/null || true
cat > "$TMP/replay.json" <<JSON
[
 {"do": "open", "path": "$TMP/rising-smoke"},
 {"do": "wait_idle", "timeout": 600},
 {"do": "frame", "frame": 114},
 {"do": "preview", "name": "off"},
 {"do": "frames", "count": 5},
 {"do": "screenshot", "path": "$OUT/gallery.png"},
 {"do": "view", "name": "silhouette_distance"},
 {"do": "layer", "name": "colour", "visible": true, "opacity": 0.35},
 {"do": "tool", "name": "stroke"},
 {"do": "brush", "size": 14},
 {"do": "drag", "from": [150, 330], "to": [250, 250], "steps": 20},
 {"do": "drag", "from": [330, 200], "to": [390, 300], "steps": 20, "shift": true},
 {"do": "tool", "name": "brush"},
 {"do": "brush", "size": 40, "hardness": 0.4, "opacity": 0.8, "color": [0.95, 0.6, 0.25]},
 {"do": "drag", "from": [200, 150], "to": [300, 170], "steps": 20},
 {"do": "frames", "count": 3},
 {"do": "screenshot", "path": "$OUT/feature_view_strokes.png"},
 {"do": "view", "name": "silhouette_guided_para"},
 {"do": "basis", "name": "arrows"},
 {"do": "layer", "name": "colour", "visible": false},
 {"do": "frames", "count": 3},
 {"do": "screenshot", "path": "$OUT/basis_arrows.png"},
 {"do": "view", "name": "intensity"},
 {"do": "basis", "name": "lic"},
 {"do": "layer", "name": "colour", "visible": true, "opacity": 0.85},
 {"do": "preview", "name": "side_by_side"},
 {"do": "fit"},
 {"do": "wait_idle", "timeout": 300},
 {"do": "frames", "count": 3},
 {"do": "screenshot", "path": "$OUT/live_preview.png"},
 {"do": "wait_sequence", "count": 20, "timeout": 3000},
 {"do": "frame", "frame": 12},
 {"do": "frames", "count": 3},
 {"do": "screenshot", "path": "$OUT/painted_timeline.png"},
 {"do": "frame", "frame": 114},
 {"do": "snapshot", "action": "keep"},
 {"do": "set", "key": "paint.style", "value": "pencil"},
 {"do": "wait_idle", "timeout": 300},
 {"do": "frames", "count": 3},
 {"do": "screenshot", "path": "$OUT/a_b_compare.png"},
 {"do": "quit"}
]
JSON
run_replay "$TMP/replay.json"
mkdir -p resources/examples/rising-smoke/features
cp -rn "$TMP/rising-smoke/features/"* resources/examples/rising-smoke/features/ 2>/dev/null || true
echo "screenshots in $OUT"
