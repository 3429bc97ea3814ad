#pragma once
/// Triangle meshes (OBJ input: triangles, quads and polygons) and a BVH for ray queries.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include <glm/glm.hpp>

#include "scene/grid.h"

namespace plume::scene {

struct Ray {
  glm::dvec3 origin{0.0};
  glm::dvec3 dir{0.0, 0.0, -1.0};  ///< unit length
};

struct TriangleMesh {
  std::vector<glm::dvec3> positions;
  std::vector<glm::uvec3> triangles;

  Box3 bounds() const;
  /// Applies an affine transform to all positions.
  void transform(const glm::dmat4& m);
  glm::dvec3 faceNormal(std::uint32_t tri) const;  ///< unit geometric normal (right-hand winding)
};

/// Reads a Wavefront OBJ (v and f records; f with v, v/vt, v//vn, v/vt/vn; negative indices;
/// polygons fan-triangulated). Throws InputError naming the file and line.
TriangleMesh loadObj(const std::filesystem::path& path);
/// Writes positions and triangles as OBJ (atomically).
void saveObj(const std::filesystem::path& path, const TriangleMesh& mesh);

struct RayHit {
  double t = 0.0;  ///< distance along the ray
  std::uint32_t triangle = 0;
  glm::dvec2 barycentric{0.0};  ///< (u, v) weights of vertices 1 and 2
  glm::dvec3 normal{0.0};       ///< unit geometric normal facing the ray origin
};

/// Bounding volume hierarchy over a mesh (binned SAH). Immutable after build; thread-safe queries.
class Bvh {
 public:
  Bvh() = default;
  explicit Bvh(const TriangleMesh& mesh);

  /// Closest hit with t in (tMin, tMax).
  std::optional<RayHit> intersect(const Ray& ray, double tMin = 1e-9, double tMax = 1e300) const;
  /// True when anything is hit with t in (tMin, tMax).
  bool occluded(const Ray& ray, double tMin, double tMax) const;
  bool empty() const { return nodes_.empty(); }

 private:
  struct Node {
    glm::dvec3 lo, hi;
    std::uint32_t first = 0;  ///< leaf: first primitive index; inner: right child index
    std::uint32_t count = 0;  ///< leaf: primitive count; inner: 0
  };
  template <bool AnyHit>
  bool traverse(const Ray& ray, double tMin, double tMax, RayHit* hit) const;
  void build(const TriangleMesh& mesh);

  std::vector<glm::dvec3> v0_, e1_, e2_;  ///< per triangle, in BVH order
  std::vector<std::uint32_t> triIndex_;   ///< BVH order → mesh triangle
  std::vector<Node> nodes_;
};

}  // namespace plume::scene
