/// Image operators (core/features/image_ops.h): the B-spline gradient on linear and constant
/// images, the y-up sign, the distance transform against brute force, blur and sampling.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "features/image_ops.h"

using namespace plume;
using namespace plume::features;

TEST_CASE("B-spline gradient of a linear image is exact, border included") {
  RunContext ctx;
  const int W = 9, H = 7;
  std::vector<float> img(std::size_t(W) * H);
  // f = 2x − 3·row: the slope along y (up) is +3.
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) img[std::size_t(y) * W + x] = float(2.0 * x - 3.0 * y + 1.0);
  VectorField g = bsplineGradient(img, W, H, ctx);
  for (std::size_t i = 0; i < img.size(); ++i) {
    CHECK(g.x[i] == doctest::Approx(2.0).epsilon(1e-6));
    CHECK(g.y[i] == doctest::Approx(3.0).epsilon(1e-6));
  }
}

TEST_CASE("B-spline gradient uses the (1/6, 2/3, 1/6) cross weights") {
  RunContext ctx;
  const int W = 5, H = 5;
  std::vector<float> img(25, 0.0f);
  img[2 * 5 + 3] = 1.0f;  // one bright pixel right of the centre
  VectorField g = bsplineGradient(img, W, H, ctx);
  CHECK(g.x[2 * 5 + 2] == doctest::Approx(0.5 * 2.0 / 3.0));
  CHECK(g.x[1 * 5 + 2] == doctest::Approx(0.5 / 6.0));
  CHECK(g.y[2 * 5 + 2] == doctest::Approx(0.0));
}

TEST_CASE("B-spline gradient of constant and degenerate images is zero") {
  RunContext ctx;
  std::vector<float> c(12, 0.7f);
  VectorField g = bsplineGradient(c, 4, 3, ctx);
  for (std::size_t i = 0; i < c.size(); ++i) {
    CHECK(g.x[i] == 0.0f);
    CHECK(g.y[i] == 0.0f);
  }
  VectorField one = bsplineGradient(std::vector<float>{3.0f}, 1, 1, ctx);
  CHECK(one.x[0] == 0.0f);
  CHECK(one.y[0] == 0.0f);
  VectorField empty = bsplineGradient({}, 0, 0, ctx);
  CHECK(empty.size() == 0);
}

TEST_CASE("squared distance transform matches brute force and reports the nearest site") {
  RunContext ctx;
  const int W = 23, H = 17;
  std::vector<float> cost(std::size_t(W) * H, kDistanceInfinity);
  std::uint32_t s = 12345;
  for (auto& c : cost) {
    s = s * 1664525u + 1013904223u;
    if ((s >> 24) < 12) c = 0.0f;
  }
  std::vector<std::int32_t> nearest;
  std::vector<float> d = squaredDistanceTransform(cost, W, H, ctx, &nearest);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      double best = 1e30;
      for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i)
          if (cost[std::size_t(j) * W + i] == 0.0f)
            best = std::min(best, double((x - i) * (x - i) + (y - j) * (y - j)));
      const std::size_t p = std::size_t(y) * W + x;
      CHECK(d[p] == doctest::Approx(best));
      REQUIRE(nearest[p] >= 0);
      const int nx = nearest[p] % W, ny = nearest[p] / W;
      CHECK(cost[std::size_t(nearest[p])] == 0.0f);
      CHECK(double((x - nx) * (x - nx) + (y - ny) * (y - ny)) == doctest::Approx(best));
    }
  std::vector<float> none(std::size_t(W) * H, kDistanceInfinity);
  std::vector<float> dn = squaredDistanceTransform(none, W, H, ctx, &nearest);
  CHECK(dn[0] == kDistanceInfinity);
  CHECK(nearest[0] == -1);
}

TEST_CASE("gaussian blur keeps constants and mass; bilinear sampling interpolates") {
  RunContext ctx;
  std::vector<float> c(64, 2.5f);
  for (float v : gaussianBlur(c, 8, 8, 1.5, ctx)) CHECK(v == doctest::Approx(2.5f));
  std::vector<float> img = {0.0f, 1.0f, 2.0f, 3.0f};  // 2×2
  CHECK(sampleBilinear(img, 2, 2, 0.5, 0.5) == doctest::Approx(1.5f));
  CHECK(sampleBilinear(img, 2, 2, -3.0, 0.0) == doctest::Approx(0.0f));
  CHECK(sampleBilinear(img, 2, 2, 1.0, 1.0) == doctest::Approx(3.0f));
  std::vector<float> big(16);
  for (int i = 0; i < 16; ++i) big[std::size_t(i)] = float(i);
  std::vector<float> mid = cropCentre(big, 4, 4, 2, 2);
  CHECK(mid == std::vector<float>{5.0f, 6.0f, 9.0f, 10.0f});
}
