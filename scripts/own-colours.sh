#!/usr/bin/env bash
# Issue 15, acceptance 3: `plume-cli run` on the shared two_colours and shelf_plume scenes (frame 24,
# 512 canvas), each painted frame checked against its Cycles render by bench/check_own_colours (hue
# per smoke region, the surfaces' lightness, the 1-5 px band outside the mask), and the contact
# sheets (Cycles | painting) written to docs/images/own_colours/.
# Usage: scripts/own-colours.sh [BUILD_DIR]   (needs ../shared/data; about 3 minutes on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD="${1:-build}"
DATA="$(realpath -m ../shared/data/scenes)"
[ -d "$DATA" ] || { echo "no shared scenes at $DATA" >&2; exit 77; }
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
mkdir -p docs/images/own_colours
for scene in two_colours shelf_plume; do
  "$BUILD/app/plume-cli" run "$DATA/$scene" --out "$TMP/$scene" --frames 24:24 --canvas 512 -q 2>/dev/null
  echo "== $scene, frame 24"
  "$BUILD/bench/check_own_colours" "$TMP/$scene/frames/frame_0024.png" "$DATA/$scene/render/${scene}_0024.png" \
    "$TMP/$scene/project/features" 24 --sheet "docs/images/own_colours/${scene}_0024.png"
done
