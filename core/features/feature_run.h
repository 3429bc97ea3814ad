#pragma once
/// Features of a frame range into a feature folder (`plume-cli features`): per frame the
/// engine's raw channels, the ten smoothed basis fields and the shot's standardisation
/// statistics, written as EXR + JSON, with optional previews, and a summary with per-channel
/// ranges, non-finite counts and timings.
///
/// Independence of the frame subset (issue 3): a frame's output depends only on its own
/// features, on the raw bases of its temporal neighbours f − w … f + w at the shot's native frame
/// rate (w from BasisSmoothingSettings, 11 at 24 fps with the RisingSmoke λ_t), and on the shot
/// statistics, which are pooled over a fixed sample of the shot — frames first + k − 1,
/// first + 2k − 1, … for k = `statsStep` (6, 12, …, 120 for a 120-frame shot: the exemplar
/// candidates of paper §6) — whatever frames are requested. So `--frames 1:120:30`, a farm slice and a full
/// run give identical values for the frames they share. Neighbours are computed but not written
/// (contiguous ranges share them; an isolated frame costs up to 2w + 1 frames). The statistics
/// are stored in `shot_stats.json` of the folder (and in every frame's sidecar) and reused by a
/// later run into the same folder with the same scene and settings, or given explicitly
/// (`statsFile`) to farm slices so that no slice recomputes them.
///
/// Folder layout: features_NNNN.exr (raw channels, bases as layers `<basis>.x`, `<basis>.y`),
/// features_NNNN.json (metadata, input hash, settings, timings, statistics), shot_stats.json,
/// preview_<channel>_NNNN.png (docs/formats.md).
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "features/basis_fields.h"
#include "features/feature_request.h"
#include "features/feature_settings.h"
#include "features/frame_features.h"
#include "features/standardize.h"
#include "scene/scene.h"
#include "util/json_reader.h"

namespace plume::features {

struct FeatureRunOptions {
  std::vector<int> frames;  ///< frames to compute (validated against the scene's range)
  FeatureSettings settings;
  std::string preset = "standard";
  /// Compute and smooth the basis fields (default true). Off: raw channels only, no neighbours.
  bool bases = true;
  /// Smoothing of the bases; framesPerSecond and frameStep are taken from the scene (native rate).
  BasisSmoothingSettings smoothing;
  StandardizationSettings standardization;
  /// Statistics sample: every statsStep-th frame, first + k − 1, first + 2k − 1, …, ≥ 1 (default
  /// 6, the candidates of exemplar selection, paper §6).
  int statsStep = 6;
  /// Shot statistics to use instead of computing them (a shot_stats.json); empty: compute or
  /// reuse the folder's.
  std::filesystem::path statsFile;
  /// The statsFile is meant for other settings (draft frames standardised as the project's are):
  /// no warning that its key differs.
  bool statsForOtherSettings = false;
  /// What to compute (feature_request.h): by default every channel and basis. The statistics
  /// sample is computed in full whatever is requested, so the shot statistics cover every
  /// channel and stay those of the full shot.
  FeatureRequest request;
  /// Into an outDir that already holds a frame for the same shot key and inputs, the layers it
  /// has and this run does not compute are kept (a later request adds only what is missing).
  std::filesystem::path outDir;  ///< empty: compute and summarise only
  /// Per-channel raw and standardised ranges and non-finite counts in the summary (default);
  /// off (a project's runs, which read none of it): "channels", "standardized_channels",
  /// "non_finite" and "all_finite" are null.
  bool ranges = true;
  bool previews = false;
  /// Called with every finished output frame (raw channels plus `<basis>.x/.y`), in order.
  std::function<void(const FrameFeatures&)> sink;
};

/// Computes and writes the frames; returns the JSON summary (with "plan": what was computed and
/// skipped and why, and "stage_seconds": wall seconds per engine stage over the computed frames).
/// Throws InputError for frames outside the scene or an unreadable statistics file, Cancelled
/// when cancelled.
json::Json computeFeatureSequence(const scene::Scene& scene, const FeatureRunOptions& options, const RunContext& ctx);

/// The inputs of the raw basis fields (basis_fields.h) from a frame's channels: pointers into
/// `features` (null where a channel is absent; valid while it lives).
BasisSources basisSources(const FrameFeatures& features);
/// Same, for the basis pairs in `pairs` only (the others null).
BasisSources basisSources(const FrameFeatures& features, const std::set<std::string>& pairs);

/// The layers (raw channels and `<basis>.x/.y`) of a feature folder's frame, from its sidecar;
/// empty when the frame is absent or its sidecar unreadable.
std::set<std::string> storedLayers(const std::filesystem::path& dir, int frame);

/// What of a plan's layers a frame holding `have` lacks, as a request for just that (empty()
/// when nothing is missing).
FeatureRequest missingFrom(const FeaturePlan& plan, const std::set<std::string>& have);

/// Names of the basis fields a frame holds (`<pair>_perp`, `<pair>_para`), from its channels.
std::vector<std::string> basisNames(const FrameFeatures& features);

/// The standardised channels (standardize.h) of a frame of a feature folder, from its raw
/// channels and the statistics in its sidecar, plus its bases (`<basis>.x/.y`) and mask
/// unchanged; of `layers` only, when given. Throws InputError naming the file when the frame or its statistics are missing.
std::map<std::string, std::vector<float>> readStandardizedFrame(const std::filesystem::path& dir, int frame,
                                                                int* width = nullptr, int* height = nullptr,
                                                                const std::set<std::string>* layers = nullptr);

/// The standardised channels of a frame already read (raw channels and the statistics of its
/// sidecar), plus its bases and mask unchanged: readStandardizedFrame without the file.
std::map<std::string, std::vector<float>> standardizedFrame(const FrameFeatures& raw, const StandardizationStats& stats);

/// The statistics of a shot_stats.json. Throws InputError naming the file and key.
StandardizationStats readShotStats(const std::filesystem::path& file, std::string* key = nullptr);

/// Settings as JSON (every member, snake_case), for metadata and hashing.
json::Json settingsJson(const FeatureSettings& settings);
json::Json smoothingJson(const BasisSmoothingSettings& settings);

}  // namespace plume::features
