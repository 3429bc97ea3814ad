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
  /// Pixel filter, [0, 4] pixels: 0 a box over the pixel; above, Cycles' Blackman–Harris filter
  /// of that width (Cycles' default 1.5; as in Cycles the window spans twice the width), the rays
  /// spread over it by importance, each equally weighted (default 0; presets 1.5).
  double filterWidth = 0.0;
  /// Rays per pixel where the filter's footprint holds an edge (the transmittance or the surface
  /// hit or the intensity changes to a neighbour), traced in a second pass, 0..1024; at most
  /// `supersamples`: off (default 0; standard 8, reference 64).
  int adaptiveSamples = 0;
  /// Directions of the ambient (world light) visibility, on a Fibonacci sphere, 1..1024
  /// (default 16).
  int ambientDirections = 16;
  /// Directions of the light a surface gathers from its hemisphere (the world light through the
  /// medium, the medium's scattered light, other surfaces; features/surface_light.h),
  /// cosine-weighted, 1..1024 (default 16; draft 8, reference 128).
  int surfaceLightDirections = 16;
  /// Pixel rays stop once their transmittance falls below this, [0, 0.1] (default 1e-4); the
  /// remaining weight is given to the last sample so eq. (7) still sums to one.
  double terminationTransmittance = 1e-4;
  /// A pixel belongs to the mask when its opacity 1 − transmittance exceeds this, or a surface
  /// is hit, [0, 1) (default 0.01).
  double maskThreshold = 0.01;
  /// Use the color_r/g/b grids as the albedo where the scene's material reads them
  /// (scene::Medium::albedoFromColorGrids; default true). False: never.
  bool useColorGrids = true;
  /// Temperature (K) seen behind the medium where no surface is hit, eq. (13) (default 300).
  double backgroundTemperature = 300.0;
  /// Temperature (K) of surfaces, eq. (13) (default 300).
  double surfaceTemperature = 300.0;
  /// σ of the Gaussian prefilter of the camera transmittance T before the curvatures are taken
  /// (spec §2.6, §5.3), in voxels of the density lattice, [0, 32] (default 3.2: the released
  /// code's 0.025 × lattice extent on its 128-node RisingSmoke axis; 0 = no filter). It shapes
  /// the feature rather than its accuracy, so every preset keeps it.
  double curvatureFilterVoxels = 3.2;
  /// σ of the Gaussian prefilter of T before the apparent normals are taken, in voxels,
  /// [0, 32] (default 3.2, sharing T̃ with the curvatures; 0 = the released code's unfiltered T,
  /// spec §5.4). In the dense limit T is a binary mask of the voxelised medium and the spline
  /// gradient of an unfiltered mask follows its voxel staircase (about 7° mean error on a dense
  /// 128³ ball); the prefilter restores the paper's convergence to the surface normal (§4.4).
  double normalFilterVoxels = 3.2;

  /// Thresholds of the distance-from-silhouettes expectation (eq. 17): Gauss–Legendre nodes
  /// over the threshold distribution, 1..512 (default 32; bench_silhouette measures the error).
  int silhouetteThresholds = 32;
  /// Size of the transmittance image the distance from silhouettes is computed on, as a
  /// multiple of the frame's image-plane extent (tangent of the half field of view) in each
  /// direction, [1, 4] (default 2: the released code's 2× context, spec §4.4/§5.9, so medium
  /// just outside the frame is not taken for vacuum; 1 = off, outside the frame is vacuum). The
  /// context keeps the frame's angular pixel density: a W × H frame gets a margin of
  /// round((c − 1)·W/2) × round((c − 1)·H/2) pixels on each side, marched for transmittance
  /// only, and the result is cropped to the frame.
  double silhouetteContext = 2.0;
  /// Pixel pitch of the context margin's transmittance march, in output pixels, 1..8 (default
  /// 2): the margin is marched on a grid this much coarser (the frame's supersampling kept per
  /// grid point) and interpolated bilinearly; the frame itself always uses its own
  /// transmittance channel. On builtin:rising-smoke at 512² (frame 60, 20° camera so the frame
  /// cuts the medium) pitch 2 is within 0.02 px of pitch 1 at a fifth of its margin march time
  /// (0.12 s vs 0.58 s); pitch 4 within 0.06 px.
  int silhouetteContextPitch = 2;

  /// Camera optical depth at the nodes from a perspective grid of this many rays per voxel,
  /// [0, 8] (default 2); 0 = one exact march per node (features/volume_fields.h).
  double cameraRaysPerVoxel = 2.0;
  /// Pixel rays and the screen stages run at this fraction of the output size, [0.125, 1]
  /// (default 1); the channels are then resized bilinearly to the output size (the mask is
  /// re-thresholded at ½, object ids taken from the nearest pixel, per-pixel gradients rescaled).
  /// The cheapest way to trade accuracy for speed on small media; the benchmark measures it.
  double renderScale = 1.0;

  /// Throws InputError naming the first member out of range.
  void validate() const;
};

/// `draft`, `standard` or `reference`. Throws InputError for any other name.
FeatureSettings presetSettings(std::string_view name);

}  // namespace plume::features
