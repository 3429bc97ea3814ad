/// The packing rule (strokes/footprint.h; issue 16): solid elliptical footprints covering what the
/// released textures cover, a count of strokes that follows the footprint's area, and a look of
/// the brush that does not change the packing.
#include <doctest/doctest.h>

#include <cmath>

#include <glm/gtc/constants.hpp>

#include "strokes/footprint.h"
#include "strokes_test_support.h"
#include "support/test_support.h"

using namespace plume;
using namespace plume::strokes;
using namespace plume::strokes::test;

namespace {

StrokeBrushes footprints(const StrokeSettings& s, BrushAtlas look = {}) {
  return {ellipseFootprint({s.footprintAcross, s.footprintAlong}),
          ellipseFootprint({s.occupancyAcross, s.occupancyAlong}), std::move(look)};
}

/// Strokes of the first frame of the swirl (a disc of radius 0.4 on a 256² canvas).
std::int64_t firstFrameStrokes(const StrokeSettings& s, BrushAtlas look = {}) {
  StrokeState state;
  const StrokeFields fields = swirlFields(128, 0.5);
  return generateStrokes(state, 0, fields, footprints(s, std::move(look)), {256, 256}, s, RunContext{}).stats.strokes;
}

}  // namespace

TEST_CASE("the footprints are solid ellipses covering the released textures' 58 % and 33 %") {
  const StrokeSettings s;
  const BrushAtlas full = ellipseFootprint({s.footprintAcross, s.footprintAlong});
  const BrushAtlas shrunk = ellipseFootprint({s.occupancyAcross, s.occupancyAlong});
  const double quarterPi = 0.25 * glm::pi<double>();
  CHECK(footprintCoverage(full) == doctest::Approx(quarterPi * 0.77 * 0.98).epsilon(0.01));  // 0.593
  CHECK(footprintCoverage(shrunk) == doctest::Approx(quarterPi * 0.52 * 0.83).epsilon(0.01));  // 0.339
  // No gaps: every texel inside the ellipse is at alpha ≥ ½, every texel outside below it.
  int wrong = 0;
  for (int y = 0; y < shrunk.height; ++y)
    for (int x = 0; x < shrunk.width; ++x) {
      const double u = ((x + 0.5) / shrunk.width - 0.5) / (0.5 * 0.83), v = ((y + 0.5) / shrunk.height - 0.5) / (0.5 * 0.52);
      const bool inside = u * u + v * v < 0.97, outside = u * u + v * v > 1.03;
      const float a = shrunk.alpha[std::size_t(y) * shrunk.width + x];
      wrong += (inside && a < 0.5f) || (outside && a >= 0.5f);
    }
  CHECK(wrong == 0);
  // One tile serves any variant and length level.
  CHECK(shrunk.sample(3, 2, 0.5f, 0.5f) == 1.0f);
}

TEST_CASE("the look of the brush does not change the packing") {
  StrokeSettings s;
  const std::int64_t plain = firstFrameStrokes(s);
  const std::int64_t ragged = firstFrameStrokes(s, blobBrush(0.5f, 0.3f));  // a much smaller look
  const std::int64_t solid = firstFrameStrokes(s, solidBrush());
  MESSAGE("strokes: no look ", plain, ", small ragged look ", ragged, ", solid look ", solid);
  CHECK(plain > 50);
  CHECK(ragged == plain);
  // The look's tile aspect picks each stroke's length level only; with one level it changes nothing.
  CHECK(solid == plain);
}

TEST_CASE("the count of strokes goes as the inverse of the new-stroke footprint's area") {
  StrokeSettings s;
  const std::int64_t base = firstFrameStrokes(s);
  StrokeSettings half = s;  // half the area: across and along × 1/√2
  half.occupancyAcross = s.occupancyAcross / std::sqrt(2.0);
  half.occupancyAlong = s.occupancyAlong / std::sqrt(2.0);
  const std::int64_t denser = firstFrameStrokes(half);
  StrokeSettings wide = s;  // the full footprint's area for new strokes too
  wide.occupancyAcross = s.footprintAcross;
  wide.occupancyAlong = s.footprintAlong;
  const std::int64_t sparser = firstFrameStrokes(wide);
  MESSAGE("strokes: released footprints ", base, ", half the new-stroke area ", denser, ", the full area ", sparser);
  // Measured 1.81 and 0.43 (area ratios 2 and 0.57: larger footprints also overlap less).
  CHECK(double(denser) / double(base) > 1.6);
  CHECK(double(denser) / double(base) < 2.4);
  CHECK(double(sparser) / double(base) > 0.35);
  CHECK(double(sparser) / double(base) < 0.65);
}

TEST_CASE("footprint settings out of range name their key") {
  StrokeSettings s;
  s.occupancyAcross = 0.0;
  CHECK_THROWS_WITH_AS(s.validate(), doctest::Contains("occupancy_across"), InputError);
  s = {};
  s.footprintAlong = 1.5;
  CHECK_THROWS_WITH_AS(s.validate(), doctest::Contains("footprint_along"), InputError);
}
