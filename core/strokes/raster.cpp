#include "strokes/raster.h"

#include <fmt/format.h>

#include "util/error.h"

namespace plume::strokes {

namespace detail {
RasterScratch& rasterScratch() {
  thread_local RasterScratch scratch;
  return scratch;
}
}  // namespace detail

BrushAtlas BrushAtlas::fromImage(const Image& image, int variants, int lengthLevels) {
  if (image.empty() || image.width <= 0 || image.height <= 0 || image.channels <= 0)
    throw InputError("brush atlas image is empty");
  if (variants < 1 || lengthLevels < 1 || lengthLevels > 8)
    throw InputError(fmt::format("brush atlas needs variants ≥ 1 and 1 ≤ length levels ≤ 8 (got {} and {})",
                                 variants, lengthLevels));
  const int columns = (1 << lengthLevels) - 1;
  if (image.width % columns != 0 || image.height % variants != 0)
    throw InputError(fmt::format(
        "brush atlas {}×{} does not divide into {} variant rows and {} length levels ({} tile widths)",
        image.width, image.height, variants, lengthLevels, columns));
  BrushAtlas atlas;
  atlas.width = image.width;
  atlas.height = image.height;
  atlas.variants = variants;
  atlas.lengthLevels = lengthLevels;
  const int channel = (image.channels == 2 || image.channels == 4) ? image.channels - 1 : 0;
  atlas.alpha.resize(std::size_t(image.width) * image.height);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      atlas.alpha[std::size_t(y) * image.width + x] = std::clamp(image.at(x, y, channel), 0.0f, 1.0f);
  return atlas;
}

float BrushAtlas::sample(int texId, int mipLevel, float u, float v) const {
  if (!(u >= 0.0f && u <= 1.0f && v >= 0.0f && v <= 1.0f) || alpha.empty()) return 0.0f;
  texId = std::clamp(texId, 0, variants - 1);
  mipLevel = std::clamp(mipLevel, 0, lengthLevels - 1);
  const int th = tileHeight();
  const int tw = tileWidth() << mipLevel;
  const int col0 = ((1 << mipLevel) - 1) * tileWidth();
  const int row0 = texId * th;
  const float fx = u * float(tw) - 0.5f, fy = v * float(th) - 0.5f;
  const float flx = std::floor(fx), fly = std::floor(fy);
  const float ax = fx - flx, ay = fy - fly;
  const int ix = int(flx), iy = int(fly);
  const int xa = std::clamp(ix, 0, tw - 1), xb = std::clamp(ix + 1, 0, tw - 1);
  const int ya = std::clamp(iy, 0, th - 1), yb = std::clamp(iy + 1, 0, th - 1);
  auto at = [&](int x, int y) { return alpha[std::size_t(row0 + y) * width + col0 + x]; };
  return (1.0f - ay) * ((1.0f - ax) * at(xa, ya) + ax * at(xb, ya)) + ay * ((1.0f - ax) * at(xa, yb) + ax * at(xb, yb));
}

}  // namespace plume::strokes
