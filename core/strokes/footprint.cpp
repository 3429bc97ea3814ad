#include "strokes/footprint.h"

#include <algorithm>
#include <cmath>

namespace plume::strokes {

BrushAtlas ellipseFootprint(FootprintShape shape, int width, int height) {
  BrushAtlas atlas;
  atlas.width = std::max(width, 2);
  atlas.height = std::max(height, 2);
  atlas.alpha.assign(std::size_t(atlas.width) * atlas.height, 0.0f);
  const double ra = 0.5 * std::clamp(shape.along, 1e-3, 1.0) * atlas.width;    // semi-axes in texels
  const double rc = 0.5 * std::clamp(shape.across, 1e-3, 1.0) * atlas.height;
  for (int y = 0; y < atlas.height; ++y)
    for (int x = 0; x < atlas.width; ++x) {
      const double dx = (x + 0.5 - 0.5 * atlas.width) / ra, dy = (y + 0.5 - 0.5 * atlas.height) / rc;
      const double r = std::sqrt(dx * dx + dy * dy);
      // Distance to the ellipse in texels, to first order: (r − 1) / |∇r|.
      const double gx = dx / ra, gy = dy / rc;
      const double grad = r > 0.0 ? std::sqrt(gx * gx + gy * gy) / r : 1.0;
      const double d = grad > 0.0 ? (r - 1.0) / grad : -1e9;
      atlas.alpha[std::size_t(y) * atlas.width + x] = float(std::clamp(0.5 - d, 0.0, 1.0));
    }
  return atlas;
}

double footprintCoverage(const BrushAtlas& atlas, float threshold) {
  const BrushTile t = atlas.tile(0, 0);
  if (!t.texels || t.width <= 0 || t.height <= 0) return 0.0;
  std::size_t n = 0;
  for (int y = 0; y < t.height; ++y)
    for (int x = 0; x < t.width; ++x) n += t.texels[std::size_t(y) * t.stride + x] >= threshold ? 1 : 0;
  return double(n) / (double(t.width) * t.height);
}

}  // namespace plume::strokes
