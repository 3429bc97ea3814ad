#include "learn/exemplar_from_render.h"

#include <algorithm>
#include <cmath>

#include <glm/glm.hpp>

#include "util/error.h"
#include "util/hash.h"

namespace plume::learn {
namespace {

const std::vector<float>& need(const std::map<std::string, std::vector<float>>& c, const std::string& name,
                               std::size_t size) {
  auto it = c.find(name);
  if (it == c.end())
    throw InputError(fmt::format("exemplar from render: the frame has no '{}' channel", name), {.key = name});
  if (it->second.size() != size)
    throw InputError(
        fmt::format("exemplar from render: channel '{}' has {} values, expected {}", name, it->second.size(), size),
        {.key = name});
  return it->second;
}

glm::vec3 paletteAt(const std::vector<glm::vec3>& stops, double f) {
  double t = std::clamp(0.5 * (f + 1.0), 0.0, 1.0) * double(stops.size() - 1);
  const std::size_t i = std::min(stops.size() - 2, std::size_t(t));
  const float u = float(t - double(i));
  return stops[i] * (1.0f - u) + stops[i + 1] * u;
}

}  // namespace

void RenderExemplarSettings::validate() const {
  auto bad = [](const char* key, const std::string& why) {
    throw InputError(fmt::format("exemplar from render: {} {}", key, why), {.key = key});
  };
  if (palette.size() < 2) bad("palette", "needs at least two colours");
  if (!(spacing > 0.0 && spacing <= 1.0)) bad("spacing", "must be in (0, 1]");
  if (!(length > 0.0 && std::isfinite(length))) bad("length", "must be > 0");
  if (!(width > 0.0 && std::isfinite(width))) bad("width", "must be > 0");
  if (!std::isfinite(widthGain)) bad("width_gain", "must be finite");
  if (!(exposure > 0.0 && std::isfinite(exposure))) bad("exposure", "must be > 0");
}

double renderExposure(const std::vector<const RenderedFrame*>& frames) {
  std::vector<float> luminance;
  for (const RenderedFrame* f : frames)
    for (std::size_t i = 0; i < f->r.size(); ++i) {
      const glm::vec3 c = f->at(i);
      luminance.push_back(0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b);
    }
  if (luminance.empty()) return 1.0;
  const auto k = luminance.begin() + std::ptrdiff_t(0.995 * double(luminance.size() - 1));
  std::nth_element(luminance.begin(), k, luminance.end());
  const double bright = *k;
  if (bright > 1.0) return 0.8 / bright;                   // would clip: down to 0.8
  if (bright > 0.0 && bright < 0.02) return 0.2 / bright;  // nearly black: up to a dim 0.2
  return 1.0;                                              // the render as it is

}

namespace {

/// The colour layer: the render through the sRGB display transform, everywhere (the medium and
/// what shows around it: no undercoat of another colour at its edge).
void renderColors(Image& color, const RenderedFrame& r, double exposure) {
  const std::size_t n = std::size_t(color.width) * color.height;
  if (r.r.size() != n || r.g.size() != n || r.b.size() != n || r.transmittance.size() != n)
    throw InputError("exemplar from render: the rendered frame is not the exemplar's size", {.key = "intensity"});
  for (std::size_t i = 0; i < n; ++i) {
    const glm::vec3 c = r.at(i) * float(exposure);
    for (int k = 0; k < 3; ++k) color.pixels[i * 4 + std::size_t(k)] = linearToSrgb(std::clamp(c[k], 0.0f, 1.0f));
    color.pixels[i * 4 + 3] = 1.0f;
  }
}

}  // namespace

ExemplarAnnotation exemplarFromRender(const std::map<std::string, std::vector<float>>& c, int W, int H, int frame,
                                      const RenderExemplarSettings& s, const RenderedFrame* rendered) {
  s.validate();
  const std::size_t n = std::size_t(W) * H;
  const auto& mask = need(c, "mask", n);
  const auto& bx = need(c, s.basis + ".x", n);
  const auto& by = need(c, s.basis + ".y", n);
  const std::vector<float>* widthF = s.widthFeature.empty() ? nullptr : &need(c, s.widthFeature, n);

  ExemplarAnnotation e;
  e.frame = frame;
  e.width = W;
  e.height = H;
  e.color = Image(W, H, 4);
  if (s.colors == ExemplarColors::Render) {
    if (!rendered) throw InputError("exemplar from render: the render colours need the frame's intensity", {.key = "intensity"});
    renderColors(e.color, *rendered, s.exposure);
  } else {
    const auto& colorF = need(c, s.colorFeature, n);
    for (std::size_t i = 0; i < n; ++i) {
      const glm::vec3 rgb = mask[i] > 0.5f ? paletteAt(s.palette, colorF[i]) : s.background;
      for (int k = 0; k < 3; ++k) e.color.pixels[i * 4 + std::size_t(k)] = rgb[k];
      e.color.pixels[i * 4 + 3] = 1.0f;
    }
  }
  e.mask = Image(W, H, 1);
  for (std::size_t i = 0; i < n; ++i) e.mask.pixels[i] = mask[i] > 0.5f ? 1.0f : 0.0f;

  // Normalised coordinates (x right, y down) ↔ pixels, as annotation.h.
  const double norm = double(std::max(W, H) - 1);
  auto field = [&](glm::dvec2 px, glm::dvec2& dir) {  // bilinear basis at a pixel position, y down
    const double x = std::clamp(px.x, 0.0, double(W - 1)), y = std::clamp(px.y, 0.0, double(H - 1));
    const int x0 = std::min(int(x), std::max(0, W - 2)), y0 = std::min(int(y), std::max(0, H - 2));
    const int x1 = std::min(x0 + 1, W - 1), y1 = std::min(y0 + 1, H - 1);
    const double fx = x - x0, fy = y - y0;
    auto lerp = [&](const std::vector<float>& v) {
      auto at = [&](int i, int j) { return double(v[std::size_t(j) * W + i]); };
      return (at(x0, y0) * (1 - fx) + at(x1, y0) * fx) * (1 - fy) + (at(x0, y1) * (1 - fx) + at(x1, y1) * fx) * fy;
    };
    dir = {lerp(bx), -lerp(by)};
    const double len = glm::length(dir);
    if (!(len > 1e-6)) return false;
    dir /= len;
    return true;
  };
  auto inside = [&](glm::dvec2 px) {
    const int x = int(std::lround(px.x)), y = int(std::lround(px.y));
    return x >= 0 && y >= 0 && x < W && y < H && mask[std::size_t(y) * W + x] > 0.5f;
  };
  const double stepPx = 1.0;
  const int halfSteps = std::max(1, int(0.5 * s.length * norm / stepPx));
  const int every = std::max(1, halfSteps / 3);  // about three vertices per half
  const double spacingPx = s.spacing * norm;
  Rng rng(hashValues({s.seed, std::uint64_t(frame), 0xE7E7u}));
  auto uniform = [&]() { return double(rng.nextU64() >> 11) * 0x1.0p-53; };
  for (double gy = 0.5 * spacingPx; gy < H; gy += spacingPx)
    for (double gx = 0.5 * spacingPx; gx < W; gx += spacingPx) {
      // Two statements: the order of a call's arguments is unspecified (GCC and clang differ), and
      // the anchors must not depend on the compiler. This is the order GCC's builds always used.
      const double jitterY = uniform() - 0.5;
      const double jitterX = uniform() - 0.5;
      const glm::dvec2 anchor(gx + jitterX * spacingPx, gy + jitterY * spacingPx);
      if (!inside(anchor)) continue;
      // Trace backward then forward along the basis (midpoint steps), keeping the basis sign.
      std::vector<glm::dvec2> back, fwd;
      for (int sign : {-1, 1}) {
        glm::dvec2 p = anchor, prev(0.0);
        auto& out = sign < 0 ? back : fwd;
        for (int k = 0; k < halfSteps; ++k) {
          glm::dvec2 d, m;
          if (!field(p, d)) break;
          if (k > 0 && glm::dot(d, prev) < 0.0) d = -d;
          if (!field(p + 0.5 * stepPx * double(sign) * d, m)) break;
          if (glm::dot(m, d) < 0.0) m = -m;
          const glm::dvec2 q = p + stepPx * double(sign) * m;
          if (!inside(q)) break;
          prev = m;
          p = q;
          if ((k + 1) % every == 0 || k + 1 == halfSteps) out.push_back(p);
        }
      }
      StrokeAnnotation st;
      for (auto it = back.rbegin(); it != back.rend(); ++it) st.points.push_back(*it / norm);
      st.points.push_back(anchor / norm);
      for (const glm::dvec2& p : fwd) st.points.push_back(p / norm);
      if (st.points.size() < 3) continue;
      double w = s.width;
      if (widthF) {
        const std::size_t i =
            std::size_t(std::clamp(int(anchor.y), 0, H - 1)) * W + std::size_t(std::clamp(int(anchor.x), 0, W - 1));
        w = std::clamp(s.width * (1.0 + s.widthGain * double((*widthF)[i])), 0.3 * s.width, 3.0 * s.width);
      }
      st.width = w;
      e.strokes.push_back(std::move(st));
    }
  if (e.strokes.empty())
    throw InputError(fmt::format("exemplar from render: no stroke fits inside the mask of frame {}", frame),
                     {.frame = frame});
  return e;
}

}  // namespace plume::learn
