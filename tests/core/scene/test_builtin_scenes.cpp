// Builtin scenes: option parsing, the analytic ball, surfaces-only and the schedule.
#include <doctest/doctest.h>

#include "scene/builtin/builtin_scenes.h"
#include "scene/scene.h"

using namespace plume;
using namespace plume::scene;

TEST_CASE("unknown builtins and options list what is allowed") {
  CHECK_THROWS_WITH_AS(openScene("builtin:smoky", {}), doctest::Contains("rising-smoke"), InputError);
  CHECK_THROWS_WITH_AS(openScene("builtin:sphere?radius=0.5&rez=3", {}), doctest::Contains("unknown option 'rez'"),
                       InputError);
  CHECK_THROWS_WITH_AS(openScene("builtin:sphere?res=big", {}), doctest::Contains("not a number"), InputError);
  CHECK_THROWS_WITH_AS(openScene("builtin:sphere?res=4", {}), doctest::Contains("outside"), InputError);
  CHECK_THROWS_WITH_AS(openScene("builtin:sphere?profile=cube", {}), doctest::Contains("not one of"), InputError);
}

TEST_CASE("the analytic ball has its radius and the schedule's stages") {
  Scene s = openScene("builtin:sphere?res=32&radius=0.5&frames=9&schedule=1,4,16&extinction_scale=100", {});
  CHECK(s.frameCount() == 9);
  CHECK(s.extinctionScale == 100.0);
  REQUIRE(s.volume);
  auto maxDensity = [&](int frame) { return s.volume->load(frame, {}).find(channel::kDensity)->range().max; };
  CHECK(maxDensity(1) == doctest::Approx(1.0));
  CHECK(maxDensity(3) == doctest::Approx(1.0));
  CHECK(maxDensity(4) == doctest::Approx(4.0));
  CHECK(maxDensity(6) == doctest::Approx(4.0));
  CHECK(maxDensity(7) == doctest::Approx(16.0));
  CHECK(maxDensity(9) == doctest::Approx(16.0));
  // The anti-aliased edge puts half coverage at the radius: the ball's volume matches 4/3 π R³.
  VolumeFrame f = s.volume->load(1, {});
  const DenseGrid& g = *f.find(channel::kDensity);
  double dx = g.voxelSize().x;
  double sum = 0.0;
  for (float v : g.data()) sum += v;
  CHECK(sum * dx * dx * dx == doctest::Approx(4.0 / 3.0 * 3.14159265 * 0.125).epsilon(0.03));
  CHECK_FALSE(f.velocity.has_value());  // static: no velocity
}

TEST_CASE("the surface builtin has two meshes and no medium; the blob deforms") {
  Scene s = openScene("builtin:surface?frames=10", {});
  CHECK_FALSE(s.hasMedium());
  REQUIRE(s.surfaces.size() == 2);
  CHECK(s.surfaces[0].source->animated());
  CHECK_FALSE(s.surfaces[1].source->animated());
  TriangleMesh a = s.surfaces[0].source->mesh(1), b = s.surfaces[0].source->mesh(10);
  REQUIRE(a.positions.size() == b.positions.size());  // constant topology
  double moved = 0.0;
  for (std::size_t i = 0; i < a.positions.size(); ++i)
    moved = std::max(moved, glm::length(a.positions[i] - b.positions[i]));
  CHECK(moved > 0.01);
  // Outward winding: every face normal points away from the box centre.
  TriangleMesh box = s.surfaces[1].source->mesh(1);
  glm::dvec3 c = 0.5 * (box.bounds().lo + box.bounds().hi);
  for (std::uint32_t t = 0; t < box.triangles.size(); ++t) {
    glm::dvec3 p = box.positions[box.triangles[t].x];
    CHECK(glm::dot(box.faceNormal(t), p - c) > 0.0);
  }
}
