/// Space–time smoothing of the transferred orientation (core/learn/orientation_smoothing.h,
/// paper §8): a constant field is left unchanged, per-frame noise is removed in space and time,
/// the result for a frame does not depend on which frames are requested (farm slices), and the
/// stream pulls every native frame once.
#include <doctest/doctest.h>

#include <cmath>
#include <map>

#include "learn/orientation_smoothing.h"
#include "model_test_data.h"
#include "util/error.h"
#include "util/hash.h"

using namespace plume;
using namespace plume::learn;

namespace {

constexpr int kW = 48, kH = 40;

/// A smooth angle field drifting slowly with the frame, plus independent per-frame angle noise
/// of `noise` radians.
OrientationFrame fieldFrame(int frame, double noise) {
  const std::vector<float> ang = test::smoothField(kW, kH, 77, 0.02 * frame, 3);
  OrientationFrame o;
  o.x.resize(ang.size());
  o.y.resize(ang.size());
  Rng rng(hashValues({5, std::uint64_t(frame)}));
  for (std::size_t p = 0; p < ang.size(); ++p) {
    const double a = 1.2 * ang[p] + rng.uniform(-noise, noise);
    o.x[p] = float(std::cos(a));
    o.y[p] = float(std::sin(a));
  }
  return o;
}

/// Mean angle between neighbouring pixels (spatial roughness).
double roughness(const OrientationFrame& o) {
  OrientationFrame shifted = o;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x + 1 < kW; ++x) {
      shifted.x[std::size_t(y) * kW + x] = o.x[std::size_t(y) * kW + x + 1];
      shifted.y[std::size_t(y) * kW + x] = o.y[std::size_t(y) * kW + x + 1];
    }
  return meanAngleChange(o, shifted);
}

std::map<int, OrientationFrame> runStream(const OrientationSmoother& sm, int first, int last,
                                          const std::vector<int>& frames, double noise, int* pulled = nullptr) {
  OrientationStream stream(sm, first, last, [&](int f) { return fieldFrame(f, noise); });
  std::map<int, OrientationFrame> out;
  for (int f : frames) out[f] = stream.next(f, {});
  if (pulled) *pulled = stream.rawPulled();
  return out;
}

}  // namespace

TEST_CASE("orientation smoothing of a constant field is the identity") {
  OrientationSmoothingSettings s;
  s.noise = 0.0;
  const OrientationSmoother sm(kW, kH, 24.0, s);
  CHECK(sm.radius() == 11);  // ρ^(w+1) ≤ 0.01 with λ_t/Δt² = 5.76, as the bases
  OrientationFrame c;
  c.x.assign(std::size_t(kW) * kH, 0.6f);
  c.y.assign(std::size_t(kW) * kH, -0.8f);
  OrientationStream stream(sm, 1, 30, [&](int) { return c; });
  double worst = 0.0;
  for (int f : {1, 2, 15, 30}) {
    const OrientationFrame o = stream.next(f, {});
    for (std::size_t p = 0; p < o.x.size(); ++p)
      worst = std::max({worst, std::abs(double(o.x[p]) - 0.6), std::abs(double(o.y[p]) + 0.8)});
  }
  INFO("largest deviation " << worst);
  CHECK(worst < 1e-5);
  // With the default seeded ±0.001 degeneracy noise the deviation stays at the noise level.
  const OrientationSmoother noisy(kW, kH, 24.0, {});
  OrientationStream s2(noisy, 1, 30, [&](int) { return c; });
  const OrientationFrame o = s2.next(15, {});
  double dev = 0.0;
  for (std::size_t p = 0; p < o.x.size(); ++p) dev = std::max(dev, std::abs(double(o.x[p]) - 0.6));
  CHECK(dev < 1e-3);
}

TEST_CASE("orientation smoothing removes per-frame noise in space and time") {
  const OrientationSmoother sm(kW, kH, 24.0, {});
  std::vector<int> frames;
  for (int f = 1; f <= 30; ++f) frames.push_back(f);
  const auto smooth = runStream(sm, 1, 30, frames, 0.5);
  double rawRough = 0.0, smoothRough = 0.0, rawChange = 0.0, smoothChange = 0.0, rawErr = 0.0, smoothErr = 0.0;
  int n = 0;
  for (int f = 10; f < 20; ++f, ++n) {
    const OrientationFrame raw = fieldFrame(f, 0.5), rawNext = fieldFrame(f + 1, 0.5), clean = fieldFrame(f, 0.0);
    rawRough += roughness(raw);
    smoothRough += roughness(smooth.at(f));
    rawChange += meanAngleChange(raw, rawNext);
    smoothChange += meanAngleChange(smooth.at(f), smooth.at(f + 1));
    rawErr += meanAngleChange(raw, clean);
    smoothErr += meanAngleChange(smooth.at(f), clean);
  }
  MESSAGE("per-frame noise ±0.5 rad: neighbour-pixel angle "
          << rawRough / n << " → " << smoothRough / n << " rad; frame-to-frame angle " << rawChange / n << " → "
          << smoothChange / n << " rad; error vs clean " << rawErr / n << " → " << smoothErr / n << " rad");
  CHECK(smoothChange < 0.5 * rawChange);  // temporal coherence improves
  CHECK(smoothRough < 0.8 * rawRough);    // spatially smoother
  CHECK(smoothErr < 0.5 * rawErr);        // and closer to the clean field
}

TEST_CASE("orientation smoothing: a farm slice gives the full run's values; each native frame is pulled once") {
  const OrientationSmoother sm(kW, kH, 24.0, {});
  std::vector<int> all, slice;
  for (int f = 1; f <= 40; ++f) all.push_back(f);
  for (int f = 10; f <= 20; ++f) slice.push_back(f);
  int pulledAll = 0, pulledSlice = 0;
  const auto full = runStream(sm, 1, 40, all, 0.3, &pulledAll);
  const auto part = runStream(sm, 1, 40, slice, 0.3, &pulledSlice);
  double worst = 0.0;
  for (int f : slice)
    for (std::size_t p = 0; p < full.at(f).x.size(); ++p)
      worst = std::max({worst, std::abs(double(full.at(f).x[p] - part.at(f).x[p])),
                        std::abs(double(full.at(f).y[p] - part.at(f).y[p]))});
  CHECK(worst <= 1e-5);
  CHECK(pulledAll == 40);
  CHECK(pulledSlice == 31);  // frames 1…31: the windows of 10…20 at w = 11
  // A strided run pulls only the windows' frames, and frames must ascend.
  int pulledStrided = 0;
  runStream(sm, 1, 40, {1, 40}, 0.3, &pulledStrided);
  CHECK(pulledStrided == 24);
  OrientationStream stream(sm, 1, 40, [&](int f) { return fieldFrame(f, 0.0); });
  stream.next(5, {});
  CHECK_THROWS_AS(stream.next(5, {}), InputError);
  CHECK_THROWS_AS(stream.next(41, {}), InputError);
  // Disabled: the raw orientation.
  OrientationSmoothingSettings off;
  off.enabled = false;
  const OrientationSmoother none(kW, kH, 24.0, off);
  const auto raw = runStream(none, 1, 40, {7}, 0.3);
  CHECK(raw.at(7).x == fieldFrame(7, 0.3).x);
}
