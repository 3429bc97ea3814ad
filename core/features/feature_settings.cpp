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
  requireRange(filterWidth, 0.0, 4.0, false, "filter_width");
  requireRange(adaptiveSamples, 0, 1024, false, "adaptive_samples");
  requireRange(silhouetteThresholds, 1, 512, false, "silhouetteThresholds");
  requireRange(silhouetteContext, 1.0, 4.0, false, "silhouette_context");
  requireRange(silhouetteContextPitch, 1, 8, false, "silhouette_context_pitch");
  requireRange(ambientDirections, 1, 1024, false, "ambient_directions");
  requireRange(surfaceLightDirections, 1, 1024, false, "surface_light_directions");
  requireRange(terminationTransmittance, 0.0, 0.1, false, "termination_transmittance");
  requireRange(maskThreshold, 0.0, 0.999999, false, "mask_threshold");
  requireRange(backgroundTemperature, 0.0, 1e6, false, "background_temperature");
  requireRange(surfaceTemperature, 0.0, 1e6, false, "surface_temperature");
  requireRange(curvatureFilterVoxels, 0.0, 32.0, false, "curvature_filter_voxels");
  requireRange(normalFilterVoxels, 0.0, 32.0, false, "normal_filter_voxels");
  requireRange(renderScale, 0.125, 1.0, false, "render_scale");
  requireRange(cameraRaysPerVoxel, 0.0, 8.0, false, "camera_rays_per_voxel");
}

FeatureSettings presetSettings(std::string_view name) {
  FeatureSettings s;
  if (name == "draft") {
    // Tuned with bench_features (docs/benchmarks.md, features section): on
    // builtin:rising-smoke (frame 30, 512², 2 threads) the fastest values found whose intensity,
    // transmittance, normal, temperature and velocity errors against `reference` stay near 1%
    // (2% allowed) at 64³ and 128³. Node step 2 (was 1) and 8 silhouette thresholds (was 16)
    // are the gains; ray termination at T < 0.01 changes no error by more than 1e-4; pixel step
    // 1.25 is 10% faster but raises small_fire's intensity error from 3.2% to 4.3%, node step 3
    // gives 1° normals and 3% curvature errors.
    s.stepVoxels = 1.0;
    s.nodeStepVoxels = 2.0;
    s.ambientStepVoxels = 2.0;
    s.supersamples = 1;
    s.ambientDirections = 8;
    s.surfaceLightDirections = 8;
    s.terminationTransmittance = 0.01;
    s.curvatureFilterVoxels = 3.2;
    s.silhouetteThresholds = 8;
    // Pixels and screen stages at half the output size: 1.1 % intensity error at 64³ and 1.9 %
    // at 128³ against reference (bench_features), a third of the CPU time of full size at 64³.
    s.renderScale = 0.5;
  } else if (name == "standard") {
    s.stepVoxels = 0.5;
    s.nodeStepVoxels = 0.5;
    s.ambientStepVoxels = 1.0;
    s.supersamples = 2;
    // Cycles' pixel filter, with 8 rays where an edge crosses it: shelf_plume's RMSE against
    // Cycles 0.083 / 0.067 → 0.046 / 0.047 (frames 12 / 24) for +10 % of the frame time over the
    // four shared scenes at 256² (16 rays: 0.033 / 0.042 for +25 %; docs/features.md).
    s.filterWidth = 1.5;
    s.adaptiveSamples = 8;
    s.ambientDirections = 16;
    s.curvatureFilterVoxels = 3.2;
  } else if (name == "reference") {
    s.stepVoxels = 0.125;
    s.nodeStepVoxels = 0.125;
    s.ambientStepVoxels = 0.25;
    s.supersamples = 16;
    s.filterWidth = 1.5;
    s.adaptiveSamples = 64;
    s.ambientDirections = 64;
    s.surfaceLightDirections = 128;
    s.terminationTransmittance = 1e-6;
    s.curvatureFilterVoxels = 3.2;
    s.silhouetteThresholds = 128;
    s.cameraRaysPerVoxel = 0.0;  // exact per-node marches
  } else {
    throw InputError(fmt::format("unknown feature quality '{}' (draft, standard, reference)", name),
                     {.key = "/features/quality"});
  }
  return s;
}

}  // namespace plume::features
