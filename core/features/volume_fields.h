#pragma once
/// Per-frame volume preparation and the optical-depth fields on the density lattice
/// (paper §4.1): extinction σ_t, albedo, emission, temperature, an empty-space macro grid, the
/// camera optical depth τ(Π(x), x) whose transmittance T = exp(−τ) gives the paper's
/// ψ = −T (§5.2.2), light optical depths for shadows, and ambient (world light) visibility.
///
/// Lattice: node (i,j,k) is the centre of voxel (i,j,k) of the density grid (DenseGrid's
/// convention); fields are trilinear between nodes and zero outside (the support reaches one
/// voxel past the outer nodes). Marches run in index space with the world distance as the ray
/// parameter, so steps are given in voxels and any affine voxel transform works.
/// Everything is accumulated as optical depth (sums of σΔt); transmittances are exp(−τ) of one
/// sum, never products. Vacuum is exact: σ = 0 gives τ = 0 and T = 1 bit for bit.
#include <cstdint>
#include <functional>
#include <vector>

#include <glm/glm.hpp>

#include "features/feature_settings.h"
#include "scene/scene.h"
#include "util/run_context.h"

namespace plume::features {

/// Marches stop once the optical depth reaches this (transmittance < 2e-22): stored optical
/// depths are exact below it and at least it above.
inline constexpr double kOpticalDepthCap = 50.0;
/// Edge of a macro cell of the empty-space grid, in voxels.
inline constexpr int kMacroBlock = 8;

/// A ray in the lattice's index space: p(t) = origin + t·dir, with t the world distance.
struct IndexRay {
  glm::dvec3 origin{0.0};
  glm::dvec3 dir{0.0};
};

/// The medium of one frame on its lattice, ready for marching.
struct PreparedVolume {
  glm::ivec3 dims{0};
  glm::dmat4 indexToWorld{1.0};
  glm::dmat4 worldToIndex{1.0};
  scene::Box3 worldBounds;  ///< world box of the support (one voxel past the outer node centres)

  std::vector<float> sigma;       ///< extinction per world unit at nodes, ≥ 0, finite
  /// Per node, from the colour grids (empty: `constantAlbedo` everywhere). Between nodes it is
  /// weighted by σ: albedo(p) = Σ w σ_n a_n / Σ w σ_n, Cycles' interp(c·ρ) / interp(ρ).
  std::vector<glm::vec3> albedo;
  glm::vec3 constantAlbedo{0.9f};
  std::vector<glm::vec3> emission;  ///< emission coefficient (radiance per unit length) at nodes; empty: none
  /// Cycles blackbody mode: blackbody temperature (K) at nodes, 0 at or below the threshold.
  /// Cycles interpolates this temperature and evaluates the emission at the sample point, so
  /// the march does too (interpolating C⁴ instead overestimates flame edges). Empty otherwise.
  std::vector<float> blackbodyTemperature;
  double blackbodyIntensity = 1.0;  ///< Principled Volume's blackbody intensity (emissionScale)
  std::vector<float> temperature;   ///< Kelvin at nodes; empty when the frame has no temperature
  bool hasTemperature = false;

  glm::ivec3 macroDims{0};
  std::vector<float> macroSigma;   ///< max σ over the nodes a macro cell's samples can touch
  std::vector<float> macroActive;  ///< max σ + |emission| (what the pixel march must visit)
  double maxSigma = 0.0;

  std::int64_t nodeCount() const { return std::int64_t(dims.x) * dims.y * dims.z; }
  std::size_t index(int i, int j, int k) const { return (std::size_t(k) * dims.y + j) * dims.x + i; }
  bool empty() const { return maxSigma <= 0.0 && emission.empty(); }
  glm::vec3 albedoAt(std::size_t n) const { return albedo.empty() ? constantAlbedo : albedo[n]; }
  glm::dvec3 nodeWorld(int i, int j, int k) const { return glm::dvec3(indexToWorld * glm::dvec4(i, j, k, 1.0)); }
  /// World ray → index ray (same parameter t).
  IndexRay toIndex(const glm::dvec3& worldOrigin, const glm::dvec3& worldDir) const;
  /// World step length of `voxels` voxels along an index ray.
  static double stepLength(const IndexRay& r, double voxels);
  /// Parameter interval [t0, t1] of the ray inside the support box (clamped to t ≥ tMin);
  /// false when it misses.
  bool clip(const IndexRay& r, double tMin, double tMax, double* t0, double* t1) const;
  /// Trilinear extinction at an index-space point (0 outside).
  float sampleSigma(const glm::dvec3& p) const;
  /// Optical depth ∫σ dt along the ray over [t0, t1] (midpoint rule, empty-space skipping),
  /// stopping at `cap`.
  double opticalDepth(const IndexRay& r, double t0, double t1, double step, double cap = kOpticalDepthCap) const;
};

/// Builds the prepared volume of one frame: σ = scene.extinctionScale × density (negative
/// densities count as 0), albedo from the medium or — when the medium reads them
/// (scene::Medium::albedoFromColorGrids), `settings.useColorGrids` and the frame has
/// color_r/g/b — the colour grids' stored values (see `albedo`), emission per the medium's model, temperature in Kelvin. A scene without a medium, or a frame without a
/// density grid, gives an empty volume. Throws InputError for non-finite voxels.
PreparedVolume prepareVolume(const scene::Scene& scene, const scene::VolumeFrame& frame,
                             const FeatureSettings& settings);

/// Per-node lighting quantities. Light depths and visibility are stored only where the march
/// can read them: at `active` nodes, those with σ > 0 in their 3×3×3 neighbourhood (every
/// corner of a trilinear sample with σ > 0), 0 elsewhere; the camera depth is stored at every
/// node. Active vacuum nodes next to the medium carry the light that reaches the limiting
/// surface, which keeps the dense limit right (§4.4).
struct NodeFields {
  std::vector<float> cameraDepth;              ///< τ(camera → node) at every node
  std::vector<std::vector<float>> lightDepth;  ///< per non-ambient light: τ(node → light)
  std::vector<float> ambientVisibility;        ///< mean exp(−τ) over the ambient directions (active nodes)
  std::vector<std::uint32_t> active;           ///< node indices within one voxel of σ > 0
  /// Cycles blackbody mode: the medium's own emission scattered once toward the camera, per
  /// active node, before the albedo (see scatteredEmission); empty otherwise.
  std::vector<glm::vec3> scatteredEmission;
};

/// Indices of the nodes with σ > 0 somewhere in their 3×3×3 neighbourhood, ascending.
std::vector<std::uint32_t> activeNodes(const PreparedVolume& vol);

/// Camera optical depth τ(c, x_n) at every node. raysPerVoxel ≤ 0: one march from the camera
/// position to each node (exact up to the midpoint rule). raysPerVoxel > 0: a perspective grid
/// of rays from the camera over the volume's screen footprint, raysPerVoxel rays per voxel at
/// the nearest corner's distance (every node has rays at least that dense around it), each
/// marched once recording τ along its length; a node takes the bilinear blend of its four
/// surrounding rays at its distance. Cost: rays × depth instead of nodes × depth (≈10× less at
/// 128³); bench_features measures the error. Falls back to the exact marches when the volume is
/// not entirely in front of the camera within ±75° of its centre direction.
std::vector<float> cameraOpticalDepth(const PreparedVolume& vol, const glm::dvec3& cameraPos, double stepVoxels,
                                      const RunContext& ctx, double raysPerVoxel = 0.0);
/// Optical depth from each active node toward a light: to the position of a point light, to
/// the support's exit along −direction for a directional light.
std::vector<float> lightOpticalDepth(const PreparedVolume& vol, const std::vector<std::uint32_t>& active,
                                     const scene::Light& light, double stepVoxels, const RunContext& ctx);
/// Whether something other than the medium (a surface) blocks the segment from a world point
/// along a unit direction for a distance; empty: nothing does.
using Occluder = std::function<bool(const glm::dvec3& origin, const glm::dvec3& dir, double distance)>;

/// Average transmittance to the outside over `directions` Fibonacci-sphere directions per
/// active node (visibility of a uniform world light); a direction `occluded` blocks counts 0.
std::vector<float> ambientVisibility(const PreparedVolume& vol, const std::vector<std::uint32_t>& active,
                                     int directions, double stepVoxels, const RunContext& ctx,
                                     const Occluder& occluded = {});
/// Cycles blackbody mode: in-scattered radiance of the medium's own emission at each active node,
///   S(x) = ∫_{S²} ρ(−ω·e) L(x, ω) dω,  L(x, ω) = ∫_0^∞ T(x, x + sω) ε(x + sω) ds,
/// with e the unit direction from x to the camera, ρ the medium's phase function and ε the
/// blackbody emission coefficient evaluated from the interpolated temperature (as the pixel
/// march does). Quadrature: `directions` Fibonacci directions of weight 4π/directions, marched
/// with steps of `stepVoxels` (piecewise-constant σ and ε per step) and clipped to the box of
/// the emitting nodes. The caller multiplies by the albedo. Zero at inactive nodes and
/// everywhere when the volume has no blackbody temperature.
///
/// Why: Cycles renders with volume bounces 0 still include this term. When the bounce limit
/// sets a path's continuation probability to 0 inside a volume, integrator_intersect_terminate
/// (intern/cycles/kernel/integrator/intersect_closest.h) marks it
/// PATH_RAY_TERMINATE_IN_NEXT_VOLUME instead of ending it (its comment says to restrict this to emissive
/// volumes), so the path scattered once by the medium still gathers emission along its next
/// volume segment: volume_integrate (intern/cycles/kernel/integrator/shade_volume.h) integrates
/// emission and absorption there, then returns VOLUME_PATH_MISSED before any direct light, so
/// the sun and world are not gathered a second time. On small_fire this term closes the gap to
/// Cycles with nothing fitted (the flame was 0.73× Cycles' without it; test_cycles_comparison).
std::vector<glm::vec3> scatteredEmission(const PreparedVolume& vol, const std::vector<std::uint32_t>& active,
                                         const scene::Medium& medium, const glm::dvec3& cameraPos, int directions,
                                         double stepVoxels, const RunContext& ctx);

/// `n` well-spread unit directions (Fibonacci sphere), the same for every call.
std::vector<glm::dvec3> fibonacciDirections(int n);

}  // namespace plume::features
