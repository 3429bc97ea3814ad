#pragma once
/// Data-driven feature selection per attribute: "model only what the scene
/// requires" (paper §7's adaptive selection; the released code has none, spec
/// learning.md §3.5, so this is a Plume addition — off gives the paper code's
/// behaviour, every feature for every attribute).
///
/// Greedy forward selection scored on held-out annotated pixels. The folds are
/// spatial (training_data.h spatialFold: 32-px blocks in a 2 × 2 checkerboard),
/// because neighbouring pixels have nearly equal features: a random split would
/// let any feature, noise included, "predict" a pixel from its neighbour. Score
/// = held-out error summed over the 4 folds, each fold predicted by a model
/// fitted on the other three. Starting from the empty set (the constant model),
/// each round adds the candidate that lowers the score most, if it lowers it by
/// more than `relativeMargin` of the current score; it stops otherwise.
/// Features that are constant over the training pixels (absent from the scene,
/// e.g. velocity in a static scene) are never candidates.
///
/// Held-out error and scoring of a subset, per attribute:
/// - width, length: mean squared error; BayesianRidge (ridge.h) on the sums of the other folds, the
///   fold's error a quadratic form of its own sums (no pass over pixels);
/// - orientation: mean |Σ a_j b_j − d*|² over Ω; sub-blocks of the per-fold Kronecker normal equations
///   (orientation_model.h), Cholesky with a 1e-9 relative ridge, quadratic form;
/// - colour: mean ΔE (CIE76 of the RGB) + 100·|Δalpha|; the k-NN model itself (same k and search) on
///   the subset, on a seeded subsample: ≤ colorTrainSamples training and ≤ colorQueries held-out
///   pixels per fold (the real model, not a proxy; a round costs ~0.1 s on 2 cores).
///
/// Importance per feature: for a chosen feature, the held-out error increase
/// when it alone is removed from the chosen set; for one not chosen, the
/// (possibly negative) decrease had it been added to the final set.
#include <string>
#include <vector>

#include "learn/color_model.h"
#include "learn/orientation_model.h"
#include "learn/ridge.h"
#include "learn/training_data.h"
#include "util/run_context.h"

namespace plume::learn {

struct FeatureSelectionSettings {
  bool enabled = true;            ///< false: every feature for every attribute (the paper code)
  int blockSize = 32;             ///< fold block side in pixels, ≥ 1 (default 32)
  double relativeMargin = 0.01;   ///< a feature must lower the held-out error by
                                  ///< this fraction, ≥ 0 (default 1%)
  int maxFeatures = 0;            ///< most features per attribute, 0 = no limit (default 0)
  int colorTrainSamples = 16384;  ///< colour scoring: training pixels per fold, ≥ 16 (default 16384)
  int colorQueries = 2048;        ///< colour scoring: held-out pixels per fold, ≥ 16 (default 2048)

  /// Throws InputError naming the first member out of range.
  void validate() const;
};

struct FeatureImportance {
  std::string name;
  bool chosen = false;
  bool candidate = false;   ///< false for features constant over the training pixels
  double importance = 0.0;  ///< chosen: error increase when removed; else: error
                            ///< decrease if added
};

/// The outcome of selection for one attribute.
struct AttributeSelection {
  std::vector<std::string> chosen;            ///< in order of selection
  double baselineError = 0.0;                 ///< held-out error of the constant model (no feature)
  double error = 0.0;                         ///< held-out error of the chosen set
  bool selected = false;                      ///< false when selection was off or impossible (all features)
  std::string note;                           ///< why selection was not done, if so
  std::vector<FeatureImportance> importance;  ///< one per feature, in stack order
};

struct FeatureSelection {
  AttributeSelection color, width, length, orientation;
};

/// Per-fold regression sums of all d features with targets (width, length).
std::array<RegressionSums, kFolds> accumulateScalarSums(const std::vector<const TrainingFrame*>& frames, int blockSize,
                                                        const RunContext& ctx);

/// Runs the selection for every attribute. `scalar` and `orientation` are the
/// per-fold sums (accumulated with the same blockSize), reused by the final
/// fits.
FeatureSelection selectFeatures(const std::vector<const TrainingFrame*>& frames,
                                const std::array<RegressionSums, kFolds>& scalar,
                                const FoldedOrientationSums& orientation, const ColorModelSettings& color,
                                const FeatureSelectionSettings& settings, const RunContext& ctx);

}  // namespace plume::learn
