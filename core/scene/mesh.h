#pragma once
/// Triangle meshes (OBJ input: triangles, quads and polygons), a BVH for ray queries, and
/// discrete curvature estimates (Meyer et al. 2003) for the surface term of the curvature
/// features (paper §5.2.2, eq. 11).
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
  /// Unit shading normal per triangle corner (3t + c), from the OBJ's `vn`; empty: faceted.
  std::vector<glm::dvec3> cornerNormals;

  Box3 bounds() const;
  /// Applies an affine transform to all positions (and normals, by its inverse transpose).
  void transform(const glm::dmat4& m);
  glm::dvec3 faceNormal(std::uint32_t tri) const;  ///< unit geometric normal (right-hand winding)
  /// The normal to shade with at barycentric (u, v) of triangle `tri`: the corner normals
  /// interpolated (smooth shading), or `geometric` when there are none; on the side of
  /// `geometric` (the geometric normal facing the viewer).
  glm::dvec3 shadingNormal(std::uint32_t tri, const glm::dvec2& barycentric, const glm::dvec3& geometric) const;
  /// Appends another mesh (indices offset); corner normals stay aligned (faceted ones filled in).
  void append(const TriangleMesh& other);
};

/// Reads a Wavefront OBJ (v, vn and f records; f with v, v/vt, v//vn, v/vt/vn; negative
/// indices; polygons fan-triangulated). Faces with normals shade smoothly, faces without
/// faceted. Throws InputError naming the file and line.
TriangleMesh loadObj(const std::filesystem::path& path);
/// Writes positions and triangles as OBJ (atomically).
void saveObj(const std::filesystem::path& path, const TriangleMesh& mesh);

/// Discrete mean and Gaussian curvature of a triangle mesh (Meyer, Desbrun, Schröder, Barr 2003,
/// "Discrete differential-geometry operators for triangulated 2-manifolds"), per triangle corner
/// so that creases stay sharp, interpolated barycentrically at ray hits.
///
/// At a smooth interior vertex i with mixed Voronoi area A_i (Voronoi area of non-obtuse
/// triangles, area/2 or area/4 of obtuse ones):
///   mean curvature normal K_i = (1 / 2A_i) Σ_j (cot α_ij + cot β_ij)(x_i − x_j) = 2 H_i n_i,
///   H_i = ½ K_i · n_i, n_i the area-weighted normal of the winding (right-hand rule);
///   Gaussian curvature K_G,i = (2π − Σ_t θ_t) / A_i (angle deficit).
/// Units: 1/length and 1/length². H is positive where the surface is convex on the side its
/// winding normal points to (a UV sphere with outward winding: +1/R; K_G = +1/R² either way).
///
/// Topology: vertices at identical positions are welded first (OBJ exports split at seams).
/// Edges shared by exactly two consistently wound triangles whose normals differ by at most
/// `creaseAngleDeg` are smooth; all others (open boundaries, creases, non-manifold or flipped
/// edges) cut the vertex's triangle fan into separate corner groups. A vertex is interior when
/// its fan is one group with no cut edge; it gets the operators above. Every other corner
/// group (the two faces at a box edge, the rim of an open mesh) takes the mean of the interior
/// vertices of its own triangles, or 0 when there is none: a box's faces are flat (0, 0) up to
/// their edges, and curvature concentrated on creases (a δ on the edge) is not smeared across
/// the adjacent faces. Degenerate (zero-area) triangles are ignored and get 0.
struct MeshCurvature {
  std::vector<float> mean;                   ///< per corner 3t + c, signed w.r.t. the winding normal, 1/length
  std::vector<float> gaussian;               ///< per corner 3t + c, 1/length²
  std::vector<float> vertexMean;             ///< per vertex (interior vertices; others 0)
  std::vector<float> vertexGaussian;         ///< per vertex (interior vertices; others 0)
  std::vector<std::uint8_t> vertexInterior;  ///< 1 where the vertex is smooth and interior

  bool empty() const { return mean.empty(); }
  /// (Gaussian, mean) on triangle `tri` at barycentric (u, v) of vertices 1 and 2, the mean
  /// curvature w.r.t. the winding normal.
  glm::dvec2 at(std::uint32_t tri, const glm::dvec2& barycentric) const;
  /// Appends another mesh's corners (triangles appended after these, as when meshes are merged).
  void append(const MeshCurvature& other);
};

/// Estimates the per-corner curvature of `mesh` (see MeshCurvature). creaseAngleDeg in [0, 180]
/// (default 60: a UV sphere with ≥ 8 segments has no crease, a box's edges are creases).
MeshCurvature estimateCurvature(const TriangleMesh& mesh, double creaseAngleDeg = 60.0);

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
