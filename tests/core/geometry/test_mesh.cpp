#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <random>

#include <fmt/format.h>

#include "scene/mesh.h"
#include "support/test_support.h"
#include "util/error.h"

using plume::InputError;
using plume::scene::Bvh;
using plume::scene::Ray;
using plume::scene::RayHit;
using plume::scene::TriangleMesh;
using plume::test::TempDir;
using plume::test::writeFile;

namespace {

/// Reference closest hit by testing every triangle (same Möller–Trumbore arithmetic as the BVH).
std::optional<RayHit> bruteForce(const TriangleMesh& mesh, const Ray& ray, double tMin, double tMax) {
  std::optional<RayHit> best;
  for (std::uint32_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto tri = mesh.triangles[i];
    const glm::dvec3 v0 = mesh.positions[tri.x];
    const glm::dvec3 e1 = mesh.positions[tri.y] - v0;
    const glm::dvec3 e2 = mesh.positions[tri.z] - v0;
    const glm::dvec3 p = glm::cross(ray.dir, e2);
    const double det = glm::dot(e1, p);
    if (det == 0.0) continue;
    const double inv = 1.0 / det;
    const glm::dvec3 s = ray.origin - v0;
    const double u = glm::dot(s, p) * inv;
    if (u < 0.0 || u > 1.0) continue;
    const glm::dvec3 q = glm::cross(s, e1);
    const double v = glm::dot(ray.dir, q) * inv;
    if (v < 0.0 || u + v > 1.0) continue;
    const double t = glm::dot(e2, q) * inv;
    if (t > tMin && t < (best ? best->t : tMax)) best = RayHit{.t = t, .triangle = i, .barycentric = {u, v}};
  }
  return best;
}

/// UV sphere of radius r around c with outward winding.
TriangleMesh sphereMesh(const glm::dvec3& c, double r, int rings, int segments) {
  TriangleMesh mesh;
  mesh.positions.push_back(c + glm::dvec3(0, 0, r));
  for (int i = 1; i < rings; ++i) {
    const double theta = std::numbers::pi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2.0 * std::numbers::pi * j / segments;
      mesh.positions.push_back(
          c + r * glm::dvec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)));
    }
  }
  mesh.positions.push_back(c - glm::dvec3(0, 0, r));
  const auto bottom = std::uint32_t(mesh.positions.size() - 1);
  auto ring = [&](int i, int j) { return std::uint32_t(1 + (i - 1) * segments + (j % segments)); };
  for (int j = 0; j < segments; ++j) {
    mesh.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
    mesh.triangles.push_back({bottom, ring(rings - 1, j + 1), ring(rings - 1, j)});
    for (int i = 1; i + 1 < rings; ++i) {
      mesh.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      mesh.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  }
  return mesh;
}

glm::dvec3 randomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  glm::dvec3 d;
  do d = {n(rng), n(rng), n(rng)};
  while (glm::length(d) < 1e-6);
  return glm::normalize(d);
}

}  // namespace

TEST_CASE("OBJ: triangles, comments and ignored records") {
  TempDir tmp;
  writeFile(tmp / "tri.obj",
            "\xEF\xBB\xBF# a test\nmtllib x.mtl\no thing\ng group\ns off\nusemtl red\n"
            "v 0 0 0\nv +1 0 0\r\nv 0 1e0 0   # trailing comment\nv 0 0 1 1.0\n"
            "vt 0 0\nvn 0 0 1\n\n"
            "f 1 2 3\nf 1/1 2/1 4/1\nf 1//1 3//1 4//1\nf 2/1/1 3/1/1 4/1/1\n");
  const TriangleMesh mesh = plume::scene::loadObj(tmp / "tri.obj");
  REQUIRE(mesh.positions.size() == 4);
  REQUIRE(mesh.triangles.size() == 4);
  CHECK(mesh.positions[1] == glm::dvec3(1, 0, 0));
  CHECK(mesh.triangles[0] == glm::uvec3(0, 1, 2));
  CHECK(mesh.triangles[3] == glm::uvec3(1, 2, 3));
  CHECK(mesh.faceNormal(0) == glm::dvec3(0, 0, 1));
  const auto box = mesh.bounds();
  CHECK(box.lo == glm::dvec3(0.0));
  CHECK(box.hi == glm::dvec3(1.0));
}

TEST_CASE("OBJ: quads and polygons are fan-triangulated, negative indices are relative") {
  TempDir tmp;
  writeFile(tmp / "poly.obj",
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
            "f 1 2 3 4\n"
            "v 2 0 0\nv 3 0 0\nv 3.5 1 0\nv 2.5 2 0\nv 1.5 1 0\n"
            "f -5 -4 -3 -2 -1\n"
            "f -9/-1/-1 -8/-1/-1 -7/-1/-1\n");
  const TriangleMesh mesh = plume::scene::loadObj(tmp / "poly.obj");
  REQUIRE(mesh.positions.size() == 9);
  REQUIRE(mesh.triangles.size() == 2 + 3 + 1);
  CHECK(mesh.triangles[0] == glm::uvec3(0, 1, 2));
  CHECK(mesh.triangles[1] == glm::uvec3(0, 2, 3));
  CHECK(mesh.triangles[2] == glm::uvec3(4, 5, 6));
  CHECK(mesh.triangles[3] == glm::uvec3(4, 6, 7));
  CHECK(mesh.triangles[4] == glm::uvec3(4, 7, 8));
  CHECK(mesh.triangles[5] == glm::uvec3(0, 1, 2));
}

TEST_CASE("OBJ: errors name the file and the line") {
  TempDir tmp;
  writeFile(tmp / "bad_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 7\n");
  CHECK_THROWS_WITH_AS(plume::scene::loadObj(tmp / "bad_index.obj"),
                       doctest::Contains("line 5: face refers to vertex 7"), InputError);
  CHECK_THROWS_WITH_AS(plume::scene::loadObj(tmp / "bad_index.obj"), doctest::Contains("bad_index.obj"), InputError);
  writeFile(tmp / "neg.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\n");
  CHECK_THROWS_WITH_AS(plume::scene::loadObj(tmp / "neg.obj"), doctest::Contains("line 3"), InputError);
  writeFile(tmp / "zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
  CHECK_THROWS_WITH_AS(plume::scene::loadObj(tmp / "zero.obj"), doctest::Contains("line 4"), InputError);
  writeFile(tmp / "num.obj", "v 0 0 0\nv 1 x 0\n");
  CHECK_THROWS_WITH_AS(plume::scene::loadObj(tmp / "num.obj"),
                       doctest::Contains("line 2: malformed vertex coordinate 'x'"), InputError);
  writeFile(tmp / "short.obj", "v 0 0\n");
  CHECK_THROWS_WITH_AS(plume::scene::loadObj(tmp / "short.obj"), doctest::Contains("line 1"), InputError);
  writeFile(tmp / "face.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n");
  CHECK_THROWS_WITH_AS(plume::scene::loadObj(tmp / "face.obj"), doctest::Contains("at least 3 vertices"), InputError);
  writeFile(tmp / "garbage.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nxyzzy 1 2\n");
  CHECK_THROWS_WITH_AS(plume::scene::loadObj(tmp / "garbage.obj"),
                       doctest::Contains("line 5: unknown OBJ record 'xyzzy'"), InputError);
  // A file that is not an OBJ is not quoted back (it may be anyone's text).
  writeFile(tmp / "passwd.obj", "root:x:0:0:root:/root:/bin/bash\n");
  try {
    plume::scene::loadObj(tmp / "passwd.obj");
    FAIL("no error");
  } catch (const InputError& e) {
    const std::string what = e.what();
    CHECK(what.find("line 1: not an OBJ record") != std::string::npos);
    CHECK(what.find("root:x") == std::string::npos);
  }
  writeFile(tmp / "empty.obj", "# nothing\nv 0 0 0\n");
  CHECK_THROWS_WITH_AS(plume::scene::loadObj(tmp / "empty.obj"), doctest::Contains("no faces"), InputError);
  CHECK_THROWS_WITH_AS(plume::scene::loadObj(tmp / "missing.obj"), doctest::Contains("missing.obj"), InputError);
}

TEST_CASE("OBJ: save and load round trip") {
  TempDir tmp;
  TriangleMesh mesh = sphereMesh({0.1, 0.2, 0.3}, 0.7, 6, 9);
  plume::scene::saveObj(tmp / "out" / "s.obj", mesh);
  const TriangleMesh back = plume::scene::loadObj(tmp / "out" / "s.obj");
  REQUIRE(back.positions.size() == mesh.positions.size());
  REQUIRE(back.triangles.size() == mesh.triangles.size());
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) CHECK(back.positions[i] == mesh.positions[i]);
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) CHECK(back.triangles[i] == mesh.triangles[i]);
}

TEST_CASE("mesh transform and face normals") {
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 2}};
  glm::dmat4 m(1.0);
  m[0] = {0, 1, 0, 0};   // x → y
  m[1] = {-1, 0, 0, 0};  // y → −x
  m[3] = {5, 6, 7, 1};
  mesh.transform(m);
  CHECK(mesh.positions[1] == glm::dvec3(5, 7, 7));
  CHECK(mesh.positions[2] == glm::dvec3(4, 6, 7));
  CHECK(mesh.faceNormal(0) == glm::dvec3(0, 0, 1));
}

TEST_CASE("BVH closest hits match brute force on a random triangle soup") {
  std::mt19937_64 rng(1234);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  TriangleMesh mesh;
  for (int i = 0; i < 1500; ++i) {
    const glm::dvec3 c(uni(rng), uni(rng), uni(rng));
    const double size = 0.02 + 0.1 * (uni(rng) + 1.0);
    for (int k = 0; k < 3; ++k) mesh.positions.push_back(c + size * glm::dvec3(uni(rng), uni(rng), uni(rng)));
    mesh.triangles.push_back({3 * i, 3 * i + 1, 3 * i + 2});
  }
  const Bvh bvh(mesh);
  REQUIRE_FALSE(bvh.empty());
  int hits = 0;
  for (int r = 0; r < 1000; ++r) {
    Ray ray;
    ray.origin = 1.8 * glm::dvec3(uni(rng), uni(rng), uni(rng));
    // Mostly rays aimed into the soup, some in random directions.
    const glm::dvec3 target(uni(rng), uni(rng), uni(rng));
    ray.dir = r % 4 == 0 ? randomUnit(rng) : glm::normalize(target - ray.origin);
    if (r % 10 == 0) ray.dir = glm::dvec3(0, 0, r % 20 == 0 ? 1 : -1);  // axis-parallel rays
    const double tMax = r % 3 == 0 ? 0.7 : 1e300;
    const auto expected = bruteForce(mesh, ray, 1e-9, tMax);
    const auto got = bvh.intersect(ray, 1e-9, tMax);
    REQUIRE(got.has_value() == expected.has_value());
    CHECK(bvh.occluded(ray, 1e-9, tMax) == expected.has_value());
    if (!got) continue;
    ++hits;
    CHECK(got->t == expected->t);
    CHECK(got->triangle == expected->triangle);
    CHECK(got->barycentric.x == expected->barycentric.x);
    CHECK(glm::dot(got->normal, ray.dir) <= 0.0);
    CHECK(glm::length(got->normal) == doctest::Approx(1.0));
  }
  CHECK(hits > 300);
}

TEST_CASE("BVH against a sphere mesh: distances, normals, any-hit ranges") {
  const glm::dvec3 c(0.5, -0.25, 2.0);
  const double radius = 1.3;
  const int rings = 48, segments = 96;
  const TriangleMesh mesh = sphereMesh(c, radius, rings, segments);
  const Bvh bvh(mesh);
  // Chordal error of the tessellation bounds how far inside the true sphere a facet lies.
  const double sag = radius * (1.0 - std::cos(std::numbers::pi / rings) * std::cos(std::numbers::pi / segments));
  std::mt19937_64 rng(7);
  for (int i = 0; i < 200; ++i) {
    const glm::dvec3 d = randomUnit(rng);
    // From outside, aimed at the centre.
    Ray outside{c - 5.0 * d, d};
    const auto hit = bvh.intersect(outside);
    REQUIRE(hit);
    CHECK(hit->t >= 5.0 - radius - 1e-9);
    CHECK(hit->t <= 5.0 - radius + sag + 1e-9);
    CHECK(glm::dot(hit->normal, -d) > 0.99);  // outward, towards the origin of the ray
    // From the centre: the normal is flipped to face the ray origin.
    Ray inside{c, d};
    const auto in = bvh.intersect(inside);
    REQUIRE(in);
    CHECK(in->t <= radius + 1e-9);
    CHECK(in->t >= radius - sag - 1e-9);
    CHECK(glm::dot(in->normal, d) < -0.99);
    CHECK(bvh.occluded(inside, 1e-9, radius + 1e-6));
    CHECK_FALSE(bvh.occluded(inside, 1e-9, radius - sag - 1e-6));
    // Past the far side nothing remains.
    CHECK_FALSE(bvh.intersect(outside, 5.0 + radius + 1e-6).has_value());
  }
  // Rays that miss the sphere.
  CHECK_FALSE(bvh.intersect(Ray{c + glm::dvec3(0, 0, 3), {1, 0, 0}}).has_value());
  CHECK_FALSE(bvh.occluded(Ray{c + glm::dvec3(0, 0, 3), {1, 0, 0}}, 0.0, 1e300));
  // An empty BVH never hits.
  const Bvh none;
  CHECK(none.empty());
  CHECK_FALSE(none.intersect(Ray{}).has_value());
  CHECK_FALSE(none.occluded(Ray{}, 0.0, 1e300));
}

TEST_CASE("OBJ vertex normals shade smoothly; faces without them stay faceted; a transform keeps them") {
  // A coarse sphere (8 × 16) written with its exact normals as vn records.
  const TriangleMesh coarse = sphereMesh(glm::dvec3(0.0), 1.0, 8, 16);
  std::string text;
  for (const glm::dvec3& p : coarse.positions) text += fmt::format("v {} {} {}\nvn {} {} {}\n", p.x, p.y, p.z, p.x, p.y, p.z);
  for (const glm::uvec3& t : coarse.triangles)
    text += fmt::format("f {0}//{0} {1}//{1} {2}//{2}\n", t.x + 1, t.y + 1, t.z + 1);
  const TempDir dir;
  writeFile(dir / "smooth.obj", text);
  TriangleMesh mesh = plume::scene::loadObj(dir / "smooth.obj");
  REQUIRE(mesh.cornerNormals.size() == 3 * mesh.triangles.size());
  const Bvh bvh(mesh);
  std::mt19937_64 rng(3);
  double worstSmooth = 0.0, worstFlat = 0.0;
  for (int i = 0; i < 200; ++i) {
    const glm::dvec3 d = randomUnit(rng);
    const auto hit = bvh.intersect(Ray{-5.0 * d, d});
    REQUIRE(hit);
    const glm::dvec3 x = -5.0 * d + hit->t * d, truth = glm::normalize(x);
    const glm::dvec3 n = mesh.shadingNormal(hit->triangle, hit->barycentric, hit->normal);
    worstSmooth = std::max(worstSmooth, glm::length(n - truth));
    worstFlat = std::max(worstFlat, glm::length(hit->normal - truth));
  }
  INFO("largest normal error: smooth " << worstSmooth << ", faceted " << worstFlat);
  CHECK(worstSmooth < 0.02);     // interpolated exact normals: the sphere's own, nearly
  CHECK(worstFlat > 5.0 * worstSmooth);
  // Faces without normals are faceted: their corner normals are the face normal.
  writeFile(dir / "mixed.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 2 4 3\n");
  const TriangleMesh mixed = plume::scene::loadObj(dir / "mixed.obj");
  REQUIRE(mixed.cornerNormals.size() == 6);
  CHECK(mixed.cornerNormals[3] == mixed.faceNormal(1));
  // A normal index with no such vn record leaves its face faceted (some writers emit them).
  writeFile(dir / "dangling.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 1 0 0\nf 1//2 2//1 3//1\n");
  const TriangleMesh dangling = plume::scene::loadObj(dir / "dangling.obj");
  CHECK(dangling.cornerNormals[1] == dangling.faceNormal(0));
  // A non-uniform scale: normals by the inverse transpose.
  TriangleMesh scaled = mesh;
  scaled.transform(glm::dmat4(glm::dvec4(2, 0, 0, 0), glm::dvec4(0, 1, 0, 0), glm::dvec4(0, 0, 1, 0), glm::dvec4(0, 0, 0, 1)));
  const glm::dvec3 n0 = scaled.cornerNormals[0], p0 = scaled.positions[scaled.triangles[0].x];
  CHECK(glm::length(n0 - glm::normalize(glm::dvec3(p0.x / 4.0, p0.y, p0.z))) < 1e-9);  // ellipsoid x²/4 + y² + z²
}
