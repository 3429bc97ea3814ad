#!/usr/bin/env bash
# Makes the example projects bundled for the builtin scenes, reproducibly: each is a project
# (`plume-cli new`: exemplar frames selected automatically) whose exemplars are made from their
# frames' own features (`plume-cli exemplar-from-render`: palette colour layer, strokes along a
# basis field). Each exemplar records the input hash of the features it was made from; `train`
# warns when the scene no longer gives those features (e.g. after a solver change) — rerun this
# script then.
# Usage: resources/examples/make_examples.sh [BUILD_DIR]   (default build/)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
cli="${1:-$here/../../build}/app/plume-cli"
make_example() {
  local name="$1" scene="$2"
  shift 2
  rm -rf "${here:?}/$name"
  "$cli" -q new "$scene" "$here/$name"
  "$cli" -q exemplar-from-render "$here/$name" "$@"
  rm -rf "${here:?}/$name/features"
}
make_example rising-smoke builtin:rising-smoke --basis silhouette_guided_para
make_example fire builtin:fire --basis apparent_relative_velocity_perp --color-feature temperature
