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
      {"ambient_directions", &S::ambientDirections},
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

template <typename S>
bool setFromText(S& s, const std::vector<SettingsField<S>>& fields, std::string_view key, const std::string& text) {
  for (const auto& f : fields) {
    if (key != f.key) continue;
    auto bad = [&](const char* what) {
      throw InputError(fmt::format("setting {} = '{}' is not {}", key, text, what), {.key = std::string(key)});
    };
    std::visit(
        [&](auto m) {
          using T = std::remove_reference_t<decltype(s.*m)>;
          if constexpr (std::is_same_v<T, bool>) {
            if (text == "true" || text == "1" || text == "on")
              s.*m = true;
            else if (text == "false" || text == "0" || text == "off")
              s.*m = false;
            else
              bad("a boolean (true/false)");
          } else if constexpr (std::is_same_v<T, int>) {
            int v = 0;
            auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
            if (ec != std::errc() || end != text.data() + text.size()) bad("an integer");
            s.*m = v;
          } else {
            std::size_t used = 0;
            double v = 0.0;
            try {
              v = std::stod(text, &used);
            } catch (const std::exception&) {
              bad("a number");
            }
            if (used != text.size() || !std::isfinite(v)) bad("a finite number");
            s.*m = v;
          }
        },
        f.member);
    return true;
  }
  return false;
}

template bool setFromText(FeatureSettings&, const std::vector<SettingsField<FeatureSettings>>&, std::string_view,
                          const std::string&);
template bool setFromText(BasisSmoothingSettings&, const std::vector<SettingsField<BasisSmoothingSettings>>&,
                          std::string_view, const std::string&);
template bool setFromText(StandardizationSettings&, const std::vector<SettingsField<StandardizationSettings>>&,
                          std::string_view, const std::string&);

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
