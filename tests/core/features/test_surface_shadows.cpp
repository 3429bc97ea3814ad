/// Surfaces in the medium's light and the pixel filter (issue 15, items 3 and 5): a slab between
/// the sun and the medium leaves the medium unlit by the sun (its light's path is blocked) and
/// takes away the world light of the sky it covers; a hard-edged dense ball's rim pixels under the standard
/// preset's filter and adaptive rays match the filtered integral (256 rays per pixel). A surface
/// gathers the world light through the medium and the medium's scattered light (surface_light.h):
/// under a slab of optical depth 1 it receives 2·E₃(1) of the sky; beside a thin lit ball, the
/// ball's radiant intensity over d².
#include <doctest/doctest.h>

#include <cmath>

#include <glm/gtc/constants.hpp>

#include "feature_checks.h"
#include "features/frame_features.h"
#include "features/surface_light.h"
#include "features/volume_fields.h"
#include "features_test_scenes.h"
#include "scene/builtin/builtin_scenes.h"

using namespace plume;

namespace {

/// A square of side 2·half at height z, facing ±z: a shelf (out of the camera's view).
class SlabSource : public scene::SurfaceSource {
 public:
  SlabSource(double z, double half) : z_(z), half_(half) {}
  std::string describe() const override { return "test slab"; }
  scene::TriangleMesh mesh(int) const override {
    scene::TriangleMesh m;
    m.positions = {{-half_, -half_, z_}, {half_, -half_, z_}, {half_, half_, z_}, {-half_, half_, z_}};
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    return m;
  }
  bool animated() const override { return false; }

 private:
  double z_, half_;
};

/// A box of smoke around the origin seen from the side; lit by a sun from straight above
/// and/or a world light.
scene::Scene smokeBox(bool sun, bool world, bool slab) {
  scene::VolumeFrame f;
  f.scalars[scene::channel::kDensity] = test::makeGrid({12, 12, 12}, 0.1, {-0.55, -0.55, -0.55}, 1.0f);
  scene::Scene s = test::makeVolumeScene(std::move(f), {0.0, -4.0, 0.0}, {0, 0, 0}, 32, 32);
  s.extinctionScale = 2.0;
  s.medium.albedo = glm::dvec3(0.8);
  if (sun) s.lights.push_back(scene::LightTrack(test::directionalLight({0.0, 0.0, -1.0}, {1.0, 1.0, 1.0}, 3.0)));
  if (world) s.lights.push_back(scene::LightTrack(test::ambientLight({0.2, 0.2, 0.2})));
  if (slab) s.surfaces.push_back({.name = "shelf", .color = glm::dvec3(0.5), .objectId = 1,
                                  .source = std::make_shared<SlabSource>(1.5, 1.2)});
  return s;
}

/// Sum of the green intensity over the pixels the medium covers (the slab is out of view).
double mediumLight(const scene::Scene& s) {
  features::FeatureSettings set = features::presetSettings("standard");
  set.width = set.height = 32;
  const features::FrameFeatures f = features::computeFrameFeatures(s, 1, set, test::testContext());
  double sum = 0.0;
  for (std::size_t p = 0; p < f.channel("intensity_g").size(); ++p)
    if (f.channel("transmittance")[p] < 0.99f) sum += f.channel("intensity_g")[p];
  return sum;
}

}  // namespace

TEST_CASE("a surface between the sun and the medium shadows it; it takes part of the world light") {
  CHECK(mediumLight(smokeBox(true, false, false)) > 0.1);
  CHECK(mediumLight(smokeBox(true, false, true)) == 0.0);  // the sun's path through the slab is blocked
  // Seen from the box, the slab (half side 1.2 at height 1.5) covers the directions within
  // atan(1.2 / 1.5) = 39° of the zenith, (1 − cos 39°) / 2 = 11 % of the sphere: about that much
  // less world light reaches the smoke (less still near its top, more near its bottom).
  const double open = mediumLight(smokeBox(false, true, false));
  const double covered = mediumLight(smokeBox(false, true, true));
  INFO("world light with the slab / without: " << covered / open);
  CHECK(covered < 0.95 * open);
  CHECK(covered > 0.75 * open);
}

TEST_CASE("the standard preset's filter and adaptive rays give a hard rim the filtered integral") {
  scene::Box3 domain;
  domain.lo = glm::dvec3(-1.0);
  domain.hi = glm::dvec3(1.0);
  scene::VolumeFrame f;
  f.scalars[scene::channel::kDensity] = scene::builtin::makeBallDensity(32, glm::dvec3(0.0), 0.6, "hard", domain);
  scene::Scene s = test::makeVolumeScene(std::move(f), {0.0, -4.0, 0.0}, {0, 0, 0}, 40, 40);
  s.extinctionScale = 200.0;  // opaque: the rim is a hard edge
  s.lights.push_back(scene::LightTrack(test::directionalLight({0.3, 0.5, -0.8}, {1.0, 1.0, 1.0}, 3.0)));
  auto render = [&](int spp, double filter, int adaptive) {
    features::FeatureSettings set = features::presetSettings("standard");
    set.width = set.height = 40;
    set.supersamples = spp;
    set.filterWidth = filter;
    set.adaptiveSamples = adaptive;
    return features::computeFrameFeatures(s, 1, set, test::testContext()).channel("transmittance");
  };
  const std::vector<float> truth = render(256, 1.5, 0);  // the filtered integral, densely sampled
  const features::FeatureSettings standard = features::presetSettings("standard");
  const std::vector<float> now = render(standard.supersamples, standard.filterWidth, standard.adaptiveSamples);
  const std::vector<float> box = render(2, 0.0, 0);  // two rays over the pixel square
  double errNow = 0.0, errBox = 0.0;
  int rim = 0;
  for (std::size_t p = 0; p < truth.size(); ++p) {
    if (truth[p] < 0.02f || truth[p] > 0.98f) continue;
    ++rim;
    errNow += std::abs(now[p] - truth[p]);
    errBox += std::abs(box[p] - truth[p]);
  }
  REQUIRE(rim > 20);
  INFO("mean |T − T_filtered| on " << rim << " rim pixels: standard " << errNow / rim << ", box " << errBox / rim);
  CHECK(errNow / rim < 0.05);
  CHECK(errNow < 0.6 * errBox);
}

namespace {

/// The prepared volume of a one-frame scene of density grid `g` (σ = density).
features::PreparedVolume prepared(scene::DenseGrid g) {
  scene::VolumeFrame f;
  f.scalars[scene::channel::kDensity] = std::move(g);
  scene::Scene s = test::makeVolumeScene(f, {0.0, -4.0, 0.0}, {0, 0, 0}, 8, 8);
  s.medium.albedo = glm::dvec3(1.0);
  return features::prepareVolume(s, f, features::presetSettings("standard"));
}

}  // namespace

TEST_CASE("a surface under a slab of medium gets the sky's light through it: 2 E3(tau)") {
  // A layer of optical depth 1 (σ = 1 on nodes 0.1 apart at z = 0 … 0.9, trilinear ramps of half a
  // voxel at both ends) and 40 wide above the point: the mean of exp(−τ / cos θ) over the
  // cosine-weighted hemisphere is 2·E₃(1) = 0.21938 (the layer's sides add < 1e-3).
  const features::PreparedVolume vol = prepared(test::makeGrid({401, 401, 10}, 0.1, {-20.0, -20.0, 0.0}, 1.0f));
  const features::MediumLight none;
  const scene::Medium medium;
  const scene::Bvh noSurfaces;
  const features::SurfaceGather gather(vol, none, medium, noSurfaces, 1e-9, glm::dvec3(1.0), 1024, 0.25, {});
  const glm::dvec3 e = gather.incoming({0.0, 0.0, -0.2}, {0.0, 0.0, 1.0}, {0.0, 0.0, 1.0});
  INFO("sky through the layer: " << e.g << " (2 E3(1) = 0.21938; without the medium 1)");
  CHECK(e.g == doctest::Approx(0.21938).epsilon(0.005));
  // Facing down, away from the layer, the point sees the open sky.
  CHECK(gather.incoming({0.0, 0.0, -0.2}, {0.0, 0.0, -1.0}, {0.0, 0.0, -1.0}).g == doctest::Approx(1.0));
}

TEST_CASE("a surface beside a thin lit ball receives its scattered light: I / d^2") {
  scene::Box3 domain;
  domain.lo = glm::dvec3(-1.0);
  domain.hi = glm::dvec3(1.0);
  scene::DenseGrid ball = scene::builtin::makeBallDensity(32, glm::dvec3(0.0), 0.5, "hard", domain);
  double mass = 0.0;  // ∫σ dV of the trilinear field: Σ σ_n h³
  const double h = 2.0 / 32.0;
  for (float& v : ball.data()) v *= 0.02f;
  for (float v : ball.data()) mass += double(v) * h * h * h;
  const features::PreparedVolume vol = prepared(std::move(ball));
  // A sun of irradiance E = 3 reaching every node unshadowed (the ball is thin), albedo 0.8.
  features::MediumLight light;
  features::MediumLight::Directed sun;
  sun.propagation = glm::dvec3(0.0, 0.0, -1.0);
  sun.reaching.assign(std::size_t(vol.nodeCount()), glm::vec3(0.8f * 3.0f));
  light.directed.push_back(sun);
  const scene::Medium medium;  // isotropic: ρ = 1 / 4π
  const scene::Bvh noSurfaces;
  const features::SurfaceGather gather(vol, light, medium, noSurfaces, 1e-9, glm::dvec3(0.0), 1024, 0.25, {});
  // Radiant intensity I = 0.8 · 3 · mass / 4π; at distance d facing the ball the irradiance is
  // I / d², and the mean radiance over the cosine-weighted hemisphere is that over π.
  const double d = 4.0;
  const double expected = 0.8 * 3.0 * mass / (4.0 * glm::pi<double>()) / (d * d) / glm::pi<double>();
  const glm::dvec3 e = gather.incoming({-d, 0.0, 0.0}, {1.0, 0.0, 0.0}, {1.0, 0.0, 0.0});
  INFO("gathered " << e.g << ", I / (π d²) = " << expected);
  CHECK(e.g == doctest::Approx(expected).epsilon(0.03));
  // Facing away, it sees nothing of the ball.
  CHECK(gather.incoming({-d, 0.0, 0.0}, {-1.0, 0.0, 0.0}, {-1.0, 0.0, 0.0}).g == 0.0);
}

TEST_CASE("a wall the sun only grazes is lit by the smoke in front of it") {
  // A wall behind the smoke box facing the camera, the sun straight down (parallel to the wall):
  // the wall has no direct light and no world light; what it shows is the smoke's.
  scene::Scene s = smokeBox(true, false, false);
  class Wall : public scene::SurfaceSource {
   public:
    std::string describe() const override { return "test wall"; }
    scene::TriangleMesh mesh(int) const override {
      scene::TriangleMesh m;
      m.positions = {{-3.0, 1.0, -3.0}, {3.0, 1.0, -3.0}, {3.0, 1.0, 3.0}, {-3.0, 1.0, 3.0}};
      m.triangles = {{0, 1, 2}, {0, 2, 3}};
      return m;
    }
    bool animated() const override { return false; }
  };
  s.surfaces.push_back({.name = "wall", .color = glm::dvec3(0.7), .objectId = 1, .source = std::make_shared<Wall>()});
  features::FeatureSettings set = features::presetSettings("standard");
  set.width = set.height = 32;
  const features::FrameFeatures f = features::computeFrameFeatures(s, 1, set, test::testContext());
  // The wall beside the smoke (left and right columns, mid height): no medium in front of it.
  double beside = 0.0;
  for (int y = 12; y < 20; ++y)
    for (int x : {1, 30}) beside += f.channel("intensity_g")[std::size_t(y) * 32 + x] / 16.0;
  INFO("the wall beside the smoke: " << beside);
  CHECK(beside > 1e-3);
}
