#!/usr/bin/env bash
# Issue 16, acceptance 1–2: the painted look of two real shots in oil — builtin:rising-smoke with
# its bundled style (120 frames) and the shared two_colours with automatic exemplars (24 frames),
# both at the default 1024 canvas — as render.json records it per frame: strokes per frame and per
# 1000 mask pixels, the void ratio, the mean ΔE of the painting from the transferred colour inside
# the mask, and the mask pixels no stroke paints.
# Usage: scripts/painted-look.sh [BUILD_DIR] [OUT_DIR]   (about 13 minutes on 2 cores; two_colours
# is skipped when ../shared/data is absent)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD="${1:-build}"
OUT="${2:-$(mktemp -d)}"
DATA="$(realpath -m ../shared/data/scenes)"
targets=("builtin:rising-smoke")
[ -d "$DATA/two_colours" ] && targets+=("$DATA/two_colours") || echo "no shared scenes at $DATA: two_colours skipped" >&2
for target in "${targets[@]}"; do
  name="$(basename "${target#builtin:}")"
  "$BUILD/app/plume-cli" run "$target" --out "$OUT/$name" -q >/dev/null
  /usr/bin/python3 - "$OUT/$name/render.json" "$name" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
frames = r["per_frame"]
worst_void = max(f["stroke_layer_void_fraction"] for f in frames)
print(f"== {sys.argv[2]}: {len(frames)} frames, {r['canvas'][0]}x{r['canvas'][1]} canvas, {r['style']}")
print(f"strokes per frame {r['mean_strokes']:.0f} ({r['mean_strokes_per_1000_mask_pixels']:.1f} per 1000 mask px), "
      f"void ratio mean {100 * r['mean_void_ratio']:.3f} % (max {100 * r['max_void_ratio']:.3f} %)")
print(f"mean dE {r['mean_delta_e']:.2f} (frames {min(f['mean_delta_e'] for f in frames):.2f}-"
      f"{max(f['mean_delta_e'] for f in frames):.2f}); unpainted mask pixels {r['stroke_layer_void_fraction']:.2e} "
      f"of the mask (worst frame {worst_void:.2e}); flicker {r['flicker']:.2f}")
EOF
done
