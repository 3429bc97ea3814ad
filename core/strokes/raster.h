#pragma once
/// CPU rasterisation of stroke ribbons with a brush alpha atlas (paper §9; spec strokes.md §6–7).
///
/// The stroke stage needs per-pixel coverage for three things — occupancy of the void-filling
/// loop, the hidden-stroke test and the void statistics — and does all of it on the CPU, so no
/// GPU round trip per stroke is needed (the released tool spends most of its time in them).
///
/// Pixel rule (matches OpenGL's): a pixel is covered by a triangle iff its centre lies inside the
/// triangle; a centre exactly on an edge belongs to the triangle only when the edge is a left or
/// top edge (in the y-up frame), so the two triangles of a ribbon quad never both emit a pixel.
/// Canvas units → pixels: X = M·x, Y = M·y (M = max(W, H)); the pixel in image row py (0 = top)
/// and column px has its centre at X = px + ½, Y = H − py − ½.
#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/vec2.hpp>

#include "strokes/stroke.h"
#include "util/image.h"

namespace plume::strokes {

/// One tile of a brush atlas with its addressing resolved, for sampling many pixels of a stroke
/// (BrushAtlas::sample resolves it per call). Same arithmetic as BrushAtlas::sample.
struct BrushTile {
  const float* texels = nullptr;  ///< the tile's top-left texel
  int stride = 0;                 ///< atlas width
  int width = 0, height = 0;      ///< tile texels

  /// Bilinear alpha at (u, v) ∈ [0, 1]², 0 outside (see BrushAtlas::sample).
  float sample(float u, float v) const {
    if (!(u >= 0.0f && u <= 1.0f && v >= 0.0f && v <= 1.0f) || !texels) return 0.0f;
    const float fx = u * float(width) - 0.5f, fy = v * float(height) - 0.5f;
    const float flx = std::floor(fx), fly = std::floor(fy);
    const float ax = fx - flx, ay = fy - fly;
    const int ix = int(flx), iy = int(fly);
    const int xa = std::clamp(ix, 0, width - 1), xb = std::clamp(ix + 1, 0, width - 1);
    const int ya = std::clamp(iy, 0, height - 1), yb = std::clamp(iy + 1, 0, height - 1);
    const float* ra = texels + std::size_t(ya) * std::size_t(stride);
    const float* rb = texels + std::size_t(yb) * std::size_t(stride);
    return (1.0f - ay) * ((1.0f - ax) * ra[xa] + ax * ra[xb]) + ay * ((1.0f - ax) * rb[xa] + ax * rb[xb]);
  }
};

/// Brush alpha atlas (spec §6.2): `variants` tiles stacked vertically (variant t starts at row
/// t·tileHeight, counted from the top), `lengthLevels` levels laid out horizontally (level k is
/// 2^k tile widths wide, starting at column (2^k − 1)·tileWidth). Out-of-tile lookups are 0.
struct BrushAtlas {
  int width = 0, height = 0;  ///< texels
  std::vector<float> alpha;   ///< width·height, row 0 = top row of the image, values in [0, 1]
  int variants = 1, lengthLevels = 1;

  /// The atlas from the alpha channel of `image` (the last channel of 2- and 4-channel images,
  /// the only channel of 1-channel ones; a 3-channel image has no alpha: its first channel is
  /// used). Throws InputError when the size is not divisible into variants × (2^levels − 1)
  /// tile widths, or the image is empty.
  static BrushAtlas fromImage(const Image& image, int variants = 1, int lengthLevels = 1);

  int tileWidth() const { return width / ((1 << lengthLevels) - 1); }  ///< width of level 0
  int tileHeight() const { return height / variants; }

  /// Bilinear alpha (texel centres, clamped to the tile's own texels) of tile (texId, mipLevel)
  /// at stroke coordinates u along ∈ [0, 1] (after the texStart/texEnd remap) and v across ∈
  /// [0, 1] (v = 0 at the tile's top row); 0 outside [0, 1]². texId and mipLevel are clamped to
  /// the atlas.
  float sample(int texId, int mipLevel, float u, float v) const { return tile(texId, mipLevel).sample(u, v); }

  /// Tile (texId, mipLevel), both clamped to the atlas; an empty atlas gives a tile sampling 0.
  BrushTile tile(int texId, int mipLevel) const {
    if (alpha.empty()) return {};
    texId = std::clamp(texId, 0, variants - 1);
    mipLevel = std::clamp(mipLevel, 0, lengthLevels - 1);
    const int th = tileHeight(), tw = tileWidth() << mipLevel;
    const int col0 = ((1 << mipLevel) - 1) * tileWidth(), row0 = texId * th;
    return {alpha.data() + std::size_t(row0) * std::size_t(width) + std::size_t(col0), width, tw, th};
  }
};

/// u along the brush tile for ribbon arc fraction s: (s − texStart)/(1 − texStart − texEnd)
/// (spec §6.2); outside [0, 1] the brush is transparent.
inline float brushU(const Stroke& stroke, float s) {
  const float span = 1.0f - stroke.texStart - stroke.texEnd;
  return span > 0.0f ? (s - stroke.texStart) / span : -1.0f;
}

namespace detail {

/// Scratch of one stroke's pixel rectangle, reused per thread.
struct RasterScratch {
  std::vector<float> u, v;
  std::vector<unsigned char> set;
};
RasterScratch& rasterScratch();

}  // namespace detail

/// Calls pixel(int px, int py, float u, float v) once for every pixel of a canvasWidth ×
/// canvasHeight raster (py = 0 is the top row) whose centre lies inside the ribbon (makeRibbon)
/// of `stroke`, with u the ribbon arc fraction after the texStart/texEnd remap (outside [0, 1]
/// where the brush is cut off) and v across. Clipped to the canvas. Where ribbon triangles of one
/// stroke overlap (tight bends), the first triangle in ribbon order gives the pixel its values
/// and the pixel is emitted once. Pixels come in row-major order of the stroke's pixel rectangle.
template <typename Pixel>
void forEachRibbonPixel(const Stroke& stroke, int canvasWidth, int canvasHeight, Pixel&& pixel) {
  if (stroke.points.size() < 2 || canvasWidth <= 0 || canvasHeight <= 0) return;
  const Ribbon ribbon = makeRibbon(stroke);
  if (ribbon.positions.empty()) return;
  const double m = double(std::max(canvasWidth, canvasHeight));
  // Pixel rectangle (columns x0..x1, rows-from-bottom y0..y1) of the pixel centres the bounds can hold.
  const int x0 = std::max(0, int(std::ceil(m * ribbon.boundsMin.x - 0.5)));
  const int x1 = std::min(canvasWidth - 1, int(std::floor(m * ribbon.boundsMax.x - 0.5)));
  const int y0 = std::max(0, int(std::ceil(m * ribbon.boundsMin.y - 0.5)));
  const int y1 = std::min(canvasHeight - 1, int(std::floor(m * ribbon.boundsMax.y - 0.5)));
  if (x1 < x0 || y1 < y0) return;
  const int rw = x1 - x0 + 1, rh = y1 - y0 + 1;
  auto& s = detail::rasterScratch();
  const std::size_t cells = std::size_t(rw) * rh;
  if (s.set.size() < cells) {
    s.u.resize(cells);
    s.v.resize(cells);
    s.set.resize(cells);
  }
  std::fill(s.set.begin(), s.set.begin() + cells, 0);
  for (std::size_t t = 0; t + 2 < ribbon.positions.size(); t += 3) {
    glm::dvec2 p[3];
    glm::vec2 uv[3];
    for (int k = 0; k < 3; ++k) {
      p[k] = glm::dvec2(ribbon.positions[t + k]) * m;
      uv[k] = ribbon.uv[t + k];
    }
    double area = (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[1].y - p[0].y) * (p[2].x - p[0].x);
    if (!(std::abs(area) > 0.0)) continue;
    if (area < 0.0) {  // make it counter-clockwise in the y-up frame
      std::swap(p[1], p[2]);
      std::swap(uv[1], uv[2]);
      area = -area;
    }
    const int tx0 = std::max(x0, int(std::ceil(std::min({p[0].x, p[1].x, p[2].x}) - 0.5)));
    const int tx1 = std::min(x1, int(std::floor(std::max({p[0].x, p[1].x, p[2].x}) - 0.5)));
    const int ty0 = std::max(y0, int(std::ceil(std::min({p[0].y, p[1].y, p[2].y}) - 0.5)));
    const int ty1 = std::min(y1, int(std::floor(std::max({p[0].y, p[1].y, p[2].y}) - 0.5)));
    // Edge k runs from p[k+1] to p[k+2]; its function E_k(c) = A·c.x + B·c.y + C is the
    // barycentric weight of p[k] times the area (positive inside).
    double ea[3], eb[3], ec[3];
    bool ownsEdge[3];
    for (int k = 0; k < 3; ++k) {
      const glm::dvec2 a = p[(k + 1) % 3], b = p[(k + 2) % 3];
      const double dx = b.x - a.x, dy = b.y - a.y;
      ea[k] = -dy;
      eb[k] = dx;
      ec[k] = dy * a.x - dx * a.y;
      ownsEdge[k] = dy < 0.0 || (dy == 0.0 && dx < 0.0);  // left or top edge (CCW, y up)
    }
    for (int yy = ty0; yy <= ty1; ++yy) {
      const double cy = yy + 0.5;
      // Columns where every edge function can be ≥ 0, widened by a pixel against rounding; the
      // exact test below decides each of them, so this only skips pixels that are outside.
      double lo = tx0, hi = tx1;
      for (int k = 0; k < 3; ++k) {
        const double cross = -(eb[k] * cy + ec[k]) / ea[k] - 0.5;  // column where E_k = 0
        if (ea[k] > 0.0)
          lo = std::max(lo, cross - 1.0);
        else if (ea[k] < 0.0)
          hi = std::min(hi, cross + 1.0);
      }
      if (!(lo <= hi)) continue;
      const int xs = int(std::floor(lo)), xe = std::min(tx1, int(std::ceil(hi)));
      for (int xx = std::max(tx0, xs); xx <= xe; ++xx) {
        const double cx = xx + 0.5;
        double w[3];
        bool inside = true;
        for (int k = 0; k < 3 && inside; ++k) {
          w[k] = ea[k] * cx + eb[k] * cy + ec[k];
          inside = w[k] > 0.0 || (w[k] == 0.0 && ownsEdge[k]);
        }
        if (!inside) continue;
        const std::size_t cell = std::size_t(yy - y0) * rw + (xx - x0);
        if (s.set[cell]) continue;
        const double b0 = w[0] / area, b1 = w[1] / area, b2 = 1.0 - b0 - b1;
        s.set[cell] = 1;
        s.u[cell] = float(b0 * uv[0].x + b1 * uv[1].x + b2 * uv[2].x);
        s.v[cell] = float(b0 * uv[0].y + b1 * uv[1].y + b2 * uv[2].y);
      }
    }
  }
  // Emit top row first (rows from the bottom yy → image row H − 1 − yy).
  for (int yy = y1; yy >= y0; --yy) {
    const int py = canvasHeight - 1 - yy;
    for (int xx = x0; xx <= x1; ++xx) {
      const std::size_t cell = std::size_t(yy - y0) * rw + (xx - x0);
      if (!s.set[cell]) continue;
      pixel(xx, py, brushU(stroke, s.u[cell]), s.v[cell]);
    }
  }
}

/// Calls fragment(int px, int py, float alpha, float u, float v) for the pixels of
/// forEachRibbonPixel where the brush alpha of the stroke's tile is > 0. Colour alpha is not
/// applied (the caller multiplies).
template <typename Fragment>
void rasterizeStroke(const Stroke& stroke, const BrushAtlas& brush, int canvasWidth, int canvasHeight,
                     Fragment&& fragment) {
  const BrushTile tile = brush.tile(stroke.texId, stroke.mipLevel);
  forEachRibbonPixel(stroke, canvasWidth, canvasHeight, [&](int px, int py, float u, float v) {
    const float a = tile.sample(u, v);
    if (a > 0.0f) fragment(px, py, a, u, v);
  });
}

}  // namespace plume::strokes
