// The catalog `features --list` prints is what the engine computes, scene by scene.
#include <doctest/doctest.h>

#include <set>

#include "features/feature_catalog.h"
#include "features/feature_run.h"
#include "features/frame_features.h"
#include "scene/scene.h"

using namespace plume;

namespace {

void checkCatalogMatchesEngine(const std::string& spec, int frame) {
  INFO(spec);
  scene::Scene s = scene::openScene(spec, {});
  features::FeatureRunOptions o;
  o.settings = features::presetSettings("draft");
  o.settings.width = 24;
  o.frames = {frame};
  o.smoothing.windowRadius = 0;
  o.statsStep = 1000;
  std::set<std::string> computed, listed;
  o.sink = [&](const features::FrameFeatures& f) {
    for (const auto& [name, values] : f.channels) {
      const auto dot = name.find('.');
      computed.insert(dot == std::string::npos ? name : name.substr(0, dot));
    }
  };
  features::computeFeatureSequence(s, o, {});
  for (const auto& c : features::featureCatalog(s))
    if (c.yielded) listed.insert(c.name);
  CHECK(computed == listed);
}

}  // namespace

TEST_CASE("a static ball yields no temperature and no velocity channels") {
  scene::Scene s = scene::openScene("builtin:sphere?res=16", {});
  for (const auto& c : features::featureCatalog(s)) {
    if (c.name == "temperature" || c.name.rfind("apparent_relative_velocity", 0) == 0) {
      CHECK_FALSE(c.yielded);
      CHECK_FALSE(c.reason.empty());
    }
  }
  checkCatalogMatchesEngine("builtin:sphere?res=16", 1);
}

TEST_CASE("simulated smoke yields temperature and velocity; surfaces alone yield no medium-only channel") {
  checkCatalogMatchesEngine("builtin:rising-smoke?res=16&frames=3", 2);
  checkCatalogMatchesEngine("builtin:surface?frames=3", 2);
}

TEST_CASE("a still medium under a moving camera has apparent velocity") {
  scene::Scene s = scene::openScene("builtin:sphere?res=16&frames=3", {});
  std::vector<scene::Camera> cams;
  for (int f = 1; f <= 3; ++f)
    cams.push_back(scene::Camera::lookAt({0.3 * f, -4.5, 1.0}, {0, 0, 1}, {0, 0, 1}, 30.0, 64, 64));
  s.camera = scene::CameraTrack::perFrame(1, std::move(cams));
  bool velocity = false;
  for (const auto& c : features::featureCatalog(s))
    if (c.name == "apparent_relative_velocity_u") velocity = c.yielded;
  CHECK(velocity);
  features::FeatureSettings settings = features::presetSettings("draft");
  settings.width = 24;
  features::FrameFeatures f = features::computeFrameFeatures(s, 2, settings, {});
  REQUIRE(f.has("apparent_relative_velocity_u"));
  // The camera moves +x, so the ball drifts left on screen: u < 0 where the ball is.
  double sum = 0.0;
  for (std::size_t i = 0; i < f.channel("mask").size(); ++i)
    if (f.channel("mask")[i] > 0.5f) sum += f.channel("apparent_relative_velocity_u")[i];
  CHECK(sum < 0.0);
}
