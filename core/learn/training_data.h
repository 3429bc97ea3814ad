#pragma once
/// Typed inputs of the learning models (paper §7; spec learning.md §0, §3.1):
/// the standardised feature stack and basis fields of a frame, and the exemplar
/// targets painted and annotated on an exemplar frame. Algorithms take these
/// structs, never files.
///
/// Conventions (all images W × H, row-major, row 0 at the **top**; Plume's
/// image convention, the released code's Y-up arrays are flipped at its file
/// edge):
///   - features: d floats per pixel, pixel-major (values[(y·W + x)·d + k]), in
///   the order of
///     `featureNames`; standardised as features/standardize.h does;
///   - bases: unit 2D vectors (x right, y up) or the zero vector, bases[((y·W +
///   x)·nb + j)·2 + c];
///   - orientation targets: unit (x right, y up) as learn/densify.h's
///   DenseAnnotation.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "learn/densify.h"
#include "util/error.h"

namespace plume::learn {

/// The feature order of spec learning.md §0 (the coefficient layout of every
/// model); temperature, present only in scenes with a temperature grid, comes
/// last.
const std::vector<std::string>& canonicalFeatureOrder();
/// The basis order of spec learning.md §0 (`<pair>_para`, `<pair>_perp` per
/// pair).
const std::vector<std::string>& canonicalBasisOrder();

/// Standardised features and basis fields of one frame.
struct FeatureStack {
  int width = 0;
  int height = 0;
  std::vector<std::string> featureNames;  ///< d names, ordered
  std::vector<float> values;              ///< W·H·d, pixel-major
  std::vector<std::string> basisNames;    ///< nb names, ordered
  std::vector<float> bases;               ///< W·H·nb·2, pixel-major, (x, y up) per basis
  std::vector<float> mask;                ///< W·H in [0, 1] (the feature engine's medium mask), or empty

  int pixels() const { return width * height; }
  int dims() const { return int(featureNames.size()); }
  int basisCount() const { return int(basisNames.size()); }
  const float* pixel(std::int64_t i) const { return values.data() + i * dims(); }
  const float* basis(std::int64_t i) const { return bases.data() + i * basisCount() * 2; }
  /// Index of a feature or basis by name; −1 when absent.
  int featureIndex(const std::string& name) const;
  int basisIndex(const std::string& name) const;
  /// Throws InputError (with ctx) for inconsistent sizes, duplicate names, or a
  /// non-finite feature or basis value (naming the feature and the pixel).
  void validate(const ErrorContext& ctx = {}) const;
};

/// Builds a FeatureStack from named standardised channels
/// (features/feature_run.h `readStandardizedFrame`): features in
/// canonicalFeatureOrder() that are present (temperature only when present),
/// bases `<basis>.x/.y` in canonicalBasisOrder() that are present, `mask` when
/// present. Channels outside the order are ignored. Throws InputError (with
/// ctx) for a channel of the wrong size, a basis with only one component, or
/// non-finite values.
FeatureStack featureStackFromChannels(const std::map<std::string, std::vector<float>>& channels, int width, int height,
                                      const ErrorContext& ctx = {});

/// What the artist made on one exemplar frame (spec §2): the painting and the
/// densified strokes.
struct ExemplarTargets {
  int width = 0;
  int height = 0;
  std::vector<float> rgba;          ///< W·H·4 sRGB-encoded RGBA in [0, 1] (the colour target, §2.5)
  std::vector<float> orientationX;  ///< W·H unit orientation, x right (DenseAnnotation)
  std::vector<float> orientationY;  ///< W·H, y up
  std::vector<float> strokeWidth;   ///< W·H, fraction of the longer image side
  std::vector<float> strokeLength;  ///< W·H, fraction of the longer image side
  std::vector<float> alpha;         ///< W·H in [0, 1] restricting orientation (§3.4), or empty (= 1)
  std::vector<int> labels;          ///< W·H region labels ≥ 0, or empty

  int pixels() const { return width * height; }
  /// Throws InputError (with ctx) for inconsistent sizes or non-finite values.
  void validate(const ErrorContext& ctx = {}) const;
};

/// Targets from the painting and the densified annotations (same size
/// required).
ExemplarTargets makeTargets(std::vector<float> rgba, const DenseAnnotation& dense, std::vector<float> alpha = {},
                            std::vector<int> labels = {});

/// Spatial folds for held-out scores (feature selection): blocks of blockSize ×
/// blockSize pixels in a 2 × 2 checkerboard pattern, so every held-out block is
/// surrounded by training blocks.
inline constexpr int kFolds = 4;
inline int spatialFold(int x, int y, int blockSize) {
  return ((x / blockSize) & 1) + 2 * ((y / blockSize) & 1);
}

/// One exemplar frame: its features and its targets (same size).
struct TrainingFrame {
  int frame = 0;  ///< animation frame number (for messages)
  FeatureStack features;
  ExemplarTargets targets;
};

}  // namespace plume::learn
