#pragma once
/// Controlled fluctuations (paper §8; spec learning.md §4.1): the colour model's feature queries
/// are displaced by a smooth noise field whose magnitude falls with the distance Δ (in frames)
/// to the nearest exemplar, so frames near an exemplar keep its painterly irregularity and
/// frames far from every exemplar are not smeared.
///
/// Magnitude: the released code's Gaussian r(Δ) = (r_max − r_min)·exp(−Δ²/(2σ²)) + r_min with
/// σ = 8 frames (default), or the paper's eq. 23, r_min + r_of·exp(−r_Σ·Δ/unit), with Δ
/// normalised by `paperUnitFrames` (the paper does not state Δ's unit; in frames its r_Σ = 8
/// would vanish after one frame). Units: fractions of the longer image side.
/// Displacement, per feature (each its own noise, as the released code): three fBm fields of
/// 3D gradient noise (Perlin's improved noise with a seeded permutation) over normalised image
/// coordinates / spatialScale and frame / timeScale, each rescaled per frame to [0, 1]
/// (n ← (n/max|n| + 1)/2); D = r · n₀ · (n₁ − ½, n₂ − ½)/(‖·‖ + 1e-5); the feature is read at the
/// nearest pixel to x + D·max(W, H) (clamped). Only colour queries are displaced (width, length
/// and orientation are linear regressions: r_of = 0 for them in the paper).
#include <cstdint>
#include <string>
#include <vector>

#include "learn/training_data.h"
#include "util/settings_table.h"

namespace plume::learn {

struct RelocationSettings {
  bool enabled = true;          ///< false: no displacement
  double rMin = 0.0;            ///< r_min, in [0, 1] (default 0)
  double rMax = 0.04;           ///< r_max (Gaussian) or r_min + r_of (paper), in [r_min, 1] (default 0.04)
  double sigmaFrames = 8.0;     ///< σ of the Gaussian falloff in frames, > 0 (default 8)
  bool paperFalloff = false;    ///< use eq. 23 instead of the Gaussian
  double paperRate = 8.0;       ///< r_Σ of eq. 23, ≥ 0 (default 8)
  double paperUnitFrames = 24;  ///< Δ of eq. 23 is in units of this many frames, > 0 (default 24: seconds at 24 fps)
  double spatialScale = 0.2;    ///< noise feature size, fraction of the longer side, > 0 (default 100 px of 512)
  double timeScale = 1e5;       ///< frames per noise unit in time, > 0 (default 1e5: a static pattern, as the code)
  int octaves = 4;              ///< fBm octaves, 1..12 (default 4; lacunarity 2, persistence 0.5)
  int seed = 1;                 ///< noise seed

  /// Throws InputError naming the first member out of range.
  void validate() const;
};

/// The settings table (util/settings_table.h): `relocation.KEY` in a project's style and in
/// `plume-cli render --set`.
const std::vector<SettingsField<RelocationSettings>>& relocationSettingsFields();

/// r(Δ) for `frame`, Δ the distance in frames to the nearest exemplar frame; 0 without
/// exemplars or when disabled.
double relocationMagnitude(int frame, const std::vector<int>& exemplars, const RelocationSettings& settings);

/// Per feature of a stack (stack order), the pixel each pixel reads; empty inner vectors mean
/// "no displacement" for that feature.
struct Relocation {
  std::vector<std::vector<std::int32_t>> source;
};

/// The displacement of every feature named in `features` (others: none) of a W × H frame.
Relocation makeRelocation(const FeatureStack& stack, const std::vector<std::string>& features, int frame,
                          double magnitude, const RelocationSettings& settings);

}  // namespace plume::learn
