#pragma once
/// Features over a frame range into a feature folder (`plume-cli features`): per frame the
/// engine's channels as EXR + JSON, optional previews, and a summary with per-channel ranges,
/// non-finite counts and timings.
#include <filesystem>
#include <vector>

#include "features/feature_settings.h"
#include "scene/scene.h"
#include "util/json_reader.h"

namespace plume::features {

struct FeatureRunOptions {
  std::vector<int> frames;  ///< frames to compute (validated against the scene's range)
  FeatureSettings settings;
  std::string preset = "standard";
  std::filesystem::path outDir;  ///< empty: compute and summarise only
  bool previews = false;
};

/// Computes and writes the frames; returns the JSON summary. Throws InputError for frames
/// outside the scene, Cancelled when cancelled.
json::Json computeFeatureSequence(const scene::Scene& scene, const FeatureRunOptions& options, const RunContext& ctx);

}  // namespace plume::features
