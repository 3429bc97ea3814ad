#pragma once
/// Geometric and motion features of the line-of-sight operator 𝓘 (paper §5.2.2, §5.2.3,
/// §5.2.5): the integrands φ of apparent normals (eq. 12), apparent Gaussian and mean
/// curvature (eq. 11) and apparent relative velocity (eq. 14), evaluated at the samples of the
/// one pixel march of frame_features.cpp and weighted there with the same free-path weights as
/// every other channel.
///
/// Fields: the camera transmittance T = exp(−τ_camera) at the lattice nodes (volume_fields.h),
/// and T̃ = G_σ * T, T Gaussian-prefiltered with σ = FeatureSettings::curvatureFilterVoxels
/// (spec §2.6: separable, radius ⌊4σ + 0.5⌋, half-sample-symmetric boundary). Both are read
/// with the uniform cubic B-spline (spec §3.3, node values as coefficients) on a copy padded by
/// `kSplinePad` edge-replicated nodes, so the spline sees no artificial jump at the lattice
/// border (the released code pads with zeros). Index-space derivatives are converted to world
/// units with the lattice's affine map: ∇_w = A ∇_i, H_w = A H_i Aᵀ, A = (∂index/∂world)ᵀ.
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "features/volume_fields.h"
#include "scene/camera.h"
#include "scene/grid.h"
#include "util/run_context.h"

namespace plume::features {

/// Most components that the integrands of one march may have together.
inline constexpr int kMaxLineComponents = 16;
/// Edge-replicated nodes around the lattice in the spline copies of T and T̃.
inline constexpr int kSplinePad = 3;
/// |∇T| (world units) below which the normal and the curvatures are 0 (spec §5.3–5.4).
inline constexpr double kGradientGuard = 1e-5;

/// The first surface hit of a pixel ray, for the surface term T(u, D)·φ_surface of eq. (8).
struct SurfacePoint {
  glm::dvec3 position{0.0};
  glm::dvec3 normal{0.0};       ///< unit geometric normal facing the ray origin (world)
  glm::uvec3 vertices{0u};      ///< the hit triangle's vertex indices in the merged mesh
  glm::dvec2 barycentric{0.0};  ///< weights of vertices 1 and 2
  /// Mesh curvature at the hit (scene::MeshCurvature interpolated barycentrically): Gaussian
  /// (1/length²), and mean (1/length) signed for the viewer like the volume path: positive
  /// where the surface is convex toward the ray origin (a sphere seen from outside: +1/R).
  double gaussianCurvature = 0.0;
  double meanCurvature = 0.0;
};

/// One quantity φ that 𝓘 integrates beside the march's built-in channels.
class LineIntegrand {
 public:
  virtual ~LineIntegrand() = default;
  virtual int components() const = 0;
  /// φ at an index-space point of the lattice; the march calls it only where σ > 0.
  virtual void sample(const glm::dvec3& p, double* out) const = 0;
  /// φ_surface at a surface hit.
  virtual void surface(const SurfacePoint& hit, double* out) const = 0;
};

/// The integrands of one march, their components laid out one after the other.
class LineIntegrands {
 public:
  /// Appends an integrand; returns the offset of its first component. Throws InternalError
  /// beyond kMaxLineComponents components in all.
  int add(std::unique_ptr<LineIntegrand> integrand);
  int components() const { return components_; }
  bool empty() const { return components_ == 0; }
  void sample(const glm::dvec3& p, double* out) const;
  void surface(const SurfacePoint& hit, double* out) const;

 private:
  std::vector<std::unique_ptr<LineIntegrand>> items_;
  std::vector<int> offsets_;
  int components_ = 0;
};

using LineValues = std::array<double, kMaxLineComponents>;

/// Camera transmittance T = exp(−τ) at every node of the lattice.
std::vector<float> nodeTransmittance(const NodeFields& nodes);

/// Separable Gaussian filter of a node field with `sigmaVoxels` (spec §2.6); σ ≤ 0 copies.
std::vector<float> gaussianFilter(const std::vector<float>& field, const glm::ivec3& dims, double sigmaVoxels,
                                  const RunContext& ctx);

/// A node field as a DenseGrid padded by kSplinePad edge-replicated nodes: lattice index p
/// reads the grid at p + kSplinePad.
scene::DenseGrid splineGrid(const std::vector<float>& field, const glm::ivec3& dims);

/// The camera's view frame: x right, y up, z toward the camera (backward), orthonormal.
struct ViewFrame {
  glm::dvec3 right{1.0, 0.0, 0.0}, up{0.0, 1.0, 0.0}, back{0.0, 0.0, 1.0};
  explicit ViewFrame(const scene::Camera& cam);
  glm::dvec3 toView(const glm::dvec3& w) const { return {glm::dot(w, right), glm::dot(w, up), glm::dot(w, back)}; }
};

/// Eq. (12) integrand: n̂ = ∇T/|∇T| (0 where |∇T| < kGradientGuard) in the view frame; the
/// surface term is the mesh's geometric normal in the view frame. Facing surfaces have n_z > 0.
/// 3 components (x, y, z). `transmittance` is a splineGrid of T, prefiltered with
/// FeatureSettings::normalFilterVoxels; null when there is no medium.
std::unique_ptr<LineIntegrand> makeNormalIntegrand(std::shared_ptr<const scene::DenseGrid> transmittance,
                                                   const glm::dmat4& worldToIndex, const ViewFrame& view);

/// Eq. (11) integrands (spec §5.3), Goldman's formulae on ψ = −T̃ with g = ∇T̃, H = ∇²T̃ (world):
/// κ_G = gᵀ adj(H) g / |g|⁴ and κ_m = −(gᵀHg − |g|² tr H) / (2|g|³), 0 where |g| ≤ kGradientGuard.
/// Both are invariant to the scale of T̃ and give a dense sphere of radius R κ_m = 1/R and
/// κ_G = 1/R² (positive: T grows outward toward the camera). 2 components (Gaussian, mean).
/// The surface term is the mesh estimate carried by SurfacePoint (same sign convention), so a
/// dense ball and a sphere mesh of the same radius agree (§4.4).
std::unique_ptr<LineIntegrand> makeCurvatureIntegrand(std::shared_ptr<const scene::DenseGrid> filtered,
                                                      const glm::dmat4& worldToIndex);

/// Normals then curvatures (5 components: x, y, z, Gaussian, mean) from one spline evaluation,
/// for a T̃ shared by both (normalFilterVoxels = curvatureFilterVoxels); the same values as
/// makeNormalIntegrand and makeCurvatureIntegrand on that grid.
std::unique_ptr<LineIntegrand> makeGeometryIntegrand(std::shared_ptr<const scene::DenseGrid> filtered,
                                                     const glm::dmat4& worldToIndex, const ViewFrame& view);

/// The two cameras and the time step of eq. (14)'s difference quotient
/// v̂ = (Π_b(x + Δt·v) − Π_a(x)) / Δt, in fit-axis image dimensions per second (uv units of
/// spec §1.3: pixel differences over max(W, H)), u rightward, v upward.
struct MotionCameras {
  scene::Camera a, b;
  double dt = 1.0 / 24.0;
  /// Projected uv velocity of a point at `x` (seen by `a`) that is at `moved` one step later
  /// (seen by `b`); 0 when either projection is less than 0.05 in front of its camera.
  glm::dvec2 velocity(const glm::dvec3& x, const glm::dvec3& moved) const;
};

/// Eq. (14) node values at the active nodes (0 elsewhere): v̂ of the node moved by its velocity
/// (sampled trilinearly from `velocity` at the node; none: a static medium, camera motion
/// only). For the last frame of a shot the caller passes a = previous, b = current camera and
/// the node is at its current position.
std::vector<glm::vec2> nodeScreenVelocity(const PreparedVolume& vol, const NodeFields& nodes,
                                          const scene::VectorGrid* velocity, const MotionCameras& cams, bool lastFrame,
                                          const RunContext& ctx);

/// Eq. (14) integrand: the node velocities interpolated trilinearly; the surface term moves the
/// hit point with its triangle from `surfaceA` to `surfaceB` (merged vertex positions at the
/// frames of cameras a and b, same vertex order; empty or of a different size: static
/// surfaces). `lastFrame`: the hit point is on surfaceB. 2 components (u, v).
std::unique_ptr<LineIntegrand> makeVelocityIntegrand(std::vector<glm::vec2> nodeVelocity, glm::ivec3 dims,
                                                     MotionCameras cams, std::vector<glm::dvec3> surfaceA,
                                                     std::vector<glm::dvec3> surfaceB, bool lastFrame);

}  // namespace plume::features
