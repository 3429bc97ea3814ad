#pragma once
/// Standardisation of the screen features over a whole shot (paper §5.3; spec §7).
///
/// Statistics are pooled over every frame given to a StandardizationAccumulator and all their
/// pixels; they are kept in a small StandardizationStats (JSON-serialisable), so any subset of
/// frames, standardised later or elsewhere, maps identically. "Masked" statistics use the pixels
/// with raw transmittance T < maskTransmittance (1 − 1e-5). P(|x|) is the (100 − q)th percentile
/// of |x| over masked pixels with NumPy's linear interpolation (q = 1: the 99th).
///
/// | channel | standardised value |
/// |---|---|
/// | intensity_l (raw CIE L*) | L̃ = T_∞·tanh(θ_T·L*/200) (= T_∞(2 sigmoid(θ_T L*/100) − 1)), θ_T = ln((1 + T_1/T_∞)/(1
/// − T_1/T_∞)), T_∞ = 1.5, T_1 = 0.6; then −1 + 2(L̃ − min)/(max − min) over all pixels | | intensity_astar,
/// intensity_bstar | (a*/100 − mean)/m with means over all pixels and one m = max(|a − ā|, |b − b̄|) for both | |
/// intensity_l_gradient | clip to [0, g_max], g_max = mean + 2·std (masked); 2g/g_max − 1 | | gaussian_curvature,
/// mean_curvature | κ_G/C, κ_m/√C with C = max(P(|κ_G|), P(|κ_m|)²) | | apparent_relative_velocity_u/v/norm | ÷
/// max(P(|u|), P(|v|)); left raw when |v| ≤ 1e-9 everywhere (the t_obj/l_obj factor of the released code cancels) | |
/// transmittance | 2T − 1 (paper §5.3 lists transmittance among the standardised features; the released code computes
/// this and then saves the raw T, a quirk spec §7 flags) | | mean_free_path, temperature | 2x/P(|x|) − 1 | |
/// silhouette_distance | ξ / max ξ over all pixels | | apparent_normal_x/y/z | unchanged | Degenerate statistics (empty
/// mask, zero range or scale, max ξ ≤ 0) fall back to a scale of 1 (an offset of 0), so outputs are always finite.
/// Channels other than these are not output.
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace plume::features {

/// Parameters of the standardisation (spec §7 and §14).
struct StandardizationSettings {
  double toneInfinity = 1.5;              ///< T_∞ = L_M of the tone map, > toneOne (default 1.5)
  double toneOne = 0.6;                   ///< T_1: tone-mapped value of L* = 100, (0, T_∞) (default 0.6)
  double q = 1.0;                         ///< percentile (100 − q), q in [0, 100) (default 1 → 99th)
  double maskTransmittance = 1.0 - 1e-5;  ///< masked statistics use T < this (default 1 − 1e-5)
  double gradientSigmas = 2.0;            ///< gradient clip at mean + this·std, ≥ 0 (default 2)

  /// Throws InputError naming the first member out of range.
  void validate() const;
};

/// Shot statistics; every member is a plain number so the JSON round trip is exact.
struct StandardizationStats {
  StandardizationSettings settings;
  int frames = 0;                  ///< frames pooled
  double lightnessMin = 0.0;       ///< min of L̃ over all pixels
  double lightnessMax = 0.0;       ///< max of L̃
  double aMean = 0.0;              ///< mean of a*/100
  double bMean = 0.0;              ///< mean of b*/100
  double abScale = 1.0;            ///< m of the a*, b* row
  double gradientMax = 1.0;        ///< g_max
  double curvatureScale = 1.0;     ///< C
  double velocityScale = 1.0;      ///< divisor of u, v and norm (1 when the velocity is zero)
  double meanFreePathScale = 1.0;  ///< P(|d_s|)
  double temperatureScale = 1.0;   ///< P(|C_s|)
  double silhouetteMax = 1.0;      ///< max ξ
};

void to_json(nlohmann::json& j, const StandardizationStats& s);
/// Strict: throws InputError for a missing or unknown key, naming its path.
void from_json(const nlohmann::json& j, StandardizationStats& s);

/// The tone map L̃ of the table above for one L* value.
double toneMappedLightness(const StandardizationSettings& settings, double lstar);

/// Collects a shot's statistics one frame at a time (frames in any order). Keeps the masked
/// absolute values of the percentile features (6 floats per masked pixel at most).
class StandardizationAccumulator {
 public:
  explicit StandardizationAccumulator(StandardizationSettings settings = {});
  /// Adds one frame's raw channels (FrameFeatures::channels naming); missing features are
  /// skipped. The mask needs `transmittance`; without it every pixel counts as masked.
  /// Throws InputError when the channels differ in size.
  void add(const std::map<std::string, std::vector<float>>& channels);
  /// The statistics of the frames added so far.
  StandardizationStats finish() const;

 private:
  StandardizationSettings settings_;
  int frames_ = 0;
  double lightMin_ = 0.0, lightMax_ = 0.0;
  bool anyLight_ = false;
  double aSum_ = 0.0, bSum_ = 0.0;
  double abCount_ = 0.0;
  double aMin_ = 0.0, aMax_ = 0.0, bMin_ = 0.0, bMax_ = 0.0;
  double gradSum_ = 0.0, gradSq_ = 0.0, gradCount_ = 0.0;
  double velocityMax_ = 0.0;
  double silhouetteMax_ = 0.0;
  bool anySilhouette_ = false;
  std::vector<float> curvG_, curvM_, velU_, velV_, mfp_, temp_;
};

/// Standardised channels of one frame (the table above) from its raw channels; features absent
/// from `raw` are absent from the result. Throws InputError when the channels differ in size.
std::map<std::string, std::vector<float>> standardizeChannels(const std::map<std::string, std::vector<float>>& raw,
                                                              const StandardizationStats& stats);

}  // namespace plume::features
