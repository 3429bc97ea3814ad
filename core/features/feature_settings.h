#pragma once
/// Settings of the per-frame feature engine (paper §5) and its quality presets.
///
/// Every member has its unit, range and default in the comment. The presets trade march step,
/// supersampling and ambient directions for speed; bench/bench_features.cpp measures each one's
/// error against `reference`.
#include <string_view>

namespace plume::features {

struct FeatureSettings {
  /// Output width in pixels, ≥ 1 (default 512). The camera keeps its field of view; its pixel
  /// grid is rescaled to this width.
  int width = 512;
  /// Output height in pixels; 0 (default) keeps the camera's aspect ratio, so a square camera
  /// gives 512 × 512.
  int height = 0;
  /// Step of the pixel-ray march in voxels of the density lattice, (0, 8] (default 0.5).
  double stepVoxels = 0.5;
  /// Step of the node marches (camera and light optical depth), in voxels, (0, 8] (default 0.5).
  double nodeStepVoxels = 0.5;
  /// Step of the ambient-visibility marches, in voxels, (0, 8] (default 1).
  double ambientStepVoxels = 1.0;
  /// Rays per pixel on a deterministic Halton (2,3) pattern centred on the pixel, 1..256
  /// (default 2; 1 = the pixel centre).
  int supersamples = 2;
  /// Directions of the ambient (world light) visibility, on a Fibonacci sphere, 1..1024
  /// (default 16).
  int ambientDirections = 16;
  /// Pixel rays stop once their transmittance falls below this, [0, 0.1] (default 1e-4); the
  /// remaining weight is given to the last sample so eq. (7) still sums to one.
  double terminationTransmittance = 1e-4;
  /// A pixel belongs to the mask when its opacity 1 − transmittance exceeds this, or a surface
  /// is hit, [0, 1) (default 0.01).
  double maskThreshold = 0.01;
  /// Use color_r/g/b grids as per-voxel albedo when the frame has them (default true).
  bool useColorGrids = true;
  /// Temperature (K) seen behind the medium where no surface is hit, eq. (13) (default 300).
  double backgroundTemperature = 300.0;
  /// Temperature (K) of surfaces, eq. (13) (default 300).
  double surfaceTemperature = 300.0;

  /// Throws InputError naming the first member out of range.
  void validate() const;
};

/// `draft`, `standard` or `reference`. Throws InputError for any other name.
FeatureSettings presetSettings(std::string_view name);

}  // namespace plume::features
