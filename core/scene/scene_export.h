#pragma once
/// Writes a scene (e.g. a builtin simulation) as a VDB sequence plus OBJ surfaces plus a Plume
/// scene file that reads back to the same scene (`plume-cli export-vdb`). Blender imports the
/// VDB sequence directly (Add → Volume → Import OpenVDB).
#include <filesystem>

#include "scene/scene.h"
#include "util/json_reader.h"

namespace plume::scene {

struct ExportOptions {
  int frameStart = 0;  ///< 0 = the scene's first frame
  int frameEnd = 0;    ///< 0 = the scene's last frame
  bool halfPrecision = false;
};

/// Exports into `dir` (created): vdb/<name>_####.vdb, surfaces/*.obj, scene.json.
/// Returns the written scene document.
json::Json exportScene(const Scene& scene, const std::filesystem::path& dir, const ExportOptions& options,
                       const RunContext& ctx);

/// Scene-file JSON for a scene's cameras, lights, medium and background over [first, last]
/// (volume and surfaces are added by the caller, which knows where their files are).
json::Json sceneDocument(const Scene& scene, int first, int last);

}  // namespace plume::scene
