#pragma once
/// The end-to-end driver behind `plume-cli run`: scene → project (the bundled example for a
/// builtin scene, else exemplar frames selected automatically and made from their own features)
/// → training → features, transfer, strokes and painting of every frame (project/render.h) →
/// PNG/EXR sequences, GIF, and MP4 when ffmpeg is installed.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "gpu/context.h"
#include "util/json_reader.h"
#include "util/run_context.h"

namespace plume::project {

struct RunOptions {
  std::filesystem::path outDir = "plume-out";
  int frameStart = 0;  ///< 0 = the scene's first frame
  int frameEnd = 0;    ///< 0 = the scene's last frame
  int frameStep = 1;
  std::vector<std::string> renderOverrides;  ///< `strokes.KEY=V`, `paint.KEY=V` (project/render.h)
  /// An existing outDir/project made for another scene is an InputError (exit 3); with `force`
  /// it is moved aside to outDir/project.replaced-N (nothing is deleted) and a new one is made.
  bool force = false;
  /// Feature settings of a new project (NewProjectOptions; unset = its defaults). An existing
  /// project whose settings differ from those given is refused like one of another scene.
  std::optional<std::string> featureQuality;
  std::optional<int> featureWidth;
};

struct StageReport {
  std::string name;   ///< "scene", "features", ...
  std::string paper;  ///< paper section
  bool available = false;
  double seconds = 0.0;
  json::Json details;  ///< figures and output paths (available stages)
};

struct RunReport {
  std::string scene;
  std::vector<StageReport> stages;
  std::vector<std::string> outputs;
  json::Json toJson() const;
};

/// Runs the pipeline on a scene (`builtin:NAME`, a scene file or folder) into options.outDir.
/// Painting uses `gl` (made current on this thread).
RunReport runPipeline(const std::string& sceneSpec, const RunOptions& options, gpu::Context& gl, const RunContext& ctx);

}  // namespace plume::project
