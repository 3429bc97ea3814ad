#!/usr/bin/env bash
# Regenerates the pictures of docs/features.md from `plume-cli features --preview`.
# Usage: scripts/make-feature-pictures.sh [BUILD_DIR]   (default build/)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cli="${1:-$root/build}/app/plume-cli"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$cli" -q features builtin:rising-smoke --frames 60 --width 256 --stats-step 60 --preview --out "$tmp"
dest="$root/docs/images/features"
mkdir -p "$dest"
for n in intensity intensity_l intensity_astar intensity_l_tonemapped intensity_l_gradient transmittance mask \
  mean_free_path apparent_normal_x gaussian_curvature mean_curvature silhouette_distance \
  apparent_relative_velocity_norm intensity_gradient_perp silhouette_guided_perp apparent_normal_perp \
  apparent_relative_velocity_perp mean_free_path_gradient_perp; do
  cp "$tmp/preview_${n}_0060.png" "$dest/$n.png"
done
echo "wrote $(ls "$dest" | wc -l) pictures to $dest"
