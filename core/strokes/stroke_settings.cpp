#include "strokes/stroke_settings.h"

#include <string>

#include <fmt/format.h>

namespace plume::strokes {

namespace {

void requireRange(double v, double lo, double hi, bool loOpen, bool hiOpen, const char* key) {
  const bool ok = (loOpen ? v > lo : v >= lo) && (hiOpen ? v < hi : v <= hi);
  if (!ok)
    throw InputError(fmt::format("stroke setting {} = {} is outside {}{}, {}{}", key, v, loOpen ? "(" : "[", lo, hi,
                                 hiOpen ? ")" : "]"),
                     {.key = std::string("/strokes/") + key});
}

}  // namespace

void StrokeSettings::validate() const {
  requireRange(widthFactor, 0.0, 1e3, true, false, "width_factor");
  requireRange(lengthFactor, 0.0, 1e3, true, false, "length_factor");
  requireRange(widthRandomFactorRelative, 0.0, 1.0, false, true, "width_random_factor_relative");
  requireRange(lengthRandomFactorRelative, 0.0, 1.0, false, true, "length_random_factor_relative");
  requireRange(angularRandomOffsetDeg, 0.0, 180.0, false, false, "angular_random_offset_deg");
  requireRange(randomOffsetFactor, 0.0, 1e3, false, false, "random_offset_factor");
  requireRange(strokeStepLength, 0.0, 0.5, true, false, "stroke_step_length");
  requireRange(strokeStepLengthAccuracy, 0.0, 0.5, true, false, "stroke_step_length_accuracy");
  requireRange(consecutiveFailureMax, 1, 1e9, false, false, "consecutive_failure_max");
  requireRange(textureStartMaxRandomOffset, 0.0, 0.5, false, true, "texture_start_max_random_offset");
  requireRange(textureEndMaxRandomOffset, 0.0, 0.5, false, true, "texture_end_max_random_offset");
  requireRange(sortType, 0, 3, false, false, "sort_type");
  requireRange(removeHiddenStrokesThrContribution, 0.0, 1.0, false, true, "remove_hidden_strokes_thr_contribution");
  requireRange(removeHiddenStrokesThrAlpha, 0.0, 1.0, false, false, "remove_hidden_strokes_thr_alpha");
  requireRange(numTextures, 1, 64, false, false, "num_textures");
  requireRange(textureLengthMipmapLevel, 1, 8, false, false, "texture_length_mipmap_level");
  requireRange(fps, 0.0, 1e4, true, false, "fps");
  requireRange(advectionSubsteps, 1, 1000, false, false, "advection_substeps");
  requireRange(occupancyThreshold, 0.0, 1.0, true, false, "occupancy_threshold");
  requireRange(seed, 0, 2147483647.0, false, false, "seed");
}

const std::vector<SettingsField<StrokeSettings>>& strokeSettingsFields() {
  using S = StrokeSettings;
  static const std::vector<SettingsField<S>> fields = {
      {"width_factor", &S::widthFactor},
      {"length_factor", &S::lengthFactor},
      {"width_random_factor_relative", &S::widthRandomFactorRelative},
      {"length_random_factor_relative", &S::lengthRandomFactorRelative},
      {"angular_random_offset_deg", &S::angularRandomOffsetDeg},
      {"random_offset_factor", &S::randomOffsetFactor},
      {"stroke_step_length", &S::strokeStepLength},
      {"stroke_step_length_accuracy", &S::strokeStepLengthAccuracy},
      {"consecutive_failure_max", &S::consecutiveFailureMax},
      {"texture_start_max_random_offset", &S::textureStartMaxRandomOffset},
      {"texture_end_max_random_offset", &S::textureEndMaxRandomOffset},
      {"sort_type", &S::sortType},
      {"remove_hidden_strokes", &S::removeHiddenStrokes},
      {"remove_hidden_strokes_thr_contribution", &S::removeHiddenStrokesThrContribution},
      {"remove_hidden_strokes_thr_alpha", &S::removeHiddenStrokesThrAlpha},
      {"num_textures", &S::numTextures},
      {"texture_length_mipmap_level", &S::textureLengthMipmapLevel},
      {"fps", &S::fps},
      {"advection_substeps", &S::advectionSubsteps},
      {"occupancy_threshold", &S::occupancyThreshold},
      {"color_gradient", &S::colorGradient},
      {"seed", &S::seed},
  };
  return fields;
}

}  // namespace plume::strokes
