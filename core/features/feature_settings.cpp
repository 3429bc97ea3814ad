#include "features/feature_settings.h"

#include <string>

#include <fmt/format.h>

#include "util/error.h"

namespace plume::features {

namespace {

void requireRange(double v, double lo, double hi, bool loOpen, const char* name) {
  bool ok = (loOpen ? v > lo : v >= lo) && v <= hi;
  if (!ok)
    throw InputError(fmt::format("feature setting {} = {} is outside {}{}, {}]", name, v, loOpen ? "(" : "[", lo, hi),
                     {.key = std::string("/features/") + name});
}

}  // namespace

void FeatureSettings::validate() const {
  requireRange(width, 1, 16384, false, "width");
  requireRange(height, 0, 16384, false, "height");
  requireRange(stepVoxels, 0.0, 8.0, true, "step_voxels");
  requireRange(nodeStepVoxels, 0.0, 8.0, true, "node_step_voxels");
  requireRange(ambientStepVoxels, 0.0, 8.0, true, "ambient_step_voxels");
  requireRange(supersamples, 1, 256, false, "supersamples");
  requireRange(silhouetteThresholds, 1, 512, false, "silhouetteThresholds");
  requireRange(silhouetteContext, 1.0, 4.0, false, "silhouette_context");
  requireRange(silhouetteContextPitch, 1, 8, false, "silhouette_context_pitch");
  requireRange(ambientDirections, 1, 1024, false, "ambient_directions");
  requireRange(terminationTransmittance, 0.0, 0.1, false, "termination_transmittance");
  requireRange(maskThreshold, 0.0, 0.999999, false, "mask_threshold");
  requireRange(backgroundTemperature, 0.0, 1e6, false, "background_temperature");
  requireRange(surfaceTemperature, 0.0, 1e6, false, "surface_temperature");
  requireRange(curvatureFilterVoxels, 0.0, 32.0, false, "curvature_filter_voxels");
  requireRange(normalFilterVoxels, 0.0, 32.0, false, "normal_filter_voxels");
}

FeatureSettings presetSettings(std::string_view name) {
  FeatureSettings s;
  if (name == "draft") {
    // Tuned with bench_features on builtin:rising-smoke (frame 30, 512², 2 threads; see
    // docs/benchmarks.md): the fastest values found whose intensity, transmittance, normal,
    // temperature and velocity errors against `reference` stay below 1.3% (2% allowed) at 64³
    // and 128³. Pixel step 1.5 or node step 3 exceed it; ray termination at T < 0.01 costs
    // < 0.1% and saves march time in dense smoke; 8 silhouette thresholds halve the distance
    // transforms at 0.6% silhouette error.
    s.stepVoxels = 1.25;
    s.nodeStepVoxels = 2.0;
    s.ambientStepVoxels = 2.0;
    s.supersamples = 1;
    s.ambientDirections = 8;
    s.terminationTransmittance = 0.01;
    s.curvatureFilterVoxels = 3.2;
    s.silhouetteThresholds = 8;
  } else if (name == "standard") {
    s.stepVoxels = 0.5;
    s.nodeStepVoxels = 0.5;
    s.ambientStepVoxels = 1.0;
    s.supersamples = 2;
    s.ambientDirections = 16;
    s.curvatureFilterVoxels = 3.2;
  } else if (name == "reference") {
    s.stepVoxels = 0.125;
    s.nodeStepVoxels = 0.125;
    s.ambientStepVoxels = 0.25;
    s.supersamples = 16;
    s.ambientDirections = 64;
    s.terminationTransmittance = 1e-6;
    s.curvatureFilterVoxels = 3.2;
    s.silhouetteThresholds = 128;
  } else {
    throw InputError(fmt::format("unknown feature quality '{}' (draft, standard, reference)", name),
                     {.key = "/features/quality"});
  }
  return s;
}

}  // namespace plume::features
