/// Surfaces in the medium's light and the pixel filter (issue 15, items 3 and 5): a slab between
/// the sun and the medium leaves the medium unlit by the sun (its light's path is blocked) and
/// takes away the world light of the sky it covers; a hard-edged dense ball's rim pixels under the standard
/// preset's filter and adaptive rays match the filtered integral (256 rays per pixel).
#include <doctest/doctest.h>

#include <cmath>

#include "feature_checks.h"
#include "features/frame_features.h"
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
