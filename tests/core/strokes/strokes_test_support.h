#pragma once
/// Synthetic inputs of the stroke tests: procedural brush footprints (an ellipse-like blob of
/// the RisingSmoke brush's 433:204 aspect and its shrunk version, spec §6.3) and attribute fields.
#include <cmath>
#include <functional>

#include "strokes/fields.h"
#include "strokes/generator.h"
#include "strokes/raster.h"

namespace plume::strokes::test {

/// A soft elliptical blob spanning `lengthFrac` of the tile's length and `heightFrac` of its height.
inline BrushAtlas blobBrush(float lengthFrac, float heightFrac, int tileW = 86, int tileH = 40) {
  BrushAtlas b;
  b.width = tileW;
  b.height = tileH;
  b.alpha.resize(std::size_t(tileW) * tileH);
  for (int y = 0; y < tileH; ++y)
    for (int x = 0; x < tileW; ++x) {
      const float u = ((x + 0.5f) / tileW - 0.5f) / (0.5f * lengthFrac);
      const float v = ((y + 0.5f) / tileH - 0.5f) / (0.5f * heightFrac);
      b.alpha[std::size_t(y) * tileW + x] = std::clamp(3.0f * (1.0f - (u * u + v * v)), 0.0f, 1.0f);
    }
  return b;
}

/// Full footprint ≈ 0.98 × 0.77 of the tile (as texture.png); shrunk 0.85× length, 0.68× height.
inline StrokeBrushes testBrushes() { return {blobBrush(0.98f, 0.77f), blobBrush(0.98f * 0.85f, 0.77f * 0.68f)}; }

/// A fully opaque rectangular brush (alpha 1 on the whole tile).
inline BrushAtlas solidBrush() {
  BrushAtlas b;
  b.width = 4;
  b.height = 2;
  b.alpha.assign(8, 1.0f);
  return b;
}

/// Uniform fields of size n×n: colour grey, the given width/length and orientation.
inline StrokeFields uniformFields(int n, float width, float length, float ox, float oy) {
  StrokeFields f;
  f.width = f.height = n;
  const std::size_t px = std::size_t(n) * n;
  f.color.assign(4 * px, 0.5f);
  for (std::size_t i = 0; i < px; ++i) f.color[4 * i + 3] = 1.0f;
  f.strokeWidth.assign(px, width);
  f.strokeLength.assign(px, length);
  f.orientationX.assign(px, ox);
  f.orientationY.assign(px, oy);
  return f;
}

/// A swirl around (0.5, 0.5) inside a disc mask of radius 0.4, width/length varying with radius,
/// colour varying with angle, and a slow rotation velocity `omega` (rad/s).
inline StrokeFields swirlFields(int n, double omega = 0.2) {
  StrokeFields f = uniformFields(n, 0.03f, 0.1f, 1.0f, 0.0f);
  const std::size_t px = std::size_t(n) * n;
  f.mask.assign(px, 0.0f);
  f.velocityU.assign(px, 0.0f);
  f.velocityV.assign(px, 0.0f);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const std::size_t i = std::size_t(r) * n + c;
      const double x = (c + 0.5) / n - 0.5, y = (n - r - 0.5) / n - 0.5;
      const double rad = std::hypot(x, y);
      const double t = std::atan2(y, x);
      f.orientationX[i] = float(-std::sin(t + 0.3));
      f.orientationY[i] = float(std::cos(t + 0.3));
      f.mask[i] = rad < 0.4 ? 1.0f : 0.0f;
      f.strokeWidth[i] = float(0.05 + 0.1 * rad);
      f.strokeLength[i] = float(0.2 + 0.5 * rad);
      f.color[4 * i + 0] = float(0.5 + 0.4 * std::cos(t));
      f.color[4 * i + 1] = float(0.5 + 0.4 * std::sin(t));
      f.velocityU[i] = float(-omega * y);
      f.velocityV[i] = float(omega * x);
    }
  return f;
}

}  // namespace plume::strokes::test
