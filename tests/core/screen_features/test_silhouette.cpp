/// Distance from silhouettes (eq. 17, core/features/silhouette.h): the sharp-disc truth, the
/// quadrature, fast against reference on soft fields, convergence in K, the context crop and
/// degenerate images.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "features/silhouette.h"
#include "util/error.h"

using namespace plume;
using namespace plume::features;

namespace {

/// T = 0 at pixel centres within radius r of (cx, cy), 1 elsewhere.
std::vector<float> sharpDisc(int n, double cx, double cy, double r) {
  std::vector<float> t(std::size_t(n) * n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) t[std::size_t(y) * n + x] = std::hypot(x - cx, y - cy) < r ? 0.0f : 1.0f;
  return t;
}

/// Two overlapping Gaussian blobs of optical depth (a soft, non-convex medium).
std::vector<float> softBlobs(int n) {
  std::vector<float> t(std::size_t(n) * n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      double u = (x + 0.5) / n, v = (y + 0.5) / n;
      double a = (u - 0.38) * (u - 0.38) + (v - 0.45) * (v - 0.45);
      double b = (u - 0.64) * (u - 0.64) + (v - 0.58) * (v - 0.58);
      double tau = 4.0 * std::exp(-a / (2 * 0.09 * 0.09)) + 2.5 * std::exp(-b / (2 * 0.07 * 0.07));
      t[std::size_t(y) * n + x] = float(std::exp(-tau));
    }
  return t;
}

}  // namespace

TEST_CASE("threshold distribution: CDF, quantile and quadrature") {
  SilhouetteSettings s;
  CHECK(thresholdCdf(s, 0.0) == 0.0);
  CHECK(thresholdCdf(s, 1.0) == 1.0);
  for (double t : {0.01, 0.3, 0.5, 0.9, 0.999})
    CHECK(thresholdCdf(s, thresholdQuantile(s, t)) == doctest::Approx(t).epsilon(1e-12));
  // Median of N(0.9, 0.2²) truncated to [0, 1] lies below 0.9.
  CHECK(thresholdQuantile(s, 0.5) < 0.9);
  std::vector<double> x, w;
  gaussLegendre(7, x, w);
  double m12 = 0.0, sum = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sum += w[i];
    m12 += w[i] * std::pow(x[i], 12);
  }
  CHECK(sum == doctest::Approx(2.0));
  CHECK(m12 == doctest::Approx(2.0 / 13.0));
  for (double tmin : {0.0, 0.4, 0.95}) {
    ThresholdQuadrature q = thresholdQuadrature(s, tmin);
    double total = 0.0;
    for (std::size_t k = 0; k < q.eta.size(); ++k) {
      CHECK(q.eta[k] >= tmin);
      CHECK(q.eta[k] < 1.0);
      total += q.weight[k];
    }
    CHECK(total == doctest::Approx(1.0 - thresholdCdf(s, tmin)));
  }
  CHECK(thresholdQuadrature(s, 1.0).eta.empty());
  SilhouetteSettings bad;
  bad.thresholds = 0;
  CHECK_THROWS_AS(bad.validate(), InputError);
}

TEST_CASE("sharp disc: signed distance r − |x| within a pixel, fast and reference") {
  RunContext ctx;
  const int n = 96;
  const double cx = 47.3, cy = 48.6, r = 30.0;
  std::vector<float> t = sharpDisc(n, cx, cy, r);
  SilhouetteSettings s;
  std::vector<float> fast = silhouetteDistance(t, n, n, s, ctx);
  std::vector<float> ref = silhouetteDistanceReference(t, n, n, s, 64, ctx);
  double worstFast = 0.0, worstRef = 0.0;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const double truth = r - std::hypot(x - cx, y - cy);
      const std::size_t p = std::size_t(y) * n + x;
      worstFast = std::max(worstFast, std::abs(fast[p] * n - truth));
      worstRef = std::max(worstRef, std::abs(ref[p] * n - truth));
      CHECK(std::isfinite(fast[p]));
      if (truth > 1.0) CHECK(fast[p] > 0.0f);
      if (truth < -1.0) CHECK(fast[p] < 0.0f);
    }
  CHECK(worstFast < 1.0);
  CHECK(worstRef < 1.0);
}

TEST_CASE("per-threshold sub-pixel level set of a linear ramp") {
  RunContext ctx;
  const int W = 40, H = 8;
  std::vector<float> t(std::size_t(W) * H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) t[std::size_t(y) * W + x] = float(x) / 50.0f;  // T = 0.5 at x = 25
  std::vector<float> d = signedDistanceToLevel(t, W, H, 0.5, ctx);
  // Row 4 is 4 pixels from the vacuum padding above and below; look where the ramp is closer.
  for (int x = 22; x <= 28; ++x) CHECK(d[std::size_t(4) * W + x] == doctest::Approx(25.0 - x).epsilon(1e-5));
}

TEST_CASE("fast method matches the reference on soft blobs and converges in K") {
  RunContext ctx;
  const int n = 128;
  std::vector<float> t = softBlobs(n);
  SilhouetteSettings s;
  std::vector<float> ref = silhouetteDistanceReference(t, n, n, s, 256, ctx);
  s.thresholds = 128;
  std::vector<float> fine = silhouetteDistance(t, n, n, s, ctx);
  s.thresholds = 16;
  std::vector<float> fast = silhouetteDistance(t, n, n, s, ctx);
  features::SilhouetteError e = features::silhouetteError(fast, ref, t, n);
  MESSAGE("K=16 vs reference: relL2 " << e.relL2 << ", max " << e.maxPixels << " px");
  CHECK(e.relL2 < 0.03);
  CHECK(e.maxPixels < 1.0);
  s.thresholds = 2;
  const double coarse = features::silhouetteError(silhouetteDistance(t, n, n, s, ctx), fine, t, n).relL2;
  s.thresholds = 16;
  const double medium = features::silhouetteError(fast, fine, t, n).relL2;
  MESSAGE("self-convergence relL2: K=2 " << coarse << ", K=16 " << medium);
  CHECK(medium < 0.25 * coarse);
}

TEST_CASE("the context image lets the medium outside the frame count") {
  RunContext ctx;
  const int cw = 64, fw = 32;
  std::vector<float> ctxT(std::size_t(cw) * cw, 1.0f);
  for (int y = 0; y < cw; ++y)
    for (int x = 0; x < 40; ++x) ctxT[std::size_t(y) * cw + x] = 0.0f;  // medium left of context x = 40
  SilhouetteSettings s;
  std::vector<float> inFrame = silhouetteDistanceInFrame(ctxT, cw, cw, fw, fw, s, ctx);
  REQUIRE(inFrame.size() == std::size_t(fw) * fw);
  // Frame pixel (8, 16) is context pixel (24, 32). The level set {T = η} crosses the edge
  // from x = 39 (T = 0) to 40 (T = 1) at 39 + η, so the distance is 15 + E[η] = 15.798 px
  // (E[η] = 0.798 for the truncated Gaussian); the context's own vacuum border is farther.
  CHECK(inFrame[std::size_t(16) * fw + 8] * fw == doctest::Approx(15.798).epsilon(0.003));
  // Without the context the frame border (vacuum beyond it) is the nearer silhouette: 8 + E[η].
  std::vector<float> alone(std::size_t(fw) * fw);
  for (int y = 0; y < fw; ++y)
    for (int x = 0; x < fw; ++x) alone[std::size_t(y) * fw + x] = ctxT[std::size_t(y + 16) * cw + x + 16];
  std::vector<float> a = silhouetteDistance(alone, fw, fw, s, ctx);
  CHECK(a[std::size_t(16) * fw + 8] * fw == doctest::Approx(8.798).epsilon(0.003));
  CHECK_THROWS_AS(silhouetteDistanceInFrame(ctxT, cw, cw, 80, 10, s, ctx), InputError);
}

TEST_CASE("the context's frame window equals the full context field cropped; a vacuum margin is the frame alone") {
  RunContext ctx;
  const int cw = 96, ch = 80, fw = 48, fh = 40;
  const std::vector<float> blobs = softBlobs(cw);  // soft medium crossing the frame's edges
  std::vector<float> ctxT(std::size_t(cw) * ch);
  for (int y = 0; y < ch; ++y)
    for (int x = 0; x < cw; ++x) ctxT[std::size_t(y) * cw + x] = blobs[std::size_t(y + 8) * cw + x];
  SilhouetteSettings s;
  s.thresholds = 8;
  const std::vector<float> window = silhouetteDistanceInFrame(ctxT, cw, ch, fw, fh, s, ctx);
  const std::vector<float> full = silhouetteDistance(ctxT, cw, ch, s, ctx, double(fw));
  const int ox = (cw - fw) / 2, oy = (ch - fh) / 2;
  REQUIRE(window.size() == std::size_t(fw) * fh);
  std::size_t mismatches = 0;
  for (int y = 0; y < fh; ++y)
    for (int x = 0; x < fw; ++x)
      mismatches += window[std::size_t(y) * fw + x] == full[std::size_t(y + oy) * cw + x + ox] ? 0 : 1;
  CHECK(mismatches == 0);
  // Vacuum margin (T = 1 exactly): the frame's own vacuum padding gives the same field.
  std::vector<float> frame(std::size_t(fw) * fh), vacuum(std::size_t(cw) * ch, 1.0f);
  for (int y = 0; y < fh; ++y)
    for (int x = 0; x < fw; ++x) {
      const float v = 0.5f + 0.5f * float(std::hypot(x - 20.0, y - 18.0) / 30.0);  // reaches the frame edge
      frame[std::size_t(y) * fw + x] = std::min(v, 1.0f);
      vacuum[std::size_t(y + oy) * cw + x + ox] = frame[std::size_t(y) * fw + x];
    }
  const std::vector<float> alone = silhouetteDistance(frame, fw, fh, s, ctx);
  const std::vector<float> viaContext = silhouetteDistanceInFrame(vacuum, cw, ch, fw, fh, s, ctx);
  // The windowed context path (no short cut) agrees too, with a margin just below 1.
  std::vector<float> nearlyVacuum = vacuum;
  nearlyVacuum[0] = 0.9999f;
  const std::vector<float> windowed = silhouetteDistanceInFrame(nearlyVacuum, cw, ch, fw, fh, s, ctx);
  double worst = 0.0, worstWindowed = 0.0;
  for (std::size_t i = 0; i < alone.size(); ++i) {
    worst = std::max(worst, double(std::abs(alone[i] - viaContext[i])));
    worstWindowed = std::max(worstWindowed, double(std::abs(alone[i] - windowed[i])) * fw);
  }
  CHECK(worst == 0.0);
  CHECK(worstWindowed < 1e-3);  // pixels
}

TEST_CASE("vacuum, constant and tiny images give finite fields") {
  RunContext ctx;
  SilhouetteSettings s;
  std::vector<float> vacuum(100, 1.0f);
  for (float v : silhouetteDistance(vacuum, 10, 10, s, ctx)) CHECK(v == 0.0f);
  for (float v : silhouetteDistanceReference(vacuum, 10, 10, s, 16, ctx)) CHECK(v == 0.0f);
  std::vector<float> grey(100, 0.5f);
  std::vector<float> g = silhouetteDistance(grey, 10, 10, s, ctx);
  for (float v : g) {
    CHECK(std::isfinite(v));
    CHECK(v > 0.0f);
  }
  CHECK(g[55] > g[0]);  // deeper from the border, larger
  std::vector<float> one = silhouetteDistance(std::vector<float>{0.0f}, 1, 1, s, ctx);
  CHECK(std::isfinite(one[0]));
  std::vector<float> withNaN(100, 1.0f);
  withNaN[3] = std::nanf("");
  withNaN[50] = 0.0f;
  for (float v : silhouetteDistance(withNaN, 10, 10, s, ctx)) CHECK(std::isfinite(v));
  CHECK_THROWS_AS(silhouetteDistance(vacuum, 9, 10, s, ctx), InputError);
}
