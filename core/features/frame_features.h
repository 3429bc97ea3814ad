#pragma once
/// The per-frame feature engine, first half (paper §5.1–5.2): the line-of-sight operator 𝓘 of
/// eq. (8) along pixel rays and the screen features built on it.
///
/// 𝓘(u; p_fp, φ) = ∫_0^{D(u)} T(u, ζ)σ(ζ) φ(ζ) dζ + T(u, D(u)) φ_surface, with T the running
/// transmittance of the pixel ray itself. Discretisation: midpoint steps of `stepVoxels`; in a
/// step of length Δ with extinction σ the free-path weight is T_start·(1 − exp(−σΔ)), exact
/// for piecewise-constant σ, so the weights and T(D) sum to 1 (eq. 7) and as σ → ∞ all weight
/// lands on the first non-vacuum step (p_fp → δ at the limiting surface, §4.4); steps whose
/// optical depth is large are halved (up to 40 times) so the onset is located to a small
/// fraction of a step. φ is interpolated at the sample and multiplied by the interpolated σ
/// (interpolate-then-multiply, spec §4.3's second flavour): the released code's
/// product-then-interpolate gives a self-shadowed limit (nodes inside a dense medium see no
/// light) instead of the lit surface; here the vacuum nodes next to the medium carry the light
/// of the limiting surface. A ray whose transmittance drops below `terminationTransmittance`
/// stops and hands its remaining weight to the last sample.
///
/// Channels (W×H floats, row 0 at the top):
///   intensity_r/g/b  single scattering (eqs. 9–10): Σ_l T_l ρ(μ) radiance_l α + ambient
///                    visibility × ambient radiance × α (a uniform radiance; the phase function
///                    integrates to 1), plus emission; surfaces add
///                    T(D)·(albedo/π · Σ_l E_l (N·L) · shadow + albedo · ambient). Background
///                    radiance is not included (composite background × transmittance).
///   intensity_l, intensity_astar, intensity_bstar  CIE L*a*b* of the linear intensity
///   intensity_l_tonemapped  tone-mapped lightness (learning stage's operator)
///   transmittance    mean over the pixel's rays of exp(−τ) to the exit or surface, a ray that
///                    hits a surface counting 0 (eq. 15 read as plain transmittance, spec §5.7)
///   mean_free_path   𝓘[1/(σ + σ_ε)] (eq. 16), σ_ε = 1/2000, in [0, 2000]
///   temperature      eq. (13) with the background or surface temperature behind (only when
///                    the frame has a temperature grid)
///   mask             1 where 1 − transmittance > maskThreshold or a surface is hit, else 0
///   silhouette_distance  eq. (17): expected signed distance to the transmittance level sets
///                    over thresholds η ~ N(0.9, 0.2²) on [0,1], fraction of the image width,
///                    positive inside. Computed on a context image silhouetteContext × the
///                    frame's image-plane extent (default 2, the released code's 2× field of
///                    view) at the frame's pixel density and cropped, so medium just outside
///                    the frame is seen; the margin is transmittance only, marched at
///                    silhouetteContextPitch pixels and interpolated. Beyond the context (or
///                    everywhere outside the frame with silhouetteContext = 1) is vacuum.
///   intensity_l_gradient  |∇| of the tone-mapped lightness (cubic B-spline, per pixel)
///   object_id        objectId of the surface hit by the pixel's first ray when the
///                    transmittance to it exceeds 0.5; 0 otherwise (medium or nothing)
///   apparent_normal_x/y/z  𝓘[∇T/|∇T|] (eq. 12, spec §5.4) of the camera transmittance T at the
///                    nodes, prefiltered with normalFilterVoxels (the released code does not
///                    filter; see that setting), cubic B-spline gradient at each sample, in the
///                    view frame (x right,
///                    y up, z toward the camera: facing surfaces have n_z > 0); the surface term
///                    is the mesh's geometric normal. Not renormalised: |n| ≤ opacity.
///   gaussian_curvature, mean_curvature  𝓘[κ_G], 𝓘[κ_m] (eq. 11, spec §5.3) from Goldman's
///                    formulae on ψ = −T̃, T̃ = T prefiltered with curvatureFilterVoxels; world
///                    units (1/length², 1/length); a dense sphere of radius R gives 1/R², 1/R.
///                    The surface term is the mesh's discrete curvature (Meyer et al. 2003,
///                    scene::MeshCurvature: cotangent Laplace–Beltrami and angle deficit over
///                    the mixed Voronoi area, per triangle corner, barycentric at the hit), the
///                    mean signed like the volume's: convex toward the camera is positive, so
///                    a sphere mesh of radius R gives 1/R² and 1/R; flat faces give 0 up to
///                    their creases (a box's edges are not smeared onto its faces).
///   apparent_relative_velocity_u/v/norm  𝓘[v̂] (eq. 14, spec §5.6) in fit-axis image
///                    dimensions per second, u right, v up, camera motion included (the last
///                    frame of a shot differences frames n−1 → n); surfaces move with their
///                    meshes. Only when the frame has velocity, or surfaces are seen while they
///                    or the camera move. The norm is |(u, v)| of the integrated values.
///
/// All of them share one march: the built-in channels and the LineIntegrands of
/// apparent_geometry.h are accumulated with the same free-path weights in one pass.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "features/feature_request.h"
#include "features/feature_settings.h"
#include "features/volume_fields.h"
#include "scene/scene.h"
#include "util/run_context.h"

namespace plume::features {

/// Wall seconds per stage of computeFrameFeatures (frame_stages.h); 0 for work the plan skipped.
struct StageTimings {
  double load = 0.0;          ///< volume frame load (source I/O or simulation cache)
  double prepare = 0.0;       ///< σ, albedo, emission, macro grid
  double cameraDepth = 0.0;   ///< camera optical depth at nodes
  double shadows = 0.0;       ///< light optical depths at active nodes
  double ambient = 0.0;       ///< ambient visibility at active nodes
  double sources = 0.0;       ///< node radiance and products for the march
  double surfaces = 0.0;      ///< mesh loading, BVH build and mesh curvature
  double geometry = 0.0;      ///< T and prefiltered T̃ spline fields (normals, curvatures)
  double velocity = 0.0;      ///< node screen velocities and surface motion (eq. 14)
  double march = 0.0;         ///< pixel rays (𝓘) and per-pixel channels
  double screen = 0.0;        ///< distance from silhouettes and intensity gradient (image space)
  double contextMarch = 0.0;  ///< silhouette context margin's transmittance march (part of screen)
  double total = 0.0;
};

struct FrameFeatures {
  int frame = 0;
  int width = 0;
  int height = 0;
  std::map<std::string, std::vector<float>> channels;  ///< width·height values each, row-major
  StageTimings timings;
  FeaturePlan plan;  ///< what was computed and what was skipped, and why
  std::size_t adaptivePixels = 0;  ///< pixels traced again with FeatureSettings::adaptiveSamples
  /// The frame's prepared volume and node fields (camera depth for ψ = −T), for later stages.
  std::shared_ptr<const PreparedVolume> volume;
  std::shared_ptr<const NodeFields> nodes;

  bool has(const std::string& name) const { return channels.count(name) != 0; }
  /// Channel by name; throws InternalError when absent.
  const std::vector<float>& channel(const std::string& name) const;
  float at(const std::string& name, int x, int y) const { return channel(name)[std::size_t(y) * width + x]; }
};

/// Computes the features of one frame: loads the volume, prepares it, computes node fields and
/// marches the pixel rays of the frame's camera rescaled to the settings' resolution — only the
/// passes `request` needs (feature_request.h), whose channels are bit-identical to those of a
/// full computation. Throws InputError for bad input or settings, Cancelled when ctx is cancelled.
FrameFeatures computeFrameFeatures(const scene::Scene& scene, int frame, const FeatureSettings& settings,
                                   const RunContext& ctx, const FeatureRequest& request = FeatureRequest::all());

/// Same, from an already loaded volume frame (tests and callers that cache frames).
FrameFeatures computeFrameFeatures(const scene::Scene& scene, const scene::VolumeFrame& volume, int frame,
                                   const FeatureSettings& settings, const RunContext& ctx,
                                   const FeatureRequest& request = FeatureRequest::all());

/// The camera of a frame with its pixel grid rescaled to the settings' resolution.
scene::Camera featureCamera(const scene::Scene& scene, int frame, const FeatureSettings& settings);

}  // namespace plume::features
