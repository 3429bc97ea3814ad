#include "paint/brush_textures.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

#include <unistd.h>

#include "util/error.h"
#include "util/hash.h"

namespace plume::embedded::resources {
std::string_view find(std::string_view name);
}

namespace plume::paint {
namespace {

float unitHash(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0, std::uint64_t c = 0) {
  return float(hashValues({seed, a, b, c}) >> 40) * (1.0f / 16777216.0f);
}

float smoothstep(float e0, float e1, float x) {
  const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

float fade(float t) {
  return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f);
}

/// Value noise along one axis, in [0, 1], lattice spacing 1.
float noise1(std::uint64_t seed, float x) {
  const float fx = std::floor(x);
  const auto i = std::int64_t(fx);
  const float t = fade(x - fx);
  const float a = unitHash(seed, std::uint64_t(i)), b = unitHash(seed, std::uint64_t(i + 1));
  return a + (b - a) * t;
}

/// Value noise in the plane with periods (px, py) lattice cells, in [0, 1].
float noise2(std::uint64_t seed, float x, float y, int px, int py) {
  const float fx = std::floor(x), fy = std::floor(y);
  const int ix = int(fx), iy = int(fy);
  const float tx = fade(x - fx), ty = fade(y - fy);
  auto at = [&](int i, int j) {
    const int wi = ((i % px) + px) % px, wj = ((j % py) + py) % py;
    return unitHash(seed, std::uint64_t(wi), std::uint64_t(wj), 7);
  };
  const float a = at(ix, iy), b = at(ix + 1, iy), c = at(ix, iy + 1), d = at(ix + 1, iy + 1);
  return (a + (b - a) * tx) * (1.0f - ty) + (c + (d - c) * tx) * ty;
}

/// The dry-brush oil footprint: a blunt rounded head, a body of ~48 bristles each carrying its
/// own paint load, and a tail where bristles run dry one after another (ragged streaks).
/// 1 inside the ellipse of a stroke's full packing footprint (strokes/footprint.h: 0.77 of the
/// width, 0.98 of the length), falling off just outside it. A builtin brush paints at least
/// this much of it, so wherever the packing counts a pixel as covered the brush paints it and no
/// pinholes open between strokes.
float solidCore(float u, float v) {
  const float du = (u - 0.5f) / (0.5f * 0.985f), dv = (v - 0.5f) / (0.5f * 0.78f);
  return smoothstep(1.0f, 0.97f, std::sqrt(du * du + dv * dv));
}

class OilBrushModel {
 public:
  explicit OilBrushModel(std::uint64_t seed) : seed_(seed) {
    for (int b = 0; b < kBristles; ++b) {
      Bristle& br = bristles_[std::size_t(b)];
      br.across = -1.0f + (float(b) + 0.2f + 0.6f * unitHash(seed, 1, std::uint64_t(b))) * (2.0f / kBristles);
      br.sigma = (0.55f + 0.5f * unitHash(seed, 2, std::uint64_t(b))) / kBristles;
      const float starved = unitHash(seed, 3, std::uint64_t(b)) < 0.14f ? 0.35f : 1.0f;
      br.load = starved * (0.65f + 0.35f * unitHash(seed, 4, std::uint64_t(b)));
      br.end = 0.93f + 0.065f * unitHash(seed, 5, std::uint64_t(b)) -
               0.08f * br.across * br.across * (0.5f + 0.5f * unitHash(seed, 6, std::uint64_t(b)));
    }
  }

  struct Sample {
    float alpha = 0.0f;
    float height = 0.0f;
  };

  Sample eval(float u, float v) const {
    Sample out;
    if (u <= 0.0f || u >= 1.0f || v <= 0.0f || v >= 1.0f) return out;
    const float head = std::sqrt(std::clamp((u - 0.008f) / 0.06f, 0.0f, 1.0f));
    const float halfWidth = 0.385f * head * (0.95f + 0.05f * noise1(seed_ ^ 11, u * 9.0f)) * (1.0f - 0.06f * u);
    if (halfWidth <= 1e-4f) return out;
    const float centre = 0.5f + 0.015f * (noise1(seed_ ^ 12, u * 4.0f) - 0.5f);
    const float a = (v - centre) / halfWidth;
    const float side = a < 0.0f ? 13.0f : 14.0f;
    const float rim = 1.0f + 0.06f * (noise1(seed_ ^ std::uint64_t(side), u * 23.0f) - 0.5f);
    const float edge = std::max(smoothstep(rim, rim - 0.1f, std::abs(a)), solidCore(u, v));
    if (edge <= 0.0f) return out;
    float density = 0.0f, ridge = 0.0f, wetAll = 0.0f, weights = 0.0f;
    for (int b = 0; b < kBristles; ++b) {
      const Bristle& br = bristles_[std::size_t(b)];
      const float d = (a - br.across) / br.sigma;
      if (std::abs(d) > 4.0f) continue;
      float wet = smoothstep(br.end, br.end - 0.1f, u);
      if (u > br.end - 0.3f)  // the drying zone breaks up along the bristle
        wet *= smoothstep(0.15f, 0.4f, noise1(seed_ ^ (100 + std::uint64_t(b)), u * (11.0f + 8.0f * br.load)));
      const float g = std::exp(-0.5f * d * d);
      density += br.load * wet * g;
      ridge += br.load * wet * std::exp(-2.0f * d * d);
      wetAll += wet * g;
      weights += g;
    }
    // The body is solid paint (the bristles show in the relief, not as holes): alpha is the
    // bristles' wetness, which only the drying tail breaks into streaks. A bristle spacing of
    // 2/B with σ ≈ 0.8/B sums the height ridges to ≈ 1 for full load.
    const float wetness = weights > 0.0f ? wetAll / weights : 0.0f;
    const float coverage = std::clamp(1.6f * wetness - 0.3f, 0.0f, 1.0f);
    out.alpha = std::max(edge * coverage, solidCore(u, v));
    // The relief reads at the size strokes are painted (a few pixels wide): a few broad paint
    // ridges across the stroke (grooves ploughed by bristle clumps), the fine bristle ridges on
    // top of them, paint heaped where the brush lands and pushed up along its sides.
    float grooves = 0.0f;
    for (int g = 0; g < kGrooves; ++g) {
      const float centre = -1.0f + (2.0f * g + 1.0f) / kGrooves +
                           0.15f * (noise1(seed_ ^ (300 + std::uint64_t(g)), u * 3.0f) - 0.5f);
      const float d = (a - centre) * kGrooves * 0.9f;
      grooves += std::exp(-0.5f * d * d) * (0.6f + 0.4f * noise1(seed_ ^ (400 + std::uint64_t(g)), u * 5.0f));
    }
    const float impasto = std::exp(-0.5f * std::pow((u - 0.1f) / 0.07f, 2.0f));
    const float pushed = 0.25f * smoothstep(0.55f, 0.95f, std::abs(a));
    out.height = std::clamp(0.15f + 0.4f * std::min(grooves, 1.2f) + 0.15f * std::min(ridge, 1.2f) + 0.25f * impasto +
                                pushed,
                            0.0f, 1.0f) *
                 (0.5f + 0.5f * std::clamp(1.35f * density - 0.15f, 0.0f, 1.0f));
    return out;
  }

 private:
  static constexpr int kBristles = 48;
  static constexpr int kGrooves = 4;
  struct Bristle {
    float across = 0.0f, sigma = 0.0f, load = 0.0f, end = 1.0f;
  };
  std::uint64_t seed_;
  std::array<Bristle, kBristles> bristles_{};
};


Image oilTexture(BuiltinTexture which, std::uint64_t seed) {
  constexpr int w = 256, h = 128;
  const OilBrushModel model(seed);
  Image img(w, h, 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float u = (float(x) + 0.5f) / w, v = (float(y) + 0.5f) / h;
      const OilBrushModel::Sample s = model.eval(u, v);
      const float rgb = which == BuiltinTexture::OilHeight ? s.height : 1.0f;
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = rgb;
      img.at(x, y, 3) = s.alpha;
    }
  return img;
}

Image pencilBrush(std::uint64_t seed) {
  constexpr int w = 256, h = 64;
  Image img(w, h, 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float u = (float(x) + 0.5f) / w, v = (float(y) + 0.5f) / h;
      const float a = (v - 0.5f) / 0.42f;
      const float edge = smoothstep(1.0f, 0.55f, std::abs(a));
      const float taper = std::pow(smoothstep(0.0f, 0.14f, u) * smoothstep(1.0f, 0.8f, u), 0.7f);
      const float wobble = 0.8f * (noise1(seed ^ 21, u * 3.0f) - 0.5f);
      const float streak = noise1(seed ^ 22, v * 44.0f + wobble);
      const float grain = noise1(seed ^ 23, v * 90.0f + 7.0f * u);
      img.at(x, y, 0) = img.at(x, y, 1) = img.at(x, y, 2) = 1.0f;
      img.at(x, y, 3) = std::clamp(edge * taper * (0.45f + 0.4f * streak + 0.25f * grain), 0.0f, 1.0f);
    }
  return img;
}

Image charcoalBrush(std::uint64_t seed) {
  constexpr int w = 256, h = 128;
  Image img(w, h, 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float u = (float(x) + 0.5f) / w, v = (float(y) + 0.5f) / h;
      const float a = (v - 0.5f) / (0.44f * (0.94f + 0.12f * noise1(seed ^ 31, u * 6.0f)));
      const float body = std::pow(std::max(0.0f, 1.0f - a * a), 0.55f);
      // The stick reaches the ends of the stroke's packing footprint (0.98 of its length), so none
      // of the pixels the packing counts as painted is left bare.
      const float ends = smoothstep(0.0f, 0.06f, u) * smoothstep(1.0f, 0.86f, u + 0.06f * noise1(seed ^ 32, v * 9.0f));
      const float mottle = 0.78f + 0.22f * noise2(seed ^ 33, u * 10.0f, v * 5.0f, 10, 5);
      img.at(x, y, 0) = img.at(x, y, 1) = img.at(x, y, 2) = 1.0f;
      img.at(x, y, 3) = std::clamp(std::max(body * ends * mottle, 0.12f * solidCore(u, v)), 0.0f, 1.0f);
    }
  return img;
}

/// Sum of periodic value-noise octaves over a 512² tile, normalised to [0, 1].
struct Octave {
  int periodX, periodY;
  float weight;
};

Image paperTexture(std::uint64_t seed, const std::vector<Octave>& octaves, float laidLines, float gamma) {
  constexpr int n = 512;
  std::vector<float> field(std::size_t(n) * n, 0.0f);
  float lo = 1e30f, hi = -1e30f;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      float value = 0.0f;
      for (std::size_t o = 0; o < octaves.size(); ++o) {
        const Octave& oc = octaves[o];
        value += oc.weight *
                 noise2(seed ^ (40 + o), float(x) * oc.periodX / n, float(y) * oc.periodY / n, oc.periodX, oc.periodY);
      }
      // Laid paper: fine horizontal laid lines (64 per tile) and a few vertical chain lines.
      const float laid = 0.5f + 0.5f * std::cos(6.2831853f * float(y) * 64.0f / n);
      const float chain = std::exp(-0.5f * std::pow(std::remainder(float(x), 128.0f) / 3.0f, 2.0f));
      value += laidLines * (0.7f * laid + 0.3f * chain);
      field[std::size_t(y) * n + x] = value;
      lo = std::min(lo, value);
      hi = std::max(hi, value);
    }
  Image img(n, n, 4);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const float t = std::pow((field[std::size_t(y) * n + x] - lo) / (hi - lo), gamma);
      img.at(x, y, 0) = img.at(x, y, 1) = img.at(x, y, 2) = t;
      img.at(x, y, 3) = 1.0f;
    }
  return img;
}

}  // namespace

std::string_view builtinTextureFile(BuiltinTexture texture) {
  switch (texture) {
    case BuiltinTexture::OilColor: return "brush_oil.png";
    case BuiltinTexture::OilHeight: return "brush_oil_height.png";
    case BuiltinTexture::PencilBrush: return "brush_pencil.png";
    case BuiltinTexture::CharcoalBrush: return "brush_charcoal.png";
    case BuiltinTexture::PencilPaper: return "paper_pencil.png";
    case BuiltinTexture::CharcoalPaper: return "paper_charcoal.png";
  }
  throw InternalError("unknown builtin texture");
}

Image generateTexture(BuiltinTexture texture, std::uint64_t seed) {
  switch (texture) {
    case BuiltinTexture::OilColor:
    case BuiltinTexture::OilHeight: return oilTexture(texture, seed);
    case BuiltinTexture::PencilBrush: return pencilBrush(seed);
    case BuiltinTexture::CharcoalBrush: return charcoalBrush(seed);
    case BuiltinTexture::PencilPaper:
      return paperTexture(seed, {{256, 256, 0.35f}, {128, 128, 0.3f}, {64, 96, 0.2f}, {24, 48, 0.15f}}, 0.0f, 1.0f);
    case BuiltinTexture::CharcoalPaper:
      return paperTexture(seed, {{128, 128, 0.25f}, {64, 64, 0.35f}, {32, 32, 0.3f}, {12, 12, 0.2f}}, 0.12f, 1.4f);
  }
  throw InternalError("unknown builtin texture");
}

Image decodeImage(std::span<const std::byte> bytes, std::string_view name) {
  // OpenImageIO 2.4's PNG reader does not read from memory (IOProxy): go through a temp file.
  const std::string file(name);
  static std::atomic<unsigned> counter{0};
  const std::filesystem::path tmp =
      std::filesystem::temp_directory_path() / fmt::format("plume-{}-{}-{}", ::getpid(), counter++, file);
  {
    std::ofstream out(tmp, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    if (!out) throw InputError("cannot write the temporary file " + tmp.string(), {.file = file});
  }
  try {
    Image img = readImage(tmp);
    std::filesystem::remove(tmp);
    return img;
  } catch (const InputError& e) {
    std::filesystem::remove(tmp);
    throw InputError("cannot decode image: " + e.message(), {.file = file});
  }
}

Image loadBuiltinTexture(BuiltinTexture texture) {
  const std::string_view file = builtinTextureFile(texture);
  const std::string_view bytes = embedded::resources::find(file);
  if (bytes.empty()) throw InternalError(fmt::format("the texture {} is not embedded (resources/embed/)", file));
  return toRgba(decodeImage(std::as_bytes(std::span(bytes.data(), bytes.size())), file));
}

Image loadTextureFile(const std::string& path) {
  return toRgba(readImage(path));
}

Image toRgba(const Image& image) {
  if (image.empty() || image.channels < 1) throw InputError("empty texture image");
  if (image.channels == 4) return image;
  Image out(image.width, image.height, 4, 1.0f);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const int c = image.channels;
      for (int k = 0; k < 3; ++k) out.at(x, y, k) = image.at(x, y, c >= 3 ? k : 0);
      if (c == 2) out.at(x, y, 3) = image.at(x, y, 1);
      if (c > 4) out.at(x, y, 3) = image.at(x, y, 3);
    }
  return out;
}

}  // namespace plume::paint
