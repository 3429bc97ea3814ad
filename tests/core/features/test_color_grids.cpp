/// Colour grids as Cycles reads them (issue 15, items 1 and 2). A Mantaflow cache holds
/// color_r/g/b ≈ density × smoke colour in half floats, whether or not the material reads them:
///  - a material that does not read them (scene::Medium::albedoFromColorGrids off, a Blender
///    export without a colour attribute) gives exactly the constant albedo's picture, however
///    the grids are rounded;
///  - one that reads them gets Cycles' albedo interp(c·ρ) / interp(ρ): a colour grid equal to the
///    constant albedo wherever there is density (and 0 outside, as Mantaflow writes it) gives
///    that constant albedo's picture — no dark rim where the density falls to 0 between nodes.
#include <doctest/doctest.h>

#include <cmath>

#include <optional>

#include "features/frame_features.h"
#include "feature_checks.h"
#include "features_test_scenes.h"
#include "scene/builtin/builtin_scenes.h"
#include "support/test_support.h"

using namespace plume;

namespace {

/// `v` rounded to a half float's 11 significant bits.
float roundToHalf(float v) {
  int e = 0;
  const float m = std::frexp(v, &e);
  return std::ldexp(std::round(m * 2048.0f) / 2048.0f, e);
}

scene::DenseGrid ballDensity() {
  scene::Box3 domain;
  domain.lo = glm::dvec3(-1.0);
  domain.hi = glm::dvec3(1.0);
  return scene::builtin::makeBallDensity(24, glm::dvec3(0.0), 0.6, "smooth", domain);
}

/// The lit scene around a frame: a sun and a world light, albedo 0.8.
scene::Scene litScene(scene::VolumeFrame f) {
  scene::Scene s = test::makeVolumeScene(std::move(f), {0.3, -4.0, 0.5}, {0, 0, 0}, 48, 48);
  s.extinctionScale = 4.0;
  s.medium.albedo = glm::dvec3(0.8);
  s.medium.g1 = 0.3;
  s.lights.push_back(scene::LightTrack(test::directionalLight({0.5, 0.6, -0.6}, {1.0, 0.9, 0.8}, 3.0)));
  s.lights.push_back(scene::LightTrack(test::ambientLight({0.05, 0.06, 0.08})));
  return s;
}

const char* const kColorNames[3] = {scene::channel::kColorR, scene::channel::kColorG, scene::channel::kColorB};

/// A smooth ball of smoke on a 24³ lattice, with colour grids as Mantaflow writes them —
/// density × colour, optionally rounded to half floats (so a colour can exceed the density).
scene::Scene smokeBall(std::optional<glm::vec3> smokeColor, bool halfRounding) {
  scene::VolumeFrame f;
  scene::DenseGrid density = ballDensity();
  if (smokeColor)
    for (int c = 0; c < 3; ++c) {
      scene::DenseGrid g = density;
      for (float& v : g.data()) v = halfRounding ? roundToHalf(v * (*smokeColor)[c] * 1.0007f) : v * (*smokeColor)[c];
      f.scalars[kColorNames[c]] = std::move(g);
    }
  f.scalars[scene::channel::kDensity] = std::move(density);
  return litScene(std::move(f));
}

/// Largest difference of the intensity channels relative to the brightest pixel.
double intensityDifference(const features::FrameFeatures& a, const features::FrameFeatures& b) {
  double worst = 0.0, peak = 0.0;
  for (const char* c : {"intensity_r", "intensity_g", "intensity_b"})
    for (std::size_t i = 0; i < a.channel(c).size(); ++i) {
      worst = std::max(worst, std::abs(double(a.channel(c)[i]) - double(b.channel(c)[i])));
      peak = std::max(peak, double(b.channel(c)[i]));
    }
  return worst / peak;
}

features::FrameFeatures render(const scene::Scene& s) {
  features::FeatureSettings set = features::presetSettings("standard");
  set.width = set.height = 48;
  return features::computeFrameFeatures(s, 1, set, test::testContext());
}

}  // namespace

TEST_CASE("colour grids the material does not read leave the constant albedo's picture") {
  const features::FrameFeatures plain = render(smokeBall(std::nullopt, false));
  // A rounded, density-weighted cache of a dark blue smoke: ignored by a constant material.
  scene::Scene s = smokeBall(glm::vec3(0.1f, 0.2f, 0.9f), true);
  CHECK_FALSE(s.medium.albedoFromColorGrids);
  CHECK(intensityDifference(render(s), plain) == 0.0);
  // Read, they change the picture (the test can tell).
  s.medium.albedoFromColorGrids = true;
  CHECK(intensityDifference(render(s), plain) > 0.1);
}

TEST_CASE("a material that reads the colour grids gets interp(c·rho) / interp(rho), Cycles' albedo") {
  const features::FrameFeatures plain = render(smokeBall(std::nullopt, false));
  // c = albedo wherever there is density, 0 where there is none (Mantaflow's c = ρ·colour would
  // also fall off: here the colour is made constant to isolate the interpolation). Between a
  // node with density and one without, plain interpolation of c would halve the albedo at the
  // rim; Cycles' weighting by density keeps it.
  scene::VolumeFrame f;
  scene::DenseGrid density = ballDensity();
  for (const char* name : kColorNames) {
    scene::DenseGrid g = density;
    for (float& v : g.data()) v = v > 0.0f ? 0.8f : 0.0f;
    f.scalars[name] = std::move(g);
  }
  f.scalars[scene::channel::kDensity] = std::move(density);
  scene::Scene colored = litScene(std::move(f));
  colored.medium.albedoFromColorGrids = true;
  CHECK(intensityDifference(render(colored), plain) < 1e-5);
}
