#pragma once
/// Synthetic stroke-stage inputs shared by bench_strokes and bench_render: 512²-style attribute
/// fields like a RisingSmoke frame — a smooth swirling orientation (an upward flow with three
/// vortices), width ~0.01–0.04 and length ~0.02–0.19 canvas units before `sizeScale` (the
/// annotation range), a blob-shaped mask, a slow velocity field (rotation about the blob plus an
/// upward drift) — and procedural brush footprints of 433:204 aspect.
#include <algorithm>
#include <cmath>
#include <cstddef>

#include "strokes/fields.h"
#include "strokes/raster.h"

namespace plume::bench {

/// A 433 × 204 elliptic brush footprint covering `lengthFrac` of the tile along and `heightFrac`
/// across (alpha 3·(1 − r²), clamped).
inline strokes::BrushAtlas blobBrush(float lengthFrac, float heightFrac) {
  const int w = 433, h = 204;
  strokes::BrushAtlas b;
  b.width = w;
  b.height = h;
  b.alpha.resize(std::size_t(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float u = ((x + 0.5f) / w - 0.5f) / (0.5f * lengthFrac);
      const float v = ((y + 0.5f) / h - 0.5f) / (0.5f * heightFrac);
      b.alpha[std::size_t(y) * w + x] = std::clamp(3.0f * (1.0f - (u * u + v * v)), 0.0f, 1.0f);
    }
  return b;
}

/// n × n synthetic fields; stroke width and length are scaled by `sizeScaleW` / `sizeScaleL`.
inline strokes::StrokeFields syntheticFields(int n, double sizeScaleW, double sizeScaleL) {
  strokes::StrokeFields f;
  f.width = f.height = n;
  const std::size_t px = std::size_t(n) * n;
  f.color.resize(4 * px);
  for (auto* v : {&f.strokeWidth, &f.strokeLength, &f.orientationX, &f.orientationY, &f.velocityU, &f.velocityV, &f.mask})
    v->resize(px);
  const double vx[3] = {0.4, 0.62, 0.5}, vy[3] = {0.45, 0.55, 0.7}, vs[3] = {1.0, -0.8, 0.6};
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const std::size_t i = std::size_t(r) * n + c;
      const double x = (c + 0.5) / n, y = (n - r - 0.5) / n;
      double ox = 0.2, oy = 1.0, blobSum = 0.0;  // upward base flow plus three vortices
      for (int k = 0; k < 3; ++k) {
        const double dx = x - vx[k], dy = y - vy[k], r2 = dx * dx + dy * dy;
        const double g = std::exp(-r2 / 0.02);
        ox += -vs[k] * dy * g * 12.0;
        oy += vs[k] * dx * g * 12.0;
        blobSum += std::exp(-r2 / 0.06);
      }
      const double on = std::hypot(ox, oy);
      f.orientationX[i] = float(ox / on);
      f.orientationY[i] = float(oy / on);
      f.mask[i] = blobSum > 0.3 ? 1.0f : 0.0f;
      const double s = 0.5 + 0.5 * std::sin(9.0 * x + 4.0 * y) * std::cos(5.0 * y - 2.0 * x);
      f.strokeWidth[i] = float(sizeScaleW * (0.01 + 0.03 * s));
      f.strokeLength[i] = float(sizeScaleL * (0.02 + 0.17 * (1.0 - s)));
      f.color[4 * i + 0] = float(0.3 + 0.6 * x);
      f.color[4 * i + 1] = float(0.3 + 0.5 * s);
      f.color[4 * i + 2] = float(0.8 - 0.5 * y);
      f.color[4 * i + 3] = 1.0f;
      f.velocityU[i] = float(-0.05 * (y - 0.5));
      f.velocityV[i] = float(0.05 * (x - 0.5) + 0.02);
    }
  return f;
}

}  // namespace plume::bench
