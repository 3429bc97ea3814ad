#include "features/settings_table.h"

#include <charconv>
#include <cmath>

#include "util/error.h"

namespace plume::features {

const std::vector<SettingsField<FeatureSettings>>& featureSettingsFields() {
  using S = FeatureSettings;
  static const std::vector<SettingsField<S>> fields = {
      {"width", &S::width},
      {"height", &S::height},
      {"step_voxels", &S::stepVoxels},
      {"node_step_voxels", &S::nodeStepVoxels},
      {"ambient_step_voxels", &S::ambientStepVoxels},
      {"supersamples", &S::supersamples},
      {"filter_width", &S::filterWidth},
      {"adaptive_samples", &S::adaptiveSamples},
      {"ambient_directions", &S::ambientDirections},
      {"surface_light_directions", &S::surfaceLightDirections},
      {"termination_transmittance", &S::terminationTransmittance},
      {"mask_threshold", &S::maskThreshold},
      {"use_color_grids", &S::useColorGrids},
      {"background_temperature", &S::backgroundTemperature},
      {"surface_temperature", &S::surfaceTemperature},
      {"curvature_filter_voxels", &S::curvatureFilterVoxels},
      {"normal_filter_voxels", &S::normalFilterVoxels},
      {"silhouette_thresholds", &S::silhouetteThresholds},
      {"silhouette_context", &S::silhouetteContext},
      {"silhouette_context_pitch", &S::silhouetteContextPitch},
      {"render_scale", &S::renderScale},
      {"camera_rays_per_voxel", &S::cameraRaysPerVoxel},
  };
  return fields;
}

const std::vector<SettingsField<BasisSmoothingSettings>>& smoothingSettingsFields() {
  using S = BasisSmoothingSettings;
  static const std::vector<SettingsField<S>> fields = {
      {"lambda_spatial", &S::lambdaSpatial},
      {"lambda_temporal", &S::lambdaTemporal},
      {"window_radius", &S::windowRadius},
      {"window_tolerance", &S::windowTolerance},
  };
  return fields;
}

const std::vector<SettingsField<StandardizationSettings>>& standardizationSettingsFields() {
  using S = StandardizationSettings;
  static const std::vector<SettingsField<S>> fields = {
      {"tone_infinity", &S::toneInfinity},
      {"tone_one", &S::toneOne},
      {"percentile_q", &S::q},
      {"mask_transmittance", &S::maskTransmittance},
      {"gradient_sigmas", &S::gradientSigmas},
  };
  return fields;
}

void applySetting(FeatureSettings& features, BasisSmoothingSettings& smoothing,
                  StandardizationSettings& standardization, const std::string& assignment) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(fmt::format("setting '{}' is not KEY=VALUE", assignment), {.key = assignment});
  const std::string key = assignment.substr(0, eq), value = assignment.substr(eq + 1);
  if (setFromText(features, featureSettingsFields(), key, value)) return;
  if (setFromText(smoothing, smoothingSettingsFields(), key, value)) return;
  if (setFromText(standardization, standardizationSettingsFields(), key, value)) return;
  std::string known;
  for (const auto& f : featureSettingsFields()) known += std::string(known.empty() ? "" : ", ") + f.key;
  for (const auto& f : smoothingSettingsFields()) known += std::string(", ") + f.key;
  for (const auto& f : standardizationSettingsFields()) known += std::string(", ") + f.key;
  throw InputError(fmt::format("unknown feature setting '{}' (known: {})", key, known), {.key = key});
}

}  // namespace plume::features
