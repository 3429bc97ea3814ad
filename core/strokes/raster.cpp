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

}  // namespace plume::strokes
