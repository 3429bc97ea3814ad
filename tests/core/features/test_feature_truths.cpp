/// Truths of the feature engine on tiny synthetic media: slab transmittance, exact vacuum,
/// finite channels at extreme extinction and temperature, the normalised phase function,
/// linearity in thin media and the dense (surface) limit of single scattering.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include <glm/gtc/constants.hpp>

#include "feature_checks.h"
#include "features/frame_features.h"
#include "features/radiance.h"
#include "features_test_scenes.h"
#include "scene/builtin/builtin_scenes.h"

using namespace plume;
using plume::features::computeFrameFeatures;
using plume::features::FeatureSettings;
using plume::test::testContext;

namespace {

/// A ball of radius 0.6 in [-1,1]³ on a 24³ lattice, lit by a sun and an ambient light.
scene::Scene ballScene(double extinction, const std::string& profile, int width) {
  scene::Box3 domain;
  domain.lo = glm::dvec3(-1.0);
  domain.hi = glm::dvec3(1.0);
  scene::VolumeFrame f;
  f.scalars[scene::channel::kDensity] = scene::builtin::makeBallDensity(24, glm::dvec3(0.0), 0.6, profile, domain);
  scene::Scene s = test::makeVolumeScene(std::move(f), {0.3, -4.0, 0.5}, {0, 0, 0}, width, width);
  s.extinctionScale = extinction;
  s.medium.albedo = glm::dvec3(0.8);
  s.medium.g1 = 0.3;
  s.lights.push_back(scene::LightTrack(test::directionalLight({0.5, 0.6, -0.6}, {1.0, 0.9, 0.8}, 3.0)));
  s.lights.push_back(scene::LightTrack(test::ambientLight({0.05, 0.06, 0.08})));
  return s;
}

void requireFinite(const features::FrameFeatures& f) {
  test::checkChannelsFinite(f);
  for (float v : f.channel("mean_free_path")) {
    REQUIRE(v >= 0.0f);
    REQUIRE(v <= 2000.0f);
  }
}

}  // namespace

TEST_CASE("features: constant slab transmittance is exp(-sigma L)") {
  // 6×6×10 cells of 0.1; constant density 1 scaled to σ = 0.7: the trilinear support along z
  // spans N·h = 1 world unit of full extinction (two half-voxel ramps make one voxel).
  const double h = 0.1;
  scene::VolumeFrame f;
  f.scalars[scene::channel::kDensity] = test::makeGrid({6, 6, 10}, h, {0.0, 0.0, 0.0}, 1.0f);
  const glm::dvec3 column(2 * h, 2 * h, 0.0);  // the node column i = j = 2
  scene::Scene s =
      test::makeVolumeScene(std::move(f), column + glm::dvec3(0, 0, -3.0), column + glm::dvec3(0, 0, 0.5), 9, 9, 5.0);
  s.extinctionScale = 0.7;
  FeatureSettings set;
  set.width = 9;
  set.supersamples = 1;
  set.cameraRaysPerVoxel = 0.0;  // exact per-node marches
  features::FrameFeatures out = computeFrameFeatures(s, 1, set, testContext());
  // The perspective ray grid (the presets' default) agrees in transmittance to the refinement
  // threshold (0.02) even on this worst case, a uniform medium with hard support edges.
  FeatureSettings grid = set;
  grid.cameraRaysPerVoxel = 2.0;
  const features::FrameFeatures approx = computeFrameFeatures(s, 1, grid, testContext());
  double worst = 0.0;
  for (std::size_t n = 0; n < out.nodes->cameraDepth.size(); ++n)
    worst = std::max(worst, std::abs(std::exp(-double(out.nodes->cameraDepth[n])) -
                                     std::exp(-double(approx.nodes->cameraDepth[n]))));
  INFO("ray grid vs exact camera transmittance at the nodes, max |ΔT| = " << worst);
  CHECK(worst < 0.02);
  CHECK(out.width == 9);
  CHECK(out.height == 9);
  CHECK(out.at("transmittance", 4, 4) == doctest::Approx(std::exp(-0.7)).epsilon(1e-5));
  // Camera optical depth at node (2,2,k): half a voxel of ramp plus k voxels.
  const auto& vol = *out.volume;
  const auto& tau = out.nodes->cameraDepth;
  for (int k : {0, 3, 9}) {
    INFO("node k = " << k);
    CHECK(tau[vol.index(2, 2, k)] == doctest::Approx(0.7 * h * (k + 0.5)).epsilon(1e-5));
  }
}

TEST_CASE("features: vacuum is exact (transmittance 1, every other channel 0)") {
  scene::VolumeFrame f;
  f.scalars[scene::channel::kDensity] = test::makeGrid({8, 8, 8}, 0.25, {-1.0, -1.0, -1.0}, 0.0f);
  scene::Scene s = test::makeVolumeScene(std::move(f), {0, -5, 0.2}, {0, 0, 0}, 16, 16);
  s.lights.push_back(scene::LightTrack(test::directionalLight({0, 1, -1}, {1, 1, 1}, 2.0)));
  s.lights.push_back(scene::LightTrack(test::ambientLight({0.1, 0.1, 0.1})));
  FeatureSettings set = test::truthSettings();
  set.width = 16;
  features::FrameFeatures out = computeFrameFeatures(s, 1, set, testContext());
  CHECK_FALSE(out.has("temperature"));
  for (const auto& [channel, values] : out.channels) {
    const std::string& name = channel;  // doctest's macros are lambdas: clang 14 cannot capture bindings
    float expected = name == "transmittance" ? 1.0f : 0.0f;
    std::size_t wrong = 0;
    for (float v : values) wrong += v == expected ? 0 : 1;
    INFO("channel " << name);
    CHECK(wrong == 0);
  }
}

TEST_CASE("features: extreme extinction and temperature give finite channels") {
  for (double scale : {1e-6, 1.0, 1e8}) {
    for (auto model : {scene::Medium::Emission::Planck, scene::Medium::Emission::CyclesBlackbody}) {
      scene::Scene s = ballScene(scale, "smooth", 24);
      scene::VolumeFrame f = s.volume->load(1, testContext());
      const scene::DenseGrid& d = f.scalars.at(scene::channel::kDensity);
      scene::DenseGrid temp = d;
      for (float& v : temp.data()) v = v > 0.0f ? 1e12f : 300.0f;
      f.scalars[scene::channel::kTemperature] = temp;
      s.medium.emission = model;
      s.medium.emissionChannel = scene::channel::kTemperature;
      s.medium.blackbodyScale = 1.0;
      s.medium.emissionScale = 1.0;
      FeatureSettings set = test::truthSettings();
      set.width = 24;
      features::FrameFeatures out = computeFrameFeatures(s, f, 1, set, testContext());
      INFO("extinction scale " << scale << " model " << int(model));
      REQUIRE(out.has("temperature"));
      requireFinite(out);
    }
  }
}

TEST_CASE("features: the two-lobe Henyey-Greenstein phase integrates to 1") {
  scene::Medium m;
  for (double g1 : {-0.9, -0.3, 0.0, 0.3, 0.9}) {
    m.g1 = g1;
    m.g2 = -0.5;
    for (double blend : {0.0, 0.4}) {
      m.gBlend = blend;
      // 2π ∫_{-1}^{1} ρ(μ) dμ by Simpson's rule.
      const int n = 20000;
      double sum = 0.0;
      for (int i = 0; i <= n; ++i) {
        double mu = -1.0 + 2.0 * i / n;
        double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
        sum += w * features::phaseTwoLobe(m, mu);
      }
      double integral = 2.0 * glm::pi<double>() * sum * (2.0 / n) / 3.0;
      INFO("g1 " << g1 << " blend " << blend);
      CHECK(integral == doctest::Approx(1.0).epsilon(1e-6));
    }
  }
}

TEST_CASE("features: thin-medium intensity scales linearly with extinction") {
  FeatureSettings set = test::truthSettings();
  set.width = 32;
  features::FrameFeatures a = computeFrameFeatures(ballScene(1e-4, "smooth", 32), 1, set, testContext());
  features::FrameFeatures b = computeFrameFeatures(ballScene(2e-4, "smooth", 32), 1, set, testContext());
  double sa = 0.0, sb = 0.0;
  for (const char* c : {"intensity_r", "intensity_g", "intensity_b"}) {
    const auto& x = a.channel(c);
    const auto& y = b.channel(c);
    for (std::size_t i = 0; i < x.size(); ++i) {
      sa += x[i];
      sb += y[i];
    }
  }
  REQUIRE(sa > 0.0);
  CHECK(sb / sa == doctest::Approx(2.0).epsilon(1e-3));
  CHECK(a.at("intensity_g", 16, 16) > 0.0f);
  CHECK(b.at("intensity_g", 16, 16) / a.at("intensity_g", 16, 16) == doctest::Approx(2.0).epsilon(1e-3));
}

TEST_CASE("features: a ball of huge extinction scatters like its lit surface") {
  // Sun from behind the camera, straight down the view axis along a node column: the limiting
  // surface point sees the light unshadowed, so single scattering tends to α·E·ρ(μ = −1).
  scene::Box3 domain;
  domain.lo = glm::dvec3(-1.0);
  domain.hi = glm::dvec3(1.0);
  scene::VolumeFrame f;
  f.scalars[scene::channel::kDensity] = scene::builtin::makeBallDensity(32, glm::dvec3(0.0), 0.6, "hard", domain);
  const scene::DenseGrid& d = f.scalars.at(scene::channel::kDensity);
  glm::dvec3 column = glm::dvec3(d.indexToWorld() * glm::dvec4(16, 16, 0, 1));
  column.z = 0.0;
  scene::Scene s = test::makeVolumeScene(std::move(f), column + glm::dvec3(0, 0, -4), column, 9, 9, 10.0);
  s.medium.albedo = glm::dvec3(0.8);
  s.medium.g1 = 0.0;
  const double sun = 2.0;
  s.lights.push_back(scene::LightTrack(test::directionalLight({0, 0, 1}, {1, 1, 1}, sun)));
  const double expected = 0.8 * sun / (4.0 * glm::pi<double>());
  FeatureSettings set;
  set.width = 9;
  set.supersamples = 1;
  for (double scale : {1e4, 1e6, 1e8}) {
    s.extinctionScale = scale;
    features::FrameFeatures out = computeFrameFeatures(s, 1, set, testContext());
    INFO("extinction scale " << scale);
    CHECK(out.at("intensity_r", 4, 4) == doctest::Approx(expected).epsilon(0.01));
    CHECK(out.at("transmittance", 4, 4) == 0.0f);
    CHECK(out.at("mean_free_path", 4, 4) < 1e-2f);
    CHECK(out.at("mask", 4, 4) == 1.0f);
  }
}

TEST_CASE("features: Cycles blackbody colour is about unit luminance and Planck is finite") {
  for (double t : {1000.0, 1500.0, 3000.0, 6500.0}) {
    glm::dvec3 c = features::cyclesBlackbodyColor(t);
    double lum = 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
    INFO("T " << t);
    CHECK(lum == doctest::Approx(1.0).epsilon(0.1));
  }
  CHECK(features::planckRadiance(602e-9, 0.0) == 0.0);
  CHECK(std::isfinite(features::planckRadiance(448e-9, 1e30)));
  CHECK(features::planckRadiance(602e-9, 3000.0) > features::planckRadiance(448e-9, 3000.0));
}

TEST_CASE("features: presets and settings validation") {
  CHECK(features::presetSettings("draft").supersamples == 1);
  CHECK(features::presetSettings("reference").stepVoxels < features::presetSettings("standard").stepVoxels);
  CHECK_THROWS_AS(features::presetSettings("ultra"), InputError);
  FeatureSettings bad;
  bad.stepVoxels = 0.0;
  CHECK_THROWS_AS(bad.validate(), InputError);
}

TEST_CASE("features: apparent temperature of a medium filling its lattice stays within its range") {
  // A uniform 500 K medium filling the whole lattice, seen at an angle through its border
  // faces, against a 300 K background: every pixel's apparent temperature is a convex mix.
  scene::VolumeFrame f;
  f.frame = 1;
  f.scalars[scene::channel::kDensity] = test::makeGrid({12, 12, 12}, 1.0 / 12.0, {-0.5, -0.5, -0.5}, 1.0f);
  f.scalars[scene::channel::kTemperature] = test::makeGrid({12, 12, 12}, 1.0 / 12.0, {-0.5, -0.5, -0.5}, 500.0f);
  scene::Scene s = test::makeVolumeScene(std::move(f), {2.2, -2.6, 1.7}, {0, 0, 0}, 48, 48);
  s.extinctionScale = 3.0;
  s.lights.push_back(scene::LightTrack(test::directionalLight({0.3, 0.4, -1.0}, {1, 1, 1}, 2.0)));
  FeatureSettings set = test::truthSettings();
  set.width = 48;
  const scene::VolumeFrame frame = s.volume->load(1, testContext());
  features::FrameFeatures out = computeFrameFeatures(s, frame, 1, set, testContext());
  requireFinite(out);
  float lo = 1e30f, hi = -1e30f;
  for (float t : out.channel("temperature")) {
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  INFO("apparent temperature range " << lo << " … " << hi);
  CHECK(lo >= 300.0f - 1e-3f);
  CHECK(hi <= 500.0f + 1e-3f);
  CHECK(hi > 400.0f);  // the medium is seen
}

TEST_CASE("features: a reduced render scale gives full-size channels close to the full render") {
  const scene::Scene s = ballScene(5.0, "smooth", 96);
  FeatureSettings full = features::presetSettings("draft");
  full.width = 96;
  FeatureSettings half = full;
  half.renderScale = 0.5;
  const features::FrameFeatures a = computeFrameFeatures(s, 1, full, testContext());
  const features::FrameFeatures b = computeFrameFeatures(s, 1, half, testContext());
  requireFinite(b);
  REQUIRE(b.width == 96);
  REQUIRE(b.height == 96);
  REQUIRE(b.channels.size() == a.channels.size());
  for (float m : b.channel("mask")) REQUIRE((m == 0.0f || m == 1.0f));
  for (const char* name : {"intensity_r", "transmittance", "apparent_normal_x", "intensity_l_gradient"}) {
    const auto& x = a.channel(name);
    const auto& y = b.channel(name);
    double num = 0.0, den = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i)
      if (a.channel("mask")[i] > 0.5f) {
        num += (double(x[i]) - y[i]) * (double(x[i]) - y[i]);
        den += double(x[i]) * x[i];
      }
    const double rel = std::sqrt(num / std::max(den, 1e-30));
    INFO(std::string(name) << ": relative L2 of the half-scale render " << rel);
    CHECK(rel < (std::string(name) == "intensity_l_gradient" ? 0.25 : 0.05));
  }
}
