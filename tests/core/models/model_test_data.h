#pragma once
/// Synthetic feature stacks and exemplar targets for the model tests and bench_models: smooth
/// random fields (separable sums of low-frequency cosines, as real feature maps are smooth
/// functions of the image position) with a little pixel noise, unit basis fields from smooth
/// angle fields, and targets that are known functions of chosen features and bases.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "learn/training_data.h"
#include "util/hash.h"

namespace plume::test {

/// A smooth random field on W × H with values roughly in [−1, 1]: Σ_m A_m cos(2π(f_x x/W) + φ)
/// cos(2π(f_y y/H) + ψ), frequencies 0.5..3 cycles, phases drifting with `time`.
inline std::vector<float> smoothField(int w, int h, std::uint64_t seed, double time = 0.0, int terms = 5) {
  std::vector<float> out(std::size_t(w) * h, 0.0f);
  Rng rng(seed);
  std::vector<double> cx(w), cy(h);
  double norm = 0.0;
  for (int m = 0; m < terms; ++m) {
    const double a = rng.uniform(0.3, 1.0), fx = rng.uniform(0.5, 3.0), fy = rng.uniform(0.5, 3.0);
    const double px = rng.uniform(0.0, 6.283) + 0.3 * time, py = rng.uniform(0.0, 6.283) + 0.2 * time;
    norm += a;
    for (int x = 0; x < w; ++x) cx[x] = std::cos(6.283185307 * fx * x / w + px);
    for (int y = 0; y < h; ++y) cy[y] = a * std::cos(6.283185307 * fy * y / h + py);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) out[std::size_t(y) * w + x] += float(cy[y] * cx[x]);
  }
  for (float& v : out) v = float(std::tanh(1.8 * v / norm));
  return out;
}

/// Uniform noise in [−a, a] per pixel.
inline void addNoise(std::vector<float>& v, float a, std::uint64_t seed) {
  Rng rng(seed);
  for (float& x : v) x += float(rng.uniform(-a, a));
}

/// A feature stack with the first d canonical names, nb canonical bases. Feature k is a smooth
/// field (seed k, drifting with `time`) plus pixel noise of amplitude `noise`; bases are unit
/// vectors of smooth angle fields (para = perp rotated −90°).
inline learn::FeatureStack syntheticStack(int w, int h, int d, int nb, double time, std::uint64_t seed,
                                          float noise = 0.01f) {
  learn::FeatureStack s;
  s.width = w;
  s.height = h;
  const std::size_t n = std::size_t(w) * h;
  for (int k = 0; k < d; ++k) s.featureNames.push_back(learn::canonicalFeatureOrder()[k]);
  for (int j = 0; j < nb; ++j) s.basisNames.push_back(learn::canonicalBasisOrder()[j]);
  s.values.resize(n * d);
  for (int k = 0; k < d; ++k) {
    std::vector<float> f = smoothField(w, h, hashValues({seed, 1, std::uint64_t(k)}), time);
    if (noise > 0) addNoise(f, noise, hashValues({seed, 2, std::uint64_t(k), std::uint64_t(time * 1000)}));
    for (std::size_t i = 0; i < n; ++i) s.values[i * d + k] = f[i];
  }
  s.bases.resize(n * nb * 2);
  for (int p = 0; p < (nb + 1) / 2; ++p) {
    std::vector<float> ang = smoothField(w, h, hashValues({seed, 3, std::uint64_t(p)}), time, 3);
    for (std::size_t i = 0; i < n; ++i) {
      const double a = 3.14159265 * ang[i] * (1.0 + 0.3 * p);
      const float px = float(std::cos(a)), py = float(std::sin(a));
      // para = (perp_y, −perp_x) at 2p, perp at 2p + 1.
      if (2 * p < nb) s.bases[(i * nb + 2 * p) * 2] = py, s.bases[(i * nb + 2 * p) * 2 + 1] = -px;
      if (2 * p + 1 < nb) s.bases[(i * nb + 2 * p + 1) * 2] = px, s.bases[(i * nb + 2 * p + 1) * 2 + 1] = py;
    }
  }
  return s;
}

/// Targets from functions of a pixel's features (f = d values) and bases (b = nb·2 values).
struct TargetFunctions {
  std::function<void(const float* f, float* rgba)> color;
  std::function<float(const float* f)> width;
  std::function<float(const float* f)> length;
  std::function<void(const float* f, const float* b, float* dir)> orientation;  ///< unnormalised
  std::function<int(const float* f)> label;                                     ///< optional
};

inline learn::ExemplarTargets makeSyntheticTargets(const learn::FeatureStack& s, const TargetFunctions& fn) {
  learn::ExemplarTargets t;
  t.width = s.width;
  t.height = s.height;
  const int n = s.pixels();
  t.rgba.resize(std::size_t(n) * 4);
  t.orientationX.resize(n);
  t.orientationY.resize(n);
  t.strokeWidth.resize(n);
  t.strokeLength.resize(n);
  if (fn.label) t.labels.resize(n);
  for (int i = 0; i < n; ++i) {
    const float* f = s.pixel(i);
    fn.color(f, &t.rgba[std::size_t(i) * 4]);
    t.strokeWidth[i] = fn.width(f);
    t.strokeLength[i] = fn.length(f);
    float dir[2];
    fn.orientation(f, s.basis(i), dir);
    const double len = std::sqrt(double(dir[0]) * dir[0] + double(dir[1]) * dir[1]) + 1e-10;
    t.orientationX[i] = float(dir[0] / len);
    t.orientationY[i] = float(dir[1] / len);
    if (fn.label) t.labels[i] = fn.label(f);
  }
  return t;
}

/// A posterised painting: 6 levels of feature 0 × 3 of feature 13 (if present, else 1) mapped
/// to a fixed palette; alpha 1.
inline void posterizedColor(const float* f, int d, float* rgba) {
  const int a = std::clamp(int((f[0] + 1.0f) * 3.0f), 0, 5);
  const int b = d > 13 ? std::clamp(int((f[13] + 1.0f) * 1.5f), 0, 2) : 0;
  rgba[0] = 0.1f + 0.15f * a;
  rgba[1] = 0.2f + 0.3f * b;
  rgba[2] = 0.8f - 0.1f * a - 0.05f * b;
  rgba[3] = 1.0f;
}

}  // namespace plume::test
