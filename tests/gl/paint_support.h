#pragma once
// Shared helpers of the painter's GL tests: small synthetic stroke sets and image comparisons.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "paint/painter.h"
#include "strokes/stroke.h"
#include "util/hash.h"
#include "util/image.h"

namespace plume::test {

/// A straight stroke from `a` to `b` (canvas units) through `segments` + 1 points.
inline strokes::Stroke straightStroke(glm::vec2 a, glm::vec2 b, float width, glm::vec4 color, int segments = 4,
                                      std::uint64_t id = 0) {
  strokes::Stroke s;
  s.anchorId = id;
  for (int i = 0; i <= segments; ++i) s.points.push_back(a + (b - a) * (float(i) / float(segments)));
  s.width = width;
  s.color = color;
  s.length = glm::length(b - a);
  return s;
}

/// `count` gently curved strokes of length ≈ `length` and width ≈ 0.55·length scattered over a
/// square canvas, deterministic from `seed`, colours from a small palette (sRGB).
inline std::vector<strokes::Stroke> scatteredStrokes(int count, float length, std::uint64_t seed) {
  static const glm::vec4 palette[] = {{0.85f, 0.35f, 0.2f, 1.0f}, {0.2f, 0.45f, 0.8f, 1.0f},
                                      {0.95f, 0.8f, 0.3f, 1.0f},  {0.3f, 0.6f, 0.35f, 1.0f},
                                      {0.9f, 0.9f, 0.85f, 1.0f},  {0.15f, 0.15f, 0.2f, 1.0f}};
  std::vector<strokes::Stroke> out;
  out.reserve(std::size_t(count));
  for (int i = 0; i < count; ++i) {
    Rng rng(hashValues({seed, std::uint64_t(i)}));
    const float cy = float(rng.uniform());  // y first: the goldens' order (GCC evaluates a call's
    const float cx = float(rng.uniform());  // arguments right to left, clang left to right)
    const glm::vec2 c(cx, cy);
    const float angle = float(rng.uniform(0.0, 6.2831853));
    const float bend = float(rng.uniform(-0.6, 0.6));
    strokes::Stroke s;
    s.anchorId = std::uint64_t(i);
    const int n = 6;
    for (int k = 0; k <= n; ++k) {
      const float t = (float(k) / n - 0.5f) * length;
      const float a = angle + bend * float(k) / n;
      s.points.push_back(c + t * glm::vec2(std::cos(a), std::sin(a)));
    }
    s.width = length * float(rng.uniform(0.45, 0.65));
    s.color = palette[std::size_t(rng.nextU64() % 6)];
    s.length = length;
    out.push_back(std::move(s));
  }
  return out;
}

/// sRGB-encoded straight RGBA of a painter output (as the caller writes PNGs).
inline Image toSrgbStraight(const Image& premultiplied) {
  Image out = paint::unpremultiply(premultiplied);
  for (std::size_t i = 0; i < out.pixels.size(); ++i)
    if (i % 4 != 3) out.pixels[i] = linearToSrgb(out.pixels[i]);
  return out;
}

inline float maxAbsDiff(const Image& a, const Image& b) {
  float m = 0.0f;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) m = std::max(m, std::abs(a.pixels[i] - b.pixels[i]));
  return m;
}

inline double meanAbsDiff(const Image& a, const Image& b) {
  double sum = 0.0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) sum += std::abs(a.pixels[i] - b.pixels[i]);
  return a.pixels.empty() ? 0.0 : sum / double(a.pixels.size());
}

}  // namespace plume::test
