/// Basis fields (core/features/basis_fields.h): radial inputs give radial perp and tangential
/// (clockwise) para, smoothing keeps constants and reduces noise, the temporal window bounds
/// the frames a result depends on, zero inputs stay finite.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "features/basis_fields.h"
#include "features/silhouette.h"
#include "util/error.h"

using namespace plume;
using namespace plume::features;

namespace {

/// Unit vector from (cx, cy) to pixel (x, y) with y up (rows go down).
void radial(int x, int y, double cx, double cy, double& rx, double& ry) {
  const double dx = x - cx, dy = -(y - cy);
  const double n = std::hypot(dx, dy);
  rx = dx / n;
  ry = dy / n;
}

double uniform(std::uint32_t& s) {
  s = s * 1664525u + 1013904223u;
  return double(s >> 8) / double(1u << 24);
}

VectorField noisyField(int W, int H, double angle, double spread, std::uint32_t seed) {
  VectorField v = VectorField::zeros(W, H);
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double a = angle + spread * (uniform(seed) - 0.5);
    v.x[i] = float(std::cos(a));
    v.y[i] = float(std::sin(a));
  }
  return v;
}

double angularSpread(const VectorField& v, double angle) {
  double s = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double d = std::atan2(v.y[i], v.x[i]) - angle;
    s += d * d;
  }
  return std::sqrt(s / double(v.size()));
}

}  // namespace

TEST_CASE("basis of a radial field is radial and its rotation tangential and clockwise") {
  RunContext ctx;
  const int W = 41, H = 37;
  const double cx = 20.0, cy = 18.0;
  std::vector<float> cone(std::size_t(W) * H), nx(cone.size()), ny(cone.size());
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::size_t p = std::size_t(y) * W + x;
      cone[p] = float(std::hypot(x - cx, y - cy));
      if (cone[p] > 0.0f) {
        double rx, ry;
        radial(x, y, cx, cy, rx, ry);
        nx[p] = float(0.3 * rx);
        ny[p] = float(0.3 * ry);
      }
    }
  BasisSources src;
  src.width = W;
  src.height = H;
  src.lightness = &cone;
  src.meanFreePath = &cone;
  src.normalX = &nx;
  src.normalY = &ny;
  BasisFields b = computeBasisFields(src, ctx);
  CHECK(b.fields.size() == 6);  // no silhouette, no velocity
  CHECK_FALSE(b.has("apparent_relative_velocity_perp"));
  CHECK(b.velocityNorm.empty());
  for (const char* pair : {"intensity_gradient", "mean_free_path_gradient", "apparent_normal"}) {
    const VectorField& perp = b.field(std::string(pair) + "_perp");
    const VectorField& para = b.field(std::string(pair) + "_para");
    for (int y = 2; y < H - 2; ++y)
      for (int x = 2; x < W - 2; ++x) {
        if (std::hypot(x - cx, y - cy) < 3.0) continue;
        const std::size_t p = std::size_t(y) * W + x;
        double rx, ry;
        radial(x, y, cx, cy, rx, ry);
        CHECK(perp.x[p] * rx + perp.y[p] * ry == doctest::Approx(1.0).epsilon(0.01));
        CHECK(para.x[p] * rx + para.y[p] * ry == doctest::Approx(0.0).epsilon(0.02));
        // para = perp rotated −90°: perp × para = −1 (clockwise with y up).
        CHECK(perp.x[p] * para.y[p] - perp.y[p] * para.x[p] == doctest::Approx(-1.0).epsilon(1e-5));
      }
  }
  // |∇ cone| = 1 away from the apex.
  CHECK(b.intensityGradientNorm[std::size_t(5) * W + 5] == doctest::Approx(1.0).epsilon(0.02));
}

TEST_CASE("silhouette-guided basis of a disc points inwards") {
  RunContext ctx;
  const int n = 64;
  std::vector<float> t(std::size_t(n) * n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) t[std::size_t(y) * n + x] = std::hypot(x - 31.5, y - 31.5) < 20.0 ? 0.0f : 1.0f;
  std::vector<float> xi = silhouetteDistance(t, n, n, SilhouetteSettings{}, ctx);
  BasisSources src;
  src.width = n;
  src.height = n;
  src.silhouetteDistance = &xi;
  BasisFields b = computeBasisFields(src, ctx);
  const VectorField& perp = b.field("silhouette_guided_perp");
  for (int y : {10, 20, 44, 52})
    for (int x : {12, 25, 40, 50}) {
      const std::size_t p = std::size_t(y) * n + x;
      double rx, ry;
      radial(x, y, 31.5, 31.5, rx, ry);
      CHECK(perp.x[p] * rx + perp.y[p] * ry < -0.9);
    }
}

TEST_CASE("velocity pair and zero inputs") {
  RunContext ctx;
  const int W = 8, H = 6;
  std::vector<float> u(std::size_t(W) * H, 0.0f), v(u.size(), 0.0f), zero(u.size(), 0.0f);
  u[3] = 2.0f;
  BasisSources src;
  src.width = W;
  src.height = H;
  src.velocityU = &u;
  src.velocityV = &v;
  src.lightness = &zero;
  src.silhouetteDistance = &zero;
  src.meanFreePath = &zero;
  src.normalX = &zero;
  src.normalY = &zero;
  BasisFields b = computeBasisFields(src, ctx);
  CHECK(b.fields.size() == 10);
  CHECK(b.field("apparent_relative_velocity_perp").x[3] == 1.0f);
  CHECK(b.field("apparent_relative_velocity_para").y[3] == -1.0f);
  CHECK(b.velocityNorm[3] == 2.0f);
  for (const auto& [name, f] : b.fields)
    for (std::size_t i = 0; i < f.size(); ++i) {
      CHECK(std::isfinite(f.x[i]));
      CHECK(std::isfinite(f.y[i]));
      if (i != 3) CHECK(f.x[i] == 0.0f);
    }
  // Smoothing a run of all-zero fields stays zero and finite.
  BasisSmoothingSettings set;
  set.windowRadius = 1;
  std::vector<const BasisFields*> shot = {&b, &b, &b};
  BasisFields s = smoothBasisInShot(shot, 1, set, ctx);
  for (float x : s.field("intensity_gradient_perp").x) CHECK(x == 0.0f);
  for (float x : s.field("apparent_relative_velocity_perp").x) CHECK(std::isfinite(x));
  src.velocityV = nullptr;
  CHECK_THROWS_AS(computeBasisFields(src, ctx), InputError);
}

TEST_CASE("smoothing preserves a constant field and reduces noise") {
  RunContext ctx;
  const int W = 48, H = 40;
  BasisSmoothingSettings set;
  set.windowRadius = 0;
  VectorField c = VectorField::zeros(W, H);
  for (std::size_t i = 0; i < c.size(); ++i) {
    c.x[i] = 0.6f;
    c.y[i] = -0.8f;
  }
  VectorField sc = smoothVectorWindow({&c}, 0, set, ctx);
  for (std::size_t i = 0; i < sc.size(); ++i) {
    CHECK(sc.x[i] == doctest::Approx(0.6).epsilon(1e-5));
    CHECK(sc.y[i] == doctest::Approx(-0.8).epsilon(1e-5));
  }
  VectorField noisy = noisyField(W, H, 0.4, 1.2, 7u);
  set.lambdaSpatial = 1e-3;  // λ_s W² ≈ 2.3: a few pixels of smoothing at this size
  VectorField sn = smoothVectorWindow({&noisy}, 0, set, ctx);
  const double before = angularSpread(noisy, 0.4), after = angularSpread(sn, 0.4);
  MESSAGE("angular spread " << before << " → " << after);
  CHECK(after < 0.5 * before);
  for (std::size_t i = 0; i < sn.size(); ++i) CHECK(std::hypot(sn.x[i], sn.y[i]) == doctest::Approx(1.0).epsilon(1e-4));
  // A mask keeps the data term where it is 1 and lets the rest follow.
  std::vector<float> mask(noisy.size(), 1.0f);
  VectorField sm = smoothVectorWindow({&noisy}, 0, set, ctx, {&mask});
  for (std::size_t i = 0; i < sm.size(); ++i) CHECK(sm.x[i] == doctest::Approx(sn.x[i]).epsilon(1e-4));
}

TEST_CASE("temporal window: frame f depends only on [f − w, f + w]") {
  RunContext ctx;
  const int W = 16, H = 12, F = 9;
  BasisSmoothingSettings set;
  set.lambdaSpatial = 1e-3;
  set.windowRadius = 2;
  std::vector<BasisFields> shot(F);
  for (int f = 0; f < F; ++f) {
    shot[std::size_t(f)].width = W;
    shot[std::size_t(f)].height = H;
    BasisPair p = normalizeAndRotate(noisyField(W, H, 0.1 * f, 1.0, std::uint32_t(100 + f)));
    shot[std::size_t(f)].fields["apparent_normal_perp"] = p.perp;
    shot[std::size_t(f)].fields["apparent_normal_para"] = p.para;
  }
  std::vector<const BasisFields*> ptrs;
  for (const auto& b : shot) ptrs.push_back(&b);
  const std::size_t f = 4;
  BasisFields a = smoothBasisInShot(ptrs, f, set, ctx);
  // Change the frames outside [2, 6].
  std::vector<BasisFields> changed = shot;
  for (std::size_t g : {0u, 1u, 7u, 8u}) {
    BasisPair p = normalizeAndRotate(noisyField(W, H, 2.0, 3.0, std::uint32_t(999 + g)));
    changed[g].fields["apparent_normal_perp"] = p.perp;
    changed[g].fields["apparent_normal_para"] = p.para;
  }
  std::vector<const BasisFields*> ptrs2;
  for (const auto& b : changed) ptrs2.push_back(&b);
  BasisFields b = smoothBasisInShot(ptrs2, f, set, ctx);
  CHECK(a.field("apparent_normal_perp").x == b.field("apparent_normal_perp").x);
  CHECK(a.field("apparent_normal_para").y == b.field("apparent_normal_para").y);
  // A frame inside the window does change it.
  changed[5] = changed[0];
  BasisFields c = smoothBasisInShot(ptrs2, f, set, ctx);
  CHECK(a.field("apparent_normal_perp").x != c.field("apparent_normal_perp").x);
  // Window bookkeeping and the default radius (24 fps, λ_t = 1e-2: w = 11).
  FrameWindow win = temporalWindow(F, 1, set);
  CHECK(win.first == 0);
  CHECK(win.last == 3);
  CHECK(temporalWindowRadius(BasisSmoothingSettings{}) == 11);
  const VectorField& para = a.field("apparent_normal_para");
  const VectorField& perp = a.field("apparent_normal_perp");
  CHECK(para.x[0] == perp.y[0]);
  CHECK(para.y[0] == -perp.x[0]);
}
