#include "project/paint_fidelity.h"

#include <algorithm>
#include <cmath>

#include <glm/glm.hpp>
#include <glm/gtc/constants.hpp>

#include "paint/transparent.h"
#include "util/error.h"
#include "util/parallel.h"

namespace plume::project {

PaintFidelity measurePaintFidelity(const Image& painted, const Image& strokeLayer, const strokes::StrokeFields& fields,
                                   const std::vector<strokes::Stroke>& strokes, const strokes::StrokeSettings& packing,
                                   const paint::PaintSettings& paint, const RunContext& ctx) {
  PLUME_CHECK_OP(painted.channels, ==, 4);
  PLUME_CHECK_OP(strokeLayer.channels, ==, 4);
  PLUME_CHECK(strokeLayer.width == painted.width && strokeLayer.height == painted.height);
  const strokes::FieldSampler sampler(fields);
  const int W = painted.width, H = painted.height;
  const double m = double(std::max(W, H));
  const float ba = float(paint.backgroundA);
  const glm::vec3 bg = glm::vec3(srgbToLinear(float(paint.backgroundR)), srgbToLinear(float(paint.backgroundG)),
                                 srgbToLinear(float(paint.backgroundB))) * ba;
  PaintFidelity out;
  // Per row, in parallel; the rows' sums are added in order, so the result is the same for any
  // thread count.
  std::vector<double> rowDeltaE(std::size_t(H), 0.0);
  std::vector<std::int64_t> rowMask(std::size_t(H), 0), rowVoid(std::size_t(H), 0);
  parallelFor(ctx, 0, H, [&](std::int64_t py) {
    for (int px = 0; px < W; ++px) {
      const glm::dvec2 p((px + 0.5) / m, (H - py - 0.5) / m);
      if (sampler.mask(p) < 0.5f) continue;
      ++rowMask[std::size_t(py)];
      const std::size_t i = (std::size_t(py) * W + px) * 4;
      if (strokeLayer.pixels[i + 3] < 1.0f / 255.0f) ++rowVoid[std::size_t(py)];
      const float a = painted.pixels[i + 3];
      const glm::vec3 shown = glm::vec3(painted.pixels[i], painted.pixels[i + 1], painted.pixels[i + 2]) + (1.0f - a) * bg;
      const glm::vec4 c = sampler.color(p);
      const float ca = std::clamp(c.a, 0.0f, 1.0f);
      const glm::vec3 wanted =
          ca * glm::vec3(srgbToLinear(c.r), srgbToLinear(c.g), srgbToLinear(c.b)) + (1.0f - ca) * bg;
      rowDeltaE[std::size_t(py)] += glm::length(paint::linearRgbToLab(shown) - paint::linearRgbToLab(wanted));
    }
  }, 8);
  double sumDeltaE = 0.0;
  for (std::size_t y = 0; y < rowDeltaE.size(); ++y) {
    sumDeltaE += rowDeltaE[y];
    out.maskPixels += rowMask[y];
    out.voidPixels += rowVoid[y];
  }
  if (out.maskPixels > 0) {
    out.meanDeltaE = sumDeltaE / double(out.maskPixels);
    out.strokesPerThousandMaskPixels = 1000.0 * double(strokes.size()) / double(out.maskPixels);
    double area = 0.0;
    const double shape = 0.25 * glm::pi<double>() * packing.occupancyAcross * packing.occupancyAlong * m * m;
    for (const strokes::Stroke& s : strokes) area += shape * double(s.width) * double(s.length);
    out.footprintCover = area / double(out.maskPixels);
  }
  return out;
}

}  // namespace plume::project
