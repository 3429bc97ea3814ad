#include "strokes/stroke_settings.h"

#include <string>

#include <fmt/format.h>

namespace plume::strokes {

void StrokeSettings::validate() const { validateRanges(*this, strokeSettingsFields(), "stroke setting", "/strokes/"); }

const std::vector<SettingsField<StrokeSettings>>& strokeSettingsFields() {
  using S = StrokeSettings;
  static const std::vector<SettingsField<S>> fields = {
      {"width_factor", &S::widthFactor, rangeOpenClosed(0.0, 1e3)},
      {"length_factor", &S::lengthFactor, rangeOpenClosed(0.0, 1e3)},
      {"width_random_factor_relative", &S::widthRandomFactorRelative, rangeClosedOpen(0.0, 1.0)},
      {"length_random_factor_relative", &S::lengthRandomFactorRelative, rangeClosedOpen(0.0, 1.0)},
      {"angular_random_offset_deg", &S::angularRandomOffsetDeg, rangeClosed(0.0, 180.0)},
      {"random_offset_factor", &S::randomOffsetFactor, rangeClosed(0.0, 1e3)},
      {"stroke_step_length", &S::strokeStepLength, rangeOpenClosed(0.0, 0.5)},
      {"stroke_step_length_accuracy", &S::strokeStepLengthAccuracy, rangeOpenClosed(0.0, 0.5)},
      {"consecutive_failure_max", &S::consecutiveFailureMax, rangeClosed(1, 1e9)},
      {"texture_start_max_random_offset", &S::textureStartMaxRandomOffset, rangeClosedOpen(0.0, 0.5)},
      {"texture_end_max_random_offset", &S::textureEndMaxRandomOffset, rangeClosedOpen(0.0, 0.5)},
      {"sort_type", &S::sortType, rangeClosed(0, 3)},
      {"remove_hidden_strokes", &S::removeHiddenStrokes},
      {"remove_hidden_strokes_thr_contribution", &S::removeHiddenStrokesThrContribution, rangeClosedOpen(0.0, 1.0)},
      {"remove_hidden_strokes_thr_alpha", &S::removeHiddenStrokesThrAlpha, rangeClosed(0.0, 1.0)},
      {"num_textures", &S::numTextures, rangeClosed(1, 64)},
      {"texture_length_mipmap_level", &S::textureLengthMipmapLevel, rangeClosed(1, 8)},
      {"fps", &S::fps, rangeOpenClosed(0.0, 1e4)},
      {"advection_substeps", &S::advectionSubsteps, rangeClosed(1, 1000)},
      {"occupancy_threshold", &S::occupancyThreshold, rangeOpenClosed(0.0, 1.0)},
      {"footprint_across", &S::footprintAcross, rangeOpenClosed(0.0, 1.0)},
      {"footprint_along", &S::footprintAlong, rangeOpenClosed(0.0, 1.0)},
      {"occupancy_across", &S::occupancyAcross, rangeOpenClosed(0.0, 1.0)},
      {"occupancy_along", &S::occupancyAlong, rangeOpenClosed(0.0, 1.0)},
      {"color_gradient", &S::colorGradient},
      {"seed", &S::seed, rangeClosed(0, 2147483647.0)},
  };
  return fields;
}

}  // namespace plume::strokes
