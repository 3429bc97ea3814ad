/// The DCT window solve (core/features/spectral_smoother.h) against the conjugate-gradient solve
/// of the same system (basis_fields.h): same smoothed centre frame for interior and boundary
/// windows and non-square images, a constant field is a fixed point, and zero data stays finite.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "features/basis_fields.h"
#include "features/spectral_smoother.h"
#include "util/error.h"

using namespace plume;
using namespace plume::features;

namespace {

double uniform(std::uint32_t& s) {
  s = s * 1664525u + 1013904223u;
  return double(s >> 8) / double(1u << 24);
}

/// A smooth rotating field plus noise, different per frame.
VectorField wavyField(int W, int H, int frame, std::uint32_t seed) {
  VectorField v = VectorField::zeros(W, H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::size_t p = std::size_t(y) * W + x;
      const double a = 0.3 * frame + 0.15 * x - 0.1 * y + 1.5 * (uniform(seed) - 0.5);
      v.x[p] = float(std::cos(a));
      v.y[p] = float(std::sin(a));
    }
  return v;
}

BasisFields asBasis(const VectorField& v) {
  BasisFields b;
  b.width = v.width;
  b.height = v.height;
  b.fields["test_perp"] = v;
  b.fields["test_para"] = rotateClockwise(v);
  return b;
}

double maxDifference(const VectorField& a, const VectorField& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    d = std::max({d, std::abs(double(a.x[i]) - b.x[i]), std::abs(double(a.y[i]) - b.y[i])});
  return d;
}

}  // namespace

TEST_CASE("DCT window solve equals the conjugate-gradient solve of the same system") {
  RunContext ctx;
  const int W = 37, H = 23, F = 7;
  BasisSmoothingSettings s;
  s.lambdaSpatial = 3e-3;  // strong enough that the spatial coupling matters at this size
  s.tolerance = 1e-9;
  s.maxIterations = 5000;
  std::vector<VectorField> frames;
  for (int t = 0; t < F; ++t) frames.push_back(wavyField(W, H, t, 17u + std::uint32_t(t)));
  SpectralWindowSmoother smoother(W, H, s);
  std::vector<BasisFields> raw;
  for (const VectorField& f : frames) raw.push_back(asBasis(f));
  std::vector<BasisSpectra> spectra;
  for (const BasisFields& b : raw) spectra.push_back(basisSpectra(smoother, b, ctx));
  std::vector<const VectorField*> window;
  std::vector<const BasisSpectra*> windowSpectra;
  for (int t = 0; t < F; ++t) {
    window.push_back(&frames[std::size_t(t)]);
    windowSpectra.push_back(&spectra[std::size_t(t)]);
  }
  for (std::size_t centre : {std::size_t(0), std::size_t(3), std::size_t(6)}) {
    CAPTURE(centre);
    const VectorField cg = smoothVectorWindow(window, centre, s, ctx);
    const BasisFields dct = smoothBasisSpectral(smoother, windowSpectra, centre, ctx);
    const double d = maxDifference(cg, dct.field("test_perp"));
    MESSAGE("centre " << centre << ": max |DCT − CG| = " << d);
    CHECK(d < 1e-5);
    CHECK(maxDifference(dct.field("test_para"), rotateClockwise(dct.field("test_perp"))) == 0.0);
    // The smoothing changed something: the centre frame is not the raw input.
    CHECK(maxDifference(dct.field("test_perp"), frames[centre]) > 0.05);
  }
}

TEST_CASE("a constant field is a fixed point and zero data stays finite") {
  RunContext ctx;
  const int W = 16, H = 9;
  BasisSmoothingSettings s;
  SpectralWindowSmoother smoother(W, H, s);
  VectorField c = VectorField::zeros(W, H);
  for (std::size_t i = 0; i < c.size(); ++i) {
    c.x[i] = 0.6f;
    c.y[i] = -0.8f;
  }
  const BasisFields b = asBasis(c);
  const BasisSpectra sp = basisSpectra(smoother, b, ctx);
  const BasisFields out = smoothBasisSpectral(smoother, {&sp, &sp, &sp}, 1, ctx);
  CHECK(maxDifference(out.field("test_perp"), c) < 1e-5);

  const BasisFields zero = asBasis(VectorField::zeros(W, H));
  const BasisSpectra zs = basisSpectra(smoother, zero, ctx);
  const BasisFields z = smoothBasisSpectral(smoother, {&zs}, 0, ctx);
  for (float v : z.field("test_perp").x) CHECK(std::isfinite(v));
  for (float v : z.field("test_para").y) CHECK(std::isfinite(v));
}

TEST_CASE("bad windows are input errors") {
  RunContext ctx;
  BasisSmoothingSettings s;
  SpectralWindowSmoother smoother(8, 8, s);
  CHECK_THROWS_AS(smoother.solveCentre({}, 0), InputError);
  std::vector<float> wrong(10);
  CHECK_THROWS_AS(smoother.forward(wrong), InputError);
  CHECK_THROWS_AS(SpectralWindowSmoother(0, 8, s), InputError);
}
