#pragma once
/// A Style: everything transfer needs, fitted from the exemplar frames (paper
/// §7; spec learning.md §3): the colour / label k-NN model, the width and
/// length Bayesian ridge models, the orientation model, the feature selection
/// that chose their inputs, the feature and basis names, the shot's
/// standardisation statistics (features/standardize.h, so another scene's
/// features can be mapped the same way, paper Fig. 12) and the parameters.
///
/// File format (docs/formats.md to be written from this): one JSON document,
///   {"format": "plume-style", "version": 2, "features": [...], "bases": [...],
///    "learn_frames": [...], "standardization": {...}, "settings": {...},
///    "selection": {...}, "color": {"features": [...], "count": n, "points":
///    <base64 float32 LE n×p>,
///              "rgba": <base64 float32 LE n×4>, "labels": <base64 int32 LE n>
///              (optional)},
///    "width" / "length": {"features", "coef", "intercept", "alpha", "lambda",
///    "iterations",
///              "clip_min", "clip_max"},
///    "orientation": {"features", "bases", "theta": nb rows of p+1,
///    "training_pixels", "rank"},
///    "training_sums" (version 2): {"scalar": {"n", "sx", "sy", "sxx", "sxy", "syy"},
///              "orientation": {"nb", "P", "n", "m", "r", "yy"}} — vectors and matrices as
///              base64 float64 LE, matrices row-major (StyleTrainingSums)}
/// Version 1 files (no training sums) still load; they cannot be refitted (adaptStyle).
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

inline constexpr int kStyleVersion = 2;

struct StyleSettings {
  ColorModelSettings color;
  FeatureSelectionSettings selection;
  BayesianRidgeSettings ridge;

  /// Throws InputError naming the first member out of range.
  void validate() const;
};

/// Sufficient statistics of the training pixels over every feature and basis of the style
/// (all of Style::features and Style::bases, whatever the selection chose), kept so a style can
/// be refitted without a feature or basis a target shot lacks (adaptStyle) without the exemplar
/// stacks: ≈ 80 KB for d = 16, 10 bases. Empty (n = 0) for version-1 files.
struct StyleTrainingSums {
  RegressionSums scalar;        ///< inputs: all features; targets (width, length)
  OrientationSums orientation;  ///< w = (1, all features), all bases

  bool empty() const { return !(scalar.n > 0.0) || !(orientation.n > 0.0); }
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
  StyleTrainingSums sums;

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

/// The style for a shot whose frames hold `featureNames` and `basisNames`, by the documented
/// policy for inputs the target lacks (issue: "refit without it, with a warning"): every model
/// that uses a missing feature (or, for orientation, a missing basis) is refitted on the same
/// training pixels without it —
///   - width, length: BayesianRidge on the stored sums of the remaining chosen features;
///   - orientation: the least-squares fit on the stored sums of the remaining chosen features
///     and the remaining bases;
///   - colour: the k-NN over the stored training samples with the missing columns dropped
///     (exactly a refit on the same subsample);
/// no new features are selected (the selection record's `chosen` is updated and its note says
/// why). Models that use only present inputs are returned unchanged. One warning per refitted
/// model names the missing inputs. Call once per shot. Throws InputError naming the input when a
/// refit is needed but the style has no training sums (version 1: retrain it), or when the
/// orientation model would be left without any basis.
struct StyleAdaptation {
  Style style;
  std::vector<std::string> missingFeatures;  ///< used by some model, absent from the shot
  std::vector<std::string> missingBases;     ///< used by the orientation model, absent from the shot
  std::vector<std::string> warnings;

  bool refitted() const { return !missingFeatures.empty() || !missingBases.empty(); }
};
StyleAdaptation adaptStyle(const Style& style, const std::vector<std::string>& featureNames,
                           const std::vector<std::string>& basisNames);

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
