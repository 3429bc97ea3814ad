#include "learn/relocation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "util/error.h"
#include "util/hash.h"

namespace plume::learn {
namespace {

/// Perlin's improved gradient noise with a seeded permutation (values in about [−1, 1]).
class GradientNoise {
 public:
  explicit GradientNoise(std::uint64_t seed) {
    std::array<int, 256> p;
    std::iota(p.begin(), p.end(), 0);
    Rng rng(hashValues({seed, 0x9E1Bu}));
    for (int i = 255; i > 0; --i) std::swap(p[std::size_t(i)], p[std::size_t(rng.nextU64() % std::uint64_t(i + 1))]);
    for (int i = 0; i < 512; ++i) perm_[std::size_t(i)] = p[std::size_t(i & 255)];
  }

  double operator()(double x, double y, double z) const {
    const int X = int(std::floor(x)) & 255, Y = int(std::floor(y)) & 255, Z = int(std::floor(z)) & 255;
    x -= std::floor(x);
    y -= std::floor(y);
    z -= std::floor(z);
    const double u = fade(x), v = fade(y), w = fade(z);
    auto P = [&](int i) { return perm_[std::size_t(i)]; };
    const int A = P(X) + Y, AA = P(A) + Z, AB = P(A + 1) + Z, B = P(X + 1) + Y, BA = P(B) + Z, BB = P(B + 1) + Z;
    return lerp(w,
                lerp(v, lerp(u, grad(P(AA), x, y, z), grad(P(BA), x - 1, y, z)),
                     lerp(u, grad(P(AB), x, y - 1, z), grad(P(BB), x - 1, y - 1, z))),
                lerp(v, lerp(u, grad(P(AA + 1), x, y, z - 1), grad(P(BA + 1), x - 1, y, z - 1)),
                     lerp(u, grad(P(AB + 1), x, y - 1, z - 1), grad(P(BB + 1), x - 1, y - 1, z - 1))));
  }

 private:
  static double fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }
  static double lerp(double t, double a, double b) { return a + t * (b - a); }
  static double grad(int hash, double x, double y, double z) {
    const int h = hash & 15;
    const double u = h < 8 ? x : y, v = h < 4 ? y : (h == 12 || h == 14 ? x : z);
    return ((h & 1) ? -u : u) + ((h & 2) ? -v : v);
  }
  std::array<int, 512> perm_{};
};

/// One fBm field over the image, rescaled to [0, 1] as the released code does.
std::vector<float> fbmField(const GradientNoise& noise, int W, int H, double t, const RelocationSettings& s,
                            const std::array<double, 3>& offset) {
  std::vector<float> f(std::size_t(W) * H);
  const double side = double(std::max(W, H));
  double peak = 0.0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      double sum = 0.0, amp = 1.0, freq = 1.0, norm = 0.0;
      for (int o = 0; o < s.octaves; ++o) {
        sum += amp * noise(offset[0] + freq * x / side / s.spatialScale, offset[1] + freq * y / side / s.spatialScale,
                           offset[2] + freq * t);
        norm += amp;
        amp *= 0.5;
        freq *= 2.0;
      }
      const double v = sum / norm;
      f[std::size_t(y) * W + x] = float(v);
      peak = std::max(peak, std::abs(v));
    }
  for (float& v : f) v = peak > 0.0 ? float((v / peak + 1.0) * 0.5) : 0.5f;
  return f;
}

}  // namespace

void RelocationSettings::validate() const {
  validateRanges(*this, relocationSettingsFields(), "relocation setting");
  if (!(rMax >= rMin))
    throw InputError(fmt::format("relocation setting r_max = {} is below r_min = {}", rMax, rMin), {.key = "r_max"});
}

const std::vector<SettingsField<RelocationSettings>>& relocationSettingsFields() {
  using S = RelocationSettings;
  static const std::vector<SettingsField<S>> fields = {
      {"enabled", &S::enabled},
      {"r_min", &S::rMin, rangeClosed(0, 1)},
      {"r_max", &S::rMax, rangeClosed(0, 1)},
      {"sigma_frames", &S::sigmaFrames, rangeAbove(0)},
      {"paper_falloff", &S::paperFalloff},
      {"paper_rate", &S::paperRate, rangeAtLeast(0)},
      {"paper_unit_frames", &S::paperUnitFrames, rangeAbove(0)},
      {"spatial_scale", &S::spatialScale, rangeAbove(0)},
      {"time_scale", &S::timeScale, rangeAbove(0)},
      {"octaves", &S::octaves, rangeClosed(1, 12)},
      {"seed", &S::seed, rangeClosed(0, 2147483647.0)},
  };
  return fields;
}

double relocationMagnitude(int frame, const std::vector<int>& exemplars, const RelocationSettings& s) {
  s.validate();
  if (!s.enabled || exemplars.empty()) return 0.0;
  int delta = std::abs(frame - exemplars.front());
  for (int e : exemplars) delta = std::min(delta, std::abs(frame - e));
  if (s.paperFalloff) return s.rMin + (s.rMax - s.rMin) * std::exp(-s.paperRate * double(delta) / s.paperUnitFrames);
  return (s.rMax - s.rMin) * std::exp(-double(delta) * delta / (2.0 * s.sigmaFrames * s.sigmaFrames)) + s.rMin;
}

Relocation makeRelocation(const FeatureStack& stack, const std::vector<std::string>& features, int frame,
                          double magnitude, const RelocationSettings& s) {
  s.validate();
  Relocation r;
  r.source.resize(std::size_t(stack.dims()));
  if (!(magnitude > 0.0)) return r;
  const int W = stack.width, H = stack.height;
  const double side = double(std::max(W, H));
  const GradientNoise noise(std::uint64_t(s.seed));
  for (const std::string& name : features) {
    const int k = stack.featureIndex(name);
    if (k < 0) continue;
    // Three independent fields per feature, offset by a hash of (seed, feature, row).
    std::array<std::vector<float>, 3> n;
    for (std::uint64_t row = 0; row < 3; ++row) {
      const std::uint64_t h = hashValues({std::uint64_t(s.seed), hashBytes(name.data(), name.size()), row});
      const std::array<double, 3> offset = {double(h & 0xFFFF) / 65536.0 * 200.0,
                                            double((h >> 16) & 0xFFFF) / 65536.0 * 200.0,
                                            double((h >> 32) & 0xFFFF) / 65536.0 * 200.0};
      n[row] = fbmField(noise, W, H, double(frame) / s.timeScale, s, offset);
    }
    std::vector<std::int32_t>& src = r.source[std::size_t(k)];
    src.resize(std::size_t(W) * H);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const std::size_t i = std::size_t(y) * W + x;
        double vx = n[1][i] - 0.5, vy = n[2][i] - 0.5;
        const double len = std::hypot(vx, vy) + 1e-5;
        const double dx = magnitude * n[0][i] * vx / len * side, dy = magnitude * n[0][i] * vy / len * side;
        const int sx = std::clamp(int(std::floor(x + dx)), 0, W - 1),
                  sy = std::clamp(int(std::floor(y + dy)), 0, H - 1);
        src[i] = std::int32_t(std::size_t(sy) * W + sx);
      }
  }
  return r;
}

}  // namespace plume::learn
