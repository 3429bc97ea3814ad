/// Controlled fluctuations (core/learn/relocation.h): the magnitude falls with the distance to
/// the nearest exemplar as the released code's Gaussian (or eq. 23 when asked), displacements are
/// bounded by it, smooth, repeatable, and absent at zero magnitude.
#include <doctest/doctest.h>

#include <cmath>

#include "learn/relocation.h"
#include "util/error.h"

using namespace plume;
using namespace plume::learn;

namespace {

FeatureStack stack(int W, int H) {
  FeatureStack s;
  s.width = W;
  s.height = H;
  s.featureNames = {"intensity_l", "mean_free_path"};
  s.values.assign(std::size_t(W) * H * 2, 0.0f);
  return s;
}

}  // namespace

TEST_CASE("relocation magnitude falls with the distance to the nearest exemplar") {
  RelocationSettings s;
  const std::vector<int> ex = {30, 90};
  CHECK(relocationMagnitude(30, ex, s) == doctest::Approx(0.04));
  CHECK(relocationMagnitude(38, ex, s) == doctest::Approx(0.04 * std::exp(-0.5)));
  CHECK(relocationMagnitude(82, ex, s) == doctest::Approx(0.04 * std::exp(-0.5)));  // nearest is 90
  CHECK(relocationMagnitude(60, ex, s) < 1e-4);
  CHECK(relocationMagnitude(60, {}, s) == 0.0);
  s.paperFalloff = true;  // eq. 23 with Δ in seconds at 24 fps
  CHECK(relocationMagnitude(54, ex, s) == doctest::Approx(0.04 * std::exp(-8.0)));
  s.enabled = false;
  CHECK(relocationMagnitude(30, ex, s) == 0.0);
  s = {};
  s.rMax = -1.0;
  CHECK_THROWS_AS(relocationMagnitude(30, ex, s), InputError);
}

TEST_CASE("displacements are bounded by the magnitude, smooth and repeatable, per feature") {
  const int W = 96, H = 64;
  const FeatureStack st = stack(W, H);
  RelocationSettings s;
  const double r = 0.04;
  const Relocation a = makeRelocation(st, {"intensity_l"}, 30, r, s);
  const Relocation b = makeRelocation(st, {"intensity_l"}, 30, r, s);
  REQUIRE(a.source.size() == 2);
  CHECK(a.source[1].empty());  // only the named features move
  REQUIRE(a.source[0].size() == std::size_t(W) * H);
  CHECK(a.source[0] == b.source[0]);
  double worst = 0.0, jumps = 0.0, moved = 0.0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::size_t i = std::size_t(y) * W + x;
      const int sx = a.source[0][i] % W, sy = a.source[0][i] / W;
      const double d = std::hypot(sx - x, sy - y);
      worst = std::max(worst, d);
      moved += d > 0.5;
      if (x > 0) {
        const int px = a.source[0][i - 1] % W, py = a.source[0][i - 1] / W;
        jumps += std::hypot((sx - x) - (px - (x - 1)), (sy - y) - (py - y)) > 2.0;
      }
    }
  CHECK(worst <= r * W + 1.5);
  CHECK(moved > 0.3 * W * H);  // it does displace
  // and smoothly, except along the lines where the direction noise (n₁ − ½, n₂ − ½) passes through 0
  // and its normalisation turns abruptly (the released code's construction): measured 3 %.
  CHECK(jumps < 0.05 * W * H);
  CHECK(makeRelocation(st, {"intensity_l"}, 30, 0.0, s).source[0].empty());
}
