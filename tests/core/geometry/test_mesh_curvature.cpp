/// Discrete mesh curvature (Meyer et al. 2003, scene::estimateCurvature): a fine UV sphere has
/// mean 1/R and Gaussian 1/R², flat faces have 0, flipped winding flips the mean, welding makes
/// a triangle soup behave like the indexed mesh, and creases do not leak onto flat faces.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "scene/mesh.h"
#include "scene/surface_source.h"

using plume::scene::estimateCurvature;
using plume::scene::makeBox;
using plume::scene::makeUvSphere;
using plume::scene::MeshCurvature;
using plume::scene::TriangleMesh;

namespace {

struct SphereErrors {
  double meanMax = 0.0, meanAvg = 0.0, gaussMax = 0.0, gaussAvg = 0.0;
  std::size_t interior = 0;
};

SphereErrors sphereErrors(const TriangleMesh& m, const MeshCurvature& k, double radius, double meanSign) {
  SphereErrors e;
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    if (!k.vertexInterior[v]) continue;
    ++e.interior;
    const double em = std::abs(meanSign * k.vertexMean[v] * radius - 1.0);
    const double eg = std::abs(k.vertexGaussian[v] * radius * radius - 1.0);
    e.meanMax = std::max(e.meanMax, em);
    e.gaussMax = std::max(e.gaussMax, eg);
    e.meanAvg += em;
    e.gaussAvg += eg;
  }
  if (e.interior > 0) {
    e.meanAvg /= double(e.interior);
    e.gaussAvg /= double(e.interior);
  }
  return e;
}

/// A flat n × n grid of squares on z = 0 (an open mesh: its rim is a boundary).
TriangleMesh planeGrid(int n, double size) {
  TriangleMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.positions.push_back({size * i / n, size * j / n, 0.0});
  auto at = [n](int i, int j) { return unsigned(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return m;
}

}  // namespace

TEST_CASE("mesh curvature: a fine UV sphere has mean 1/R and Gaussian 1/R² at its vertices") {
  const double radius = 0.7;
  const TriangleMesh m = makeUvSphere({0.3, -0.2, 1.1}, radius, 96, 192);
  const MeshCurvature k = estimateCurvature(m);
  REQUIRE(k.mean.size() == 3 * m.triangles.size());
  const SphereErrors e = sphereErrors(m, k, radius, 1.0);
  std::printf(
      "\nUV sphere 96×192, R = %g: %zu interior vertices; |κ_m R − 1| max %.4f mean %.5f; "
      "|κ_G R² − 1| max %.4f mean %.5f\n",
      radius, e.interior, e.meanMax, e.meanAvg, e.gaussMax, e.gaussAvg);
  CHECK(e.interior == m.positions.size());  // closed and smooth: every vertex is interior
  CHECK(e.meanMax <= 0.02);
  CHECK(e.gaussMax <= 0.03);
  // Corners carry their vertex's values; interpolation at a corner returns them.
  const glm::dvec2 atCorner = k.at(5, {1.0, 0.0});
  CHECK(atCorner.x == doctest::Approx(k.vertexGaussian[m.triangles[5].y]));
  CHECK(atCorner.y == doctest::Approx(k.vertexMean[m.triangles[5].y]));

  // Flipped winding: the mean curvature changes sign, the Gaussian does not.
  TriangleMesh flipped = m;
  for (glm::uvec3& t : flipped.triangles) std::swap(t.y, t.z);
  const MeshCurvature kf = estimateCurvature(flipped);
  const SphereErrors ef = sphereErrors(flipped, kf, radius, -1.0);
  CHECK(ef.meanMax == doctest::Approx(e.meanMax).epsilon(1e-6));
  CHECK(ef.gaussMax == doctest::Approx(e.gaussMax).epsilon(1e-6));
}

TEST_CASE("mesh curvature: the error on a UV sphere shrinks with the tessellation") {
  const double radius = 1.0;
  double previousMean = 1e9, previousGauss = 1e9;
  for (int rings : {12, 24, 48}) {
    const TriangleMesh m = makeUvSphere({0, 0, 0}, radius, rings, 2 * rings);
    const SphereErrors e = sphereErrors(m, estimateCurvature(m), radius, 1.0);
    std::printf("UV sphere %d×%d: |κ_m R − 1| max %.4f mean %.5f; |κ_G R² − 1| max %.4f mean %.5f\n", rings, 2 * rings,
                e.meanMax, e.meanAvg, e.gaussMax, e.gaussAvg);
    INFO("rings " << rings);
    CHECK(e.meanAvg < previousMean);
    CHECK(e.gaussAvg < previousGauss);
    previousMean = e.meanAvg;
    previousGauss = e.gaussAvg;
  }
}

TEST_CASE("mesh curvature: a triangle soup is welded into the indexed mesh") {
  const TriangleMesh m = makeUvSphere({0, 0, 0}, 0.5, 24, 48);
  TriangleMesh soup;
  for (const glm::uvec3& t : m.triangles) {
    const auto base = unsigned(soup.positions.size());
    for (int c = 0; c < 3; ++c) soup.positions.push_back(m.positions[t[c]]);
    soup.triangles.push_back({base, base + 1, base + 2});
  }
  const MeshCurvature a = estimateCurvature(m), b = estimateCurvature(soup);
  REQUIRE(a.mean.size() == b.mean.size());
  for (std::size_t c = 0; c < a.mean.size(); ++c) {
    CHECK(b.mean[c] == doctest::Approx(a.mean[c]).epsilon(1e-5));
    CHECK(b.gaussian[c] == doctest::Approx(a.gaussian[c]).epsilon(1e-5));
  }
}

TEST_CASE("mesh curvature: flat faces of a box and of a plane are 0") {
  // Box: every vertex sits on three creases, so each face's corners take the (absent) interior
  // vertices of that face: 0 everywhere on the faces.
  const TriangleMesh box = makeBox({0.3, -0.3, 0.6}, {0.9, 0.3, 1.2});
  const MeshCurvature kb = estimateCurvature(box);
  for (std::size_t c = 0; c < kb.mean.size(); ++c) {
    CHECK(kb.mean[c] == 0.0f);
    CHECK(kb.gaussian[c] == 0.0f);
  }
  // Open plane: interior vertices have exactly flat one-rings; the rim takes its neighbours'.
  const TriangleMesh plane = planeGrid(10, 2.0);
  const MeshCurvature kp = estimateCurvature(plane);
  std::size_t interior = 0;
  for (std::size_t v = 0; v < plane.positions.size(); ++v) interior += kp.vertexInterior[v];
  CHECK(interior == 9 * 9);
  for (std::size_t c = 0; c < kp.mean.size(); ++c) {
    CHECK(std::abs(kp.mean[c]) < 1e-9);
    CHECK(std::abs(kp.gaussian[c]) < 1e-9);
  }
  // A plane folded by 90° along x = 1: the crease separates the two flat halves, both stay 0.
  TriangleMesh folded = plane;
  for (glm::dvec3& p : folded.positions)
    if (p.x > 1.0) p = {1.0, p.y, p.x - 1.0};
  const MeshCurvature kf = estimateCurvature(folded);
  for (std::size_t c = 0; c < kf.mean.size(); ++c) {
    CHECK(std::abs(kf.mean[c]) < 1e-9);
    CHECK(std::abs(kf.gaussian[c]) < 1e-9);
  }
  // The same fold at 30° is below the crease angle: the fold line carries curvature.
  TriangleMesh gentle = plane;
  const double a = 30.0 * 3.14159265358979323846 / 180.0;
  for (glm::dvec3& p : gentle.positions)
    if (p.x > 1.0) p = {1.0 + (p.x - 1.0) * std::cos(a), p.y, (p.x - 1.0) * std::sin(a)};
  const MeshCurvature kg = estimateCurvature(gentle);
  double largest = 0.0;
  for (float v : kg.vertexMean) largest = std::max(largest, double(std::abs(v)));
  CHECK(largest > 0.1);
}

TEST_CASE("mesh curvature: degenerate input stays finite") {
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}, {0, 1, 3}, {0, 0, 3}};  // collinear, a lone triangle, a repeated index
  const MeshCurvature k = estimateCurvature(m);
  for (float v : k.mean) CHECK(std::isfinite(v));
  for (float v : k.gaussian) CHECK(std::isfinite(v));
  CHECK(estimateCurvature(TriangleMesh{}).empty());
}
