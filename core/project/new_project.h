#pragma once
/// `plume-cli new SCENE PROJECT`: a new project folder for a scene, with its exemplar frames
/// chosen automatically (paper §6) and empty annotations sized to the feature resolution, ready
/// for painting.
#include <filesystem>
#include <optional>
#include <string>

#include "learn/exemplar_selection.h"
#include "project/project.h"
#include "util/run_context.h"

namespace plume::project {

struct NewProjectOptions {
  std::string featureQuality = "standard";  ///< the project's feature preset
  int width = 512;                          ///< exemplar (feature) width in pixels, ≥ 8
  bool select = true;                       ///< run exemplar selection; false: no exemplar yet
  learn::SelectionSettings selection;       ///< its options
};

struct NewProjectResult {
  Project project;
  std::optional<learn::SelectionResult> selection;
};

/// Creates and saves the project. Throws InputError when `dir` already holds a project (nothing
/// is overwritten), the scene cannot be opened or the options are bad; Cancelled when cancelled.
NewProjectResult createProject(const std::string& sceneSpec, const std::filesystem::path& dir,
                               const NewProjectOptions& options, const RunContext& ctx);

}  // namespace plume::project
