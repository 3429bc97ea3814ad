#pragma once
/// The end-to-end driver behind `plume-cli run`: performs every pipeline stage Plume has and
/// reports, honestly, the stages not yet available (nothing is written for a stage that does
/// not exist yet).
#include <filesystem>
#include <string>
#include <vector>

#include "util/json_reader.h"
#include "util/run_context.h"

namespace plume::project {

struct RunOptions {
  std::filesystem::path outDir = "plume-out";
  int frameStart = 0;  ///< 0 = the scene's first frame
  int frameEnd = 0;    ///< 0 = the scene's last frame
  int frameStep = 1;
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
RunReport runPipeline(const std::string& sceneSpec, const RunOptions& options, const RunContext& ctx);

}  // namespace plume::project
