#pragma once
/// Synthetic strokes and colour fields for the transparent style's tests and benchmarks
/// (test_color_optimization, bench_pigment): a soft brush, a smooth sRGB field, and strokes
/// coloured by the field at their centre — the "transferred" colour.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "strokes/raster.h"
#include "strokes/stroke.h"
#include "util/hash.h"
#include "util/image.h"

namespace plume::test {

/// A soft elliptical brush, one 32 × 16 tile.
inline strokes::BrushAtlas softBrush() {
  Image img(32, 16, 1);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 32; ++x) {
      const float u = (x + 0.5f) / 16.0f - 1.0f, v = (y + 0.5f) / 8.0f - 1.0f;
      img.at(x, y, 0) = std::clamp(1.5f * (1.0f - (u * u + v * v)), 0.0f, 1.0f);
    }
  return strokes::BrushAtlas::fromImage(img, 1, 1);
}

/// A smooth sRGB colour field over [u0, u0 + span] × [v0, v0 + span] of the unit square (span < 1
/// gives a crop of it), alpha 1.
inline Image smoothField(int w, int h, float span = 1.0f, float u0 = 0.0f, float v0 = 0.0f) {
  Image img(w, h, 4, 1.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float u = u0 + span * (x + 0.5f) / w, v = v0 + span * (y + 0.5f) / h;
      img.at(x, y, 0) = 0.5f + 0.4f * std::sin(3.0f * u + 1.0f);
      img.at(x, y, 1) = 0.45f + 0.35f * std::cos(2.5f * v - u);
      img.at(x, y, 2) = 0.5f + 0.4f * std::sin(2.0f * (u + v));
    }
  return img;
}

/// The field's sRGB colour (alpha 1) at canvas point p (unit square, y up), nearest texel.
inline glm::vec4 fieldColorAt(const Image& field, glm::vec2 p) {
  const int px = std::clamp(int(p.x * field.width), 0, field.width - 1);
  const int py = std::clamp(int((1.0f - p.y) * field.height), 0, field.height - 1);
  return {field.at(px, py, 0), field.at(px, py, 1), field.at(px, py, 2), 1.0f};
}

/// A three-point straight stroke through `centre` at `angle`, coloured by the field there.
inline strokes::Stroke straightStrokeAt(std::uint64_t id, glm::vec2 centre, float angle, float halfLength, float width,
                                        const Image& field) {
  strokes::Stroke s;
  s.anchorId = id;
  const glm::vec2 d(std::cos(angle) * halfLength, std::sin(angle) * halfLength);
  s.points = {centre - d, centre, centre + d};
  s.width = width;
  s.length = 2.0f * halfLength;
  s.color = fieldColorAt(field, centre);
  return s;
}

/// `count` strokes of `lengthPx` × 0.45·lengthPx pixels on a `canvas`² canvas, centres uniform,
/// orientations random.
inline std::vector<strokes::Stroke> randomStrokes(int count, int canvas, float lengthPx, const Image& field) {
  std::vector<strokes::Stroke> out;
  out.reserve(std::size_t(std::max(count, 0)));
  for (int k = 0; k < count; ++k) {
    Rng rng(hashValues({7, 0, std::uint64_t(k)}));
    const float cx = float(rng.uniform()), cy = float(rng.uniform()), angle = float(rng.uniform(0.0, 6.2831853));
    out.push_back(straightStrokeAt(std::uint64_t(k), {cx, cy}, angle, 0.5f * lengthPx / canvas, 0.45f * lengthPx / canvas,
                                   field));
  }
  return out;
}

/// `count` strokes of width `width` and length 2·`halfLength` (canvas units) along a smooth
/// direction field with a little jitter, centres uniform.
inline std::vector<strokes::Stroke> alignedStrokes(int count, float halfLength, float width, const Image& field) {
  std::vector<strokes::Stroke> out;
  out.reserve(std::size_t(std::max(count, 0)));
  for (int k = 0; k < count; ++k) {
    Rng rng(hashValues({11, 0, std::uint64_t(k)}));
    const float cx = float(rng.uniform()), cy = float(rng.uniform());
    const float angle = 2.0f * std::sin(3.0f * cx + 1.0f) * std::cos(2.0f * cy) + float(rng.uniform(-0.3, 0.3));
    out.push_back(straightStrokeAt(std::uint64_t(k), {cx, cy}, angle, halfLength, width, field));
  }
  return out;
}

}  // namespace plume::test
