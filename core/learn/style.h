#pragma once
/// A Style: everything transfer needs, fitted from the exemplar frames (paper
/// §7; spec learning.md §3): the colour / label k-NN model, the width and
/// length Bayesian ridge models, the orientation model, the feature selection
/// that chose their inputs, the feature and basis names, the shot's
/// standardisation statistics (features/standardize.h, so another scene's
/// features can be mapped the same way, paper Fig. 12) and the parameters.
///
/// File format (docs/formats.md to be written from this): one JSON document,
///   {"format": "plume-style", "version": 1, "features": [...], "bases": [...],
///    "learn_frames": [...], "standardization": {...}, "settings": {...},
///    "selection": {...}, "color": {"features": [...], "count": n, "points":
///    <base64 float32 LE n×p>,
///              "rgba": <base64 float32 LE n×4>, "labels": <base64 int32 LE n>
///              (optional)},
///    "width" / "length": {"features", "coef", "intercept", "alpha", "lambda",
///    "iterations",
///              "clip_min", "clip_max"},
///    "orientation": {"features", "bases", "theta": nb rows of p+1,
///    "training_pixels", "rank"}}
/// Numbers are written with round-trip precision and blobs bit-exactly, so save
/// → load gives an identical Style (the kd-tree is rebuilt deterministically on
/// load). Loading is strict: a missing, mistyped or unknown key is an
/// InputError naming the file and the key path.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "features/standardize.h"
#include "learn/color_model.h"
#include "learn/feature_selection.h"
#include "learn/orientation_model.h"
#include "learn/ridge.h"
#include "learn/training_data.h"
#include "util/run_context.h"

namespace plume::learn {

inline constexpr int kStyleVersion = 1;

struct StyleSettings {
  ColorModelSettings color;
  FeatureSelectionSettings selection;
  BayesianRidgeSettings ridge;

  /// Throws InputError naming the first member out of range.
  void validate() const;
};

struct Style {
  int version = kStyleVersion;
  std::vector<std::string> features;  ///< feature names of the training stacks, in order
  std::vector<std::string> bases;     ///< basis names, in order
  std::vector<int> learnFrames;       ///< exemplar frame numbers
  features::StandardizationStats standardization;
  StyleSettings settings;
  FeatureSelection selection;
  ColorModel color;
  LinearScalarModel width, length;
  OrientationModel orientation;

  /// The features transfer reads (union of the models' inputs, in `features`
  /// order).
  std::vector<std::string> requiredFeatures() const;
};

/// Wall-clock seconds of the training stages.
struct StyleTimings {
  double sums = 0.0;       ///< per-fold normal equations (width/length, orientation)
  double selection = 0.0;  ///< feature selection
  double fits = 0.0;       ///< ridge and orientation solves
  double color = 0.0;      ///< colour model (subsample, kd-tree)
  double total = 0.0;
};

/// Fits a Style. `reuse`: a previous selection to keep (preview retraining; its
/// features must exist in the frames) instead of selecting again. Throws
/// InputError for no frames, inconsistent frames (sizes, names), non-finite
/// inputs, or an empty orientation set Ω.
Style trainStyle(const std::vector<TrainingFrame>& frames, const StyleSettings& settings,
                 const features::StandardizationStats& standardization, const RunContext& ctx,
                 const FeatureSelection* reuse = nullptr, StyleTimings* timings = nullptr);

nlohmann::json styleToJson(const Style& style);
/// Strict; `file` names the source in errors.
Style styleFromJson(const nlohmann::json& j, const std::string& file = "");
/// Atomic write (temp file, fsync, rename).
void saveStyle(const Style& style, const std::filesystem::path& path);
/// Throws InputError naming the file (and key) when it is unreadable or
/// malformed.
Style loadStyle(const std::filesystem::path& path);

/// Base64 (RFC 4648, padded) of bytes, and back (throws InputError on bad
/// input).
std::string base64Encode(const void* data, std::size_t size);
std::vector<unsigned char> base64Decode(const std::string& text);

}  // namespace plume::learn
