#pragma once
/// The light a diffuse surface receives from its hemisphere, as Cycles renders it with diffuse
/// bounces: the world light seen through the medium (the medium shadows the sky), the medium's
/// own light — its single-scattered sun, point and world light and its emission — arriving at
/// the surface, and the light of other surfaces in view (their direct and world light, one
/// bounce). The sun's and point lights' direct light on the surface is shadeSurface's part.
///
/// Quadrature: `directions` cosine-weighted directions about the shading normal on a Vogel
/// spiral (the same pattern at every point, so a flat surface is shaded without noise). Each
/// direction is marched through the medium in steps of `stepVoxels` until it leaves the support,
/// hits a surface or its transmittance falls below 1e-4; the mean of the radiance brought back is
/// E/π, so the surface reflects albedo × that mean.
///
/// What the medium sends toward the surface at a sample is the albedo (σ-weighted between
/// nodes, as the camera march) × Σ_l ρ(p_l · (−ω)) E_l T_l + the world light's visibility × its
/// radiance + the scattered emission; ρ is the medium's phase function for the light's
/// propagation p_l (for a point light, taken from the light to the surface point).
#include <cstdint>
#include <functional>
#include <vector>

#include <glm/glm.hpp>

#include "features/volume_fields.h"
#include "scene/mesh.h"
#include "scene/scene.h"

namespace plume::features {

/// Light reaching the medium's nodes, as the surface gather reads it.
struct MediumLight {
  /// Per directed light: its propagation (directional) or position (point), and per node the
  /// light reaching it after the medium's and the surfaces' shadows, × the node's albedo
  /// (0 at inactive nodes).
  struct Directed {
    bool point = false;
    glm::dvec3 propagation{0.0, 0.0, -1.0};
    glm::dvec3 position{0.0};
    std::vector<glm::vec3> reaching;
  };
  std::vector<Directed> directed;
  /// Per node: albedo × (world-light visibility × its radiance + scattered emission), scattered
  /// evenly in all directions (empty: none).
  std::vector<glm::vec3> isotropic;
};

/// What a gather ray that meets a surface brings back: that surface's radiance toward the
/// ray's origin (direct and world light, no further bounce).
using SurfaceRadiance = std::function<glm::dvec3(const scene::RayHit& hit, const scene::Ray& ray)>;

class SurfaceGather {
 public:
  /// `vol` may be empty (surfaces only); `bvh` the scene's surfaces; `ambient` the world light's
  /// radiance. The referenced objects must outlive the gather.
  SurfaceGather(const PreparedVolume& vol, const MediumLight& light, const scene::Medium& medium,
                const scene::Bvh& bvh, double rayOffset, glm::dvec3 ambient, int directions, double stepVoxels,
                SurfaceRadiance bounce);

  /// Mean radiance over the cosine-weighted hemisphere about `normal` at surface point x
  /// (`geometric` the face normal on the side of `normal`, to offset the rays).
  glm::dvec3 incoming(const glm::dvec3& x, const glm::dvec3& normal, const glm::dvec3& geometric) const;

 private:
  glm::dvec3 marchMedium(const glm::dvec3& origin, const glm::dvec3& dir, double tEnd, const glm::dvec3& x,
                         double* transmittance) const;

  const PreparedVolume& vol_;
  const MediumLight& light_;
  const scene::Medium& medium_;
  const scene::Bvh& bvh_;
  double offset_;
  glm::dvec3 ambient_;
  double stepVoxels_;
  SurfaceRadiance bounce_;
  std::vector<glm::dvec3> local_;  ///< cosine-weighted directions about +z
};

/// `n` cosine-weighted unit directions about +z on a Vogel spiral (area-uniform on the disk,
/// lifted to the hemisphere).
std::vector<glm::dvec3> cosineHemisphere(int n);

}  // namespace plume::features
