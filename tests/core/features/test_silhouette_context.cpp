/// The silhouette context margin (FeatureSettings::silhouetteContext, spec §4.4/§5.9): a medium
/// cut by the frame edge gets the same distance from silhouettes near that edge as a render
/// with twice the field of view (same angular pixel density) cropped to the frame, where the
/// frame-only computation (context 1) puts a false silhouette along the edge.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "feature_checks.h"
#include "features/frame_features.h"
#include "features/image_ops.h"
#include "features_test_scenes.h"
#include "scene/builtin/builtin_scenes.h"

using namespace plume;
using plume::features::computeFrameFeatures;
using plume::features::FeatureSettings;
using plume::test::testContext;

namespace {

/// A smooth ball of radius 0.5 at the origin (32³ lattice over [-1, 1]³) seen from (0, −4, 0)
/// aimed at (0.6, 0, 0): the ball straddles the left edge of a 20° frame and lies inside the
/// frame of twice its image-plane extent.
scene::Scene ballScene(int width, double fovDeg) {
  scene::Box3 domain;
  domain.lo = glm::dvec3(-1.0);
  domain.hi = glm::dvec3(1.0);
  scene::VolumeFrame f;
  f.scalars[scene::channel::kDensity] = scene::builtin::makeBallDensity(32, glm::dvec3(0.0), 0.5, "smooth", domain);
  scene::Scene s = test::makeVolumeScene(std::move(f), {0, -4, 0}, {0.6, 0, 0}, width, width, fovDeg);
  s.extinctionScale = 8.0;
  return s;
}

struct EdgeDifference {
  double maxPixels = 0.0;   ///< largest |ξ − ξ_ref| over the compared pixels, in frame pixels
  double meanPixels = 0.0;  ///< mean of the same
  std::size_t pixels = 0;
};

/// ξ of `f` against the reference (fractions of the frame width) in the columns [0, columns)
/// where the medium is seen.
EdgeDifference edgeDifference(const features::FrameFeatures& f, const std::vector<float>& reference, int columns) {
  EdgeDifference e;
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < columns; ++x) {
      if (f.at("transmittance", x, y) > 0.99f) continue;
      const double d = std::abs(double(f.at("silhouette_distance", x, y)) - reference[std::size_t(y) * f.width + x]);
      e.maxPixels = std::max(e.maxPixels, d * f.width);
      e.meanPixels += d * f.width;
      ++e.pixels;
    }
  if (e.pixels > 0) e.meanPixels /= double(e.pixels);
  return e;
}

}  // namespace

TEST_CASE("features: the silhouette context sees the medium beyond the frame edge like a wider render") {
  RunContext ctx = testContext();
  const int width = 64;
  const double fov = 20.0;
  // Reference: twice the image-plane extent and twice the pixels, no context of its own (the
  // ball lies inside it), cropped to the centre and converted to fractions of the frame width.
  const double wideFov =
      2.0 * std::atan(2.0 * std::tan(0.5 * fov * std::numbers::pi / 180.0)) * 180.0 / std::numbers::pi;
  FeatureSettings wideSet = test::truthSettings();
  wideSet.width = 2 * width;
  wideSet.silhouetteContext = 1.0;
  const features::FrameFeatures wide = computeFrameFeatures(ballScene(2 * width, wideFov), 1, wideSet, ctx);
  test::checkChannelsFinite(wide);
  // The wide frame's border is vacuum, so its own (vacuum) padding is exact.
  for (int x = 0; x < wide.width; ++x) {
    CHECK(wide.at("transmittance", x, 0) > 0.999f);
    CHECK(wide.at("transmittance", x, wide.height - 1) > 0.999f);
  }
  for (int y = 0; y < wide.height; ++y) {
    CHECK(wide.at("transmittance", 0, y) > 0.999f);
    CHECK(wide.at("transmittance", wide.width - 1, y) > 0.999f);
  }
  std::vector<float> reference =
      features::cropCentre(wide.channel("silhouette_distance"), wide.width, wide.height, width, width);
  for (float& v : reference) v *= 2.0f;

  const scene::Scene frame = ballScene(width, fov);
  auto run = [&](double context, int pitch) {
    FeatureSettings set = test::truthSettings();
    set.width = width;
    set.silhouetteContext = context;
    set.silhouetteContextPitch = pitch;
    features::FrameFeatures f = computeFrameFeatures(frame, 1, set, ctx);
    test::checkChannelsFinite(f);
    return f;
  };
  const features::FrameFeatures exact = run(2.0, 1), coarse = run(2.0, 2), none = run(1.0, 1);
  // The frame is the wide render's centre: same transmittance there.
  const std::vector<float> wideT =
      features::cropCentre(wide.channel("transmittance"), wide.width, wide.height, width, width);
  double maxT = 0.0;
  for (std::size_t p = 0; p < wideT.size(); ++p)
    maxT = std::max(maxT, std::abs(double(wideT[p]) - exact.channel("transmittance")[p]));
  CHECK(maxT < 1e-5);

  const int columns = 8;  // near the left edge, where the ball is cut
  const EdgeDifference de = edgeDifference(exact, reference, columns);
  const EdgeDifference dc = edgeDifference(coarse, reference, columns);
  const EdgeDifference dn = edgeDifference(none, reference, columns);
  std::printf(
      "\nsilhouette context, %d px frame, %zu px in the %d edge columns: |ξ − ξ_wide| max / mean (px):\n"
      "  context 2 pitch 1 %.4f / %.4f, context 2 pitch 2 %.4f / %.4f, context 1 (vacuum) %.3f / %.3f\n",
      width, de.pixels, columns, de.maxPixels, de.meanPixels, dc.maxPixels, dc.meanPixels, dn.maxPixels, dn.meanPixels);
  REQUIRE(de.pixels > 100);
  CHECK(de.maxPixels < 0.01);
  CHECK(dc.maxPixels < 0.5);
  CHECK(dc.meanPixels < 0.1);
  CHECK(dn.maxPixels > 3.0);  // without the context the frame edge is a silhouette
  // At the edge column inside the medium, the frame-only distance is cut short by the false
  // silhouette; with the context it is positive and larger.
  for (int y = 0; y < width; ++y)
    if (exact.at("transmittance", 0, y) < 0.5f) {
      CHECK(exact.at("silhouette_distance", 0, y) > 0.0f);
      CHECK(exact.at("silhouette_distance", 0, y) > none.at("silhouette_distance", 0, y));
    }
}
