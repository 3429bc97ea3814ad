#include "paint/transparent.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "util/error.h"
#include "util/parallel.h"

namespace plume::paint {
namespace {

struct Fragment {
  std::uint32_t pixel;
  float alpha;
  float arc;     ///< ribbon arc fraction s
  float across;  ///< ribbon coordinate v
};

float labF(float t) {
  constexpr float d = 6.0f / 29.0f;
  return t > d * d * d ? std::cbrt(t) : t / (3.0f * d * d) + 4.0f / 29.0f;
}

}  // namespace

std::size_t TransparentLayers::coveredPixels() const {
  std::size_t n = 0;
  for (std::size_t p = 0; p + 1 < pixelStart.size(); ++p) n += pixelStart[p + 1] > pixelStart[p];
  return n;
}

TransparentLayers buildTransparentLayers(const std::vector<strokes::Stroke>& strokes, const strokes::BrushAtlas& brush,
                                         int canvasWidth, int canvasHeight, double opacity, const RunContext& ctx) {
  if (canvasWidth <= 0 || canvasHeight <= 0)
    throw InputError(fmt::format("transparent canvas {}x{} is empty", canvasWidth, canvasHeight), {.key = "canvas"});
  if (!(opacity > 0.0 && opacity <= 1.0))
    throw InputError(fmt::format("opacity {} is outside (0, 1]", opacity), {.key = "opacity"});
  for (std::size_t k = 0; k < strokes.size(); ++k) {
    const glm::vec4 c = strokes[k].color;
    bool finite = std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b) && std::isfinite(c.a);
    if (strokes[k].corners)
      for (const glm::vec3& e : *strokes[k].corners)
        finite = finite && std::isfinite(e.r) && std::isfinite(e.g) && std::isfinite(e.b);
    if (!finite)
      throw InputError(fmt::format("stroke {} has a non-finite colour", k),
                       {.key = fmt::format("strokes/{}/color", k)});
  }
  const std::size_t pixels = std::size_t(canvasWidth) * canvasHeight;
  std::vector<std::vector<Fragment>> fragments(strokes.size());
  parallelFor(
      ctx, 0, std::int64_t(strokes.size()),
      [&](std::int64_t k) {
        const auto& stroke = strokes[std::size_t(k)];
        const float scale = float(opacity) * std::clamp(stroke.color.a, 0.0f, 1.0f);
        auto& out = fragments[std::size_t(k)];
        // The rasteriser reports u after the texStart/texEnd remap; the colour runs in s.
        const float span = 1.0f - stroke.texStart - stroke.texEnd;
        strokes::rasterizeStroke(stroke, brush, canvasWidth, canvasHeight,
                                 [&](int px, int py, float alpha, float u, float v) {
                                   const float a = std::clamp(alpha * scale, 0.0f, 1.0f);
                                   const float arc = std::clamp(stroke.texStart + u * span, 0.0f, 1.0f);
                                   if (a > 0.0f)
                                     out.push_back({std::uint32_t(std::size_t(py) * canvasWidth + px), a, arc,
                                                    std::clamp(v, 0.0f, 1.0f)});
                                 });
      },
      16);

  TransparentLayers L;
  L.width = canvasWidth;
  L.height = canvasHeight;
  L.pixelStart.assign(pixels + 1, 0);
  L.strokeStart.assign(strokes.size() + 1, 0);
  for (std::size_t k = 0; k < strokes.size(); ++k) {
    for (const auto& f : fragments[k]) ++L.pixelStart[f.pixel + 1];
    L.strokeStart[k + 1] = L.strokeStart[k] + std::uint32_t(fragments[k].size());
  }
  for (std::size_t p = 0; p < pixels; ++p) L.pixelStart[p + 1] += L.pixelStart[p];
  const std::size_t layers = L.pixelStart[pixels];
  L.layerStroke.resize(layers);
  L.layerWeight.resize(layers);
  L.layerArc.resize(layers);
  L.layerAcross.resize(layers);
  L.strokeLayers.resize(layers);
  L.strokePixel.resize(layers);
  std::vector<std::uint32_t> fill(L.pixelStart.begin(), L.pixelStart.end() - 1);
  for (std::size_t k = 0; k < strokes.size(); ++k) {
    std::uint32_t s = L.strokeStart[k];
    for (const auto& f : fragments[k]) {
      const std::uint32_t slot = fill[f.pixel]++;
      L.layerStroke[slot] = std::uint32_t(k);
      L.layerWeight[slot] = f.alpha;
      L.layerArc[slot] = f.arc;
      L.layerAcross[slot] = f.across;
      L.strokeLayers[s] = slot;
      L.strokePixel[s++] = f.pixel;
    }
  }
  L.backgroundWeight.assign(pixels, 1.0f);
  parallelFor(
      ctx, 0, std::int64_t(pixels),
      [&](std::int64_t p) {
        float transmit = 1.0f;  // Π over the layers above
        for (std::uint32_t i = L.pixelStart[p + 1]; i-- > L.pixelStart[p];) {
          const float a = L.layerWeight[i];
          L.layerWeight[i] = a * transmit;
          transmit *= 1.0f - a;
        }
        L.backgroundWeight[std::size_t(p)] = transmit;
      },
      4096);
  return L;
}

StrokeLatents encodeStrokeColors(const std::vector<strokes::Stroke>& strokes, const PigmentModel& model) {
  StrokeLatents z;
  z.corners.resize(strokes.size());
  auto linear = [](glm::vec3 c) { return glm::vec3(srgbToLinear(c.r), srgbToLinear(c.g), srgbToLinear(c.b)); };
  for (std::size_t k = 0; k < strokes.size(); ++k) {
    const auto& corners = strokes[k].corners;
    for (std::size_t i = 0; i < 4; ++i)
      z.corners[k][i] = corners ? model.encode(linear((*corners)[i]))
                        : i == 0 ? model.encode(linear(glm::vec3(strokes[k].color)))
                                 : z.corners[k][0];
  }
  return z;
}

PigmentLatent compositeLatent(const TransparentLayers& layers, std::size_t pixel, const StrokeLatents& strokeLatents,
                              const PigmentLatent& background) {
  PigmentLatent z{};
  const float wb = layers.backgroundWeight[pixel];
  for (int i = 0; i < 4; ++i) z.c[i] = wb * background.c[i];
  for (int i = 0; i < 3; ++i) z.residual[i] = wb * background.residual[i];
  for (std::uint32_t l = layers.pixelStart[pixel]; l < layers.pixelStart[pixel + 1]; ++l) {
    const auto b = strokes::cornerWeights(layers.layerArc[l], layers.layerAcross[l]);
    const auto& corners = strokeLatents.corners[layers.layerStroke[l]];
    for (std::size_t j = 0; j < 4; ++j) {
      const float w = layers.layerWeight[l] * b[j];
      for (int i = 0; i < 4; ++i) z.c[i] += w * corners[j].c[i];
      for (int i = 0; i < 3; ++i) z.residual[i] += w * corners[j].residual[i];
    }
  }
  return z;
}

Image compositeTransparent(const std::vector<strokes::Stroke>& strokes, const strokes::BrushAtlas& brush,
                           int canvasWidth, int canvasHeight, glm::vec3 background, double opacity,
                           const RunContext& ctx) {
  const TransparentLayers layers = buildTransparentLayers(strokes, brush, canvasWidth, canvasHeight, opacity, ctx);
  const PigmentModel& model = PigmentModel::standard();
  const StrokeLatents latents = encodeStrokeColors(strokes, model);
  const PigmentLatent bg = model.encode(background);
  Image out(canvasWidth, canvasHeight, 4);
  out.channelNames = {"R", "G", "B", "A"};
  parallelFor(
      ctx, 0, std::int64_t(layers.backgroundWeight.size()),
      [&](std::int64_t p) {
        const std::size_t q = std::size_t(p);
        const glm::vec3 rgb = model.decode(compositeLatent(layers, q, latents, bg));
        for (int i = 0; i < 3; ++i) out.pixels[q * 4 + i] = rgb[i];
        out.pixels[q * 4 + 3] = 1.0f - layers.backgroundWeight[q];
      },
      1024);
  return out;
}

glm::vec3 linearRgbToLab(glm::vec3 rgb) {
  const float x = 0.4124564f * rgb.r + 0.3575761f * rgb.g + 0.1804375f * rgb.b;
  const float y = 0.2126729f * rgb.r + 0.7151522f * rgb.g + 0.0721750f * rgb.b;
  const float z = 0.0193339f * rgb.r + 0.1191920f * rgb.g + 0.9503041f * rgb.b;
  const float fx = labF(x / 0.9504700f), fy = labF(y / 1.0000001f), fz = labF(z / 1.0888300f);
  return {116.0f * fy - 16.0f, 500.0f * (fx - fy), 200.0f * (fy - fz)};
}

}  // namespace plume::paint
