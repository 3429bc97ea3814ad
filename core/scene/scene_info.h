#pragma once
/// Machine-readable and human-readable descriptions of a scene (`plume-cli info`, the app's
/// scene panel): frames, grids with bounding boxes and value ranges, cameras, lights, surfaces.
#include <string>
#include <vector>

#include "scene/scene.h"
#include "util/json_reader.h"

namespace plume::scene {

/// Describes the scene; grids and cameras are reported for each frame in `frames`
/// (empty = the middle frame). Loads those frames (simulating builtins if not cached).
json::Json describeScene(const Scene& scene, const std::vector<int>& frames, const RunContext& ctx);

/// The same description as aligned text for a terminal.
std::string formatSceneDescription(const json::Json& description);

}  // namespace plume::scene
