#include "paint/color_optimization.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <glm/mat3x3.hpp>

#include "paint/pigment.h"
#include "paint/transparent.h"
#include "util/error.h"
#include "util/parallel.h"

namespace plume::paint {
namespace {

constexpr float kLabDelta = 6.0f / 29.0f;
constexpr float kWhite[3] = {0.9504700f, 1.0000001f, 1.0888300f};
// Linear sRGB → XYZ (D65), row-major.
constexpr float kRgbToXyz[3][3] = {
    {0.4124564f, 0.3575761f, 0.1804375f}, {0.2126729f, 0.7151522f, 0.0721750f}, {0.0193339f, 0.1191920f, 0.9503041f}};

float labSlope(float t) {
  return t > kLabDelta * kLabDelta * kLabDelta ? 1.0f / (3.0f * std::cbrt(t * t))
                                               : 1.0f / (3.0f * kLabDelta * kLabDelta);
}

/// ∂Lab/∂rgb (rows L, a, b) at linear RGB `rgb`.
glm::mat3 labJacobian(glm::vec3 rgb) {
  float xyz[3], slope[3];
  for (int i = 0; i < 3; ++i) {
    xyz[i] = kRgbToXyz[i][0] * rgb.r + kRgbToXyz[i][1] * rgb.g + kRgbToXyz[i][2] * rgb.b;
    slope[i] = labSlope(xyz[i] / kWhite[i]) / kWhite[i];
  }
  glm::mat3 J;  // column-major: J[col][row]
  for (int c = 0; c < 3; ++c) {
    const float dx = slope[0] * kRgbToXyz[0][c], dy = slope[1] * kRgbToXyz[1][c], dz = slope[2] * kRgbToXyz[2][c];
    J[c][0] = 116.0f * dy;
    J[c][1] = 500.0f * (dx - dy);
    J[c][2] = 200.0f * (dy - dz);
  }
  return J;
}

glm::vec3 linearOf(const glm::vec4& srgb) {
  return {srgbToLinear(srgb.r), srgbToLinear(srgb.g), srgbToLinear(srgb.b)};
}

/// Bilinear sample of `image` (sRGB values) at canvas pixel (px, py), decoded to linear RGB.
glm::vec3 sampleTarget(const Image& image, int px, int py, int width, int height) {
  const float sx = std::clamp((px + 0.5f) * image.width / width - 0.5f, 0.0f, float(image.width - 1));
  const float sy = std::clamp((py + 0.5f) * image.height / height - 0.5f, 0.0f, float(image.height - 1));
  const int x0 = int(sx), y0 = int(sy), x1 = std::min(x0 + 1, image.width - 1), y1 = std::min(y0 + 1, image.height - 1);
  const float fx = sx - x0, fy = sy - y0;
  glm::vec3 out;
  for (int c = 0; c < 3; ++c) {
    const float top = (1 - fx) * image.at(x0, y0, c) + fx * image.at(x1, y0, c);
    const float bottom = (1 - fx) * image.at(x0, y1, c) + fx * image.at(x1, y1, c);
    out[c] = srgbToLinear(std::clamp((1 - fy) * top + fy * bottom, 0.0f, 1.0f));
  }
  return out;
}

/// d encode / d rgb as seven 3-vectors (rows c0..c3, r0..r2), central differences.
void encodeJacobian(const PigmentModel& model, glm::vec3 x, glm::vec3 (&rows)[7]) {
  constexpr float h = 1e-3f;
  for (auto& r : rows) r = glm::vec3(0.0f);
  for (int axis = 0; axis < 3; ++axis) {
    glm::vec3 lo = x, hi = x;
    lo[axis] -= h;
    hi[axis] += h;
    const PigmentLatent a = model.encode(lo), b = model.encode(hi);
    for (int i = 0; i < 4; ++i) rows[i][axis] = (b.c[i] - a.c[i]) / (2 * h);
    for (int i = 0; i < 3; ++i) rows[4 + i][axis] = (b.residual[i] - a.residual[i]) / (2 * h);
  }
}

}  // namespace

void ColorOptimizationSettings::validate() const {
  auto fail = [](const char* key, const std::string& why) {
    throw InputError(fmt::format("colour optimisation setting {} {}", key, why), {.key = key});
  };
  if (!(opacity > 0.0 && opacity <= 1.0)) fail("opacity", fmt::format("= {} is outside (0, 1]", opacity));
  if (iterations < 0 || iterations > 1000) fail("iterations", fmt::format("= {} is outside [0, 1000]", iterations));
  if (!(regularization >= 0.0 && std::isfinite(regularization)))
    fail("regularization", fmt::format("= {} must be finite and ≥ 0", regularization));
  if (!(tolerance >= 0.0 && std::isfinite(tolerance)))
    fail("tolerance", fmt::format("= {} must be finite and ≥ 0", tolerance));
}

const std::vector<SettingsField<ColorOptimizationSettings>>& colorOptimizationSettingsTable() {
  using S = ColorOptimizationSettings;
  static const std::vector<SettingsField<S>> table = {{"opacity", &S::opacity},
                                                      {"iterations", &S::iterations},
                                                      {"regularization", &S::regularization},
                                                      {"tolerance", &S::tolerance}};
  return table;
}

ColorOptimizationReport optimizeStrokeColors(std::vector<strokes::Stroke>& strokes, const strokes::BrushAtlas& brush,
                                             int canvasWidth, int canvasHeight, const Image& target,
                                             glm::vec3 background, const ColorOptimizationSettings& settings,
                                             const RunContext& ctx) {
  const auto start = std::chrono::steady_clock::now();
  settings.validate();
  if (target.width <= 0 || target.height <= 0 || target.empty())
    throw InputError("colour optimisation target has no pixels", {.key = "target"});
  if (target.channels < 3)
    throw InputError(fmt::format("colour optimisation target has {} channels, needs RGB", target.channels),
                     {.key = "target"});
  for (float v : target.pixels)
    if (!std::isfinite(v)) throw InputError("colour optimisation target has non-finite values", {.key = "target"});
  if (!(std::isfinite(background.r) && std::isfinite(background.g) && std::isfinite(background.b)))
    throw InputError("colour optimisation background is not finite", {.key = "background"});

  ColorOptimizationReport report;
  const TransparentLayers L = buildTransparentLayers(strokes, brush, canvasWidth, canvasHeight, settings.opacity, ctx);
  const PigmentModel& model = PigmentModel::standard();
  const std::size_t pixels = L.backgroundWeight.size(), n = strokes.size();
  std::vector<std::uint32_t> covered;
  for (std::size_t p = 0; p < pixels; ++p)
    if (L.pixelStart[p + 1] > L.pixelStart[p]) covered.push_back(std::uint32_t(p));
  report.pixels = covered.size();
  auto finish = [&] {
    report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return report;
  };
  if (covered.empty()) return finish();

  std::vector<glm::vec3> targetLab(covered.size());
  parallelFor(
      ctx, 0, std::int64_t(covered.size()),
      [&](std::int64_t i) {
        const std::uint32_t p = covered[std::size_t(i)];
        targetLab[std::size_t(i)] =
            linearRgbToLab(sampleTarget(target, int(p % canvasWidth), int(p / canvasWidth), canvasWidth, canvasHeight));
      },
      1024);
  const PigmentLatent bg = model.encode(background);
  std::vector<glm::vec3> x0(n), x(n);
  std::vector<glm::vec3> x0Lab(n);
  std::vector<float> mass(n, 0.0f);
  for (std::size_t k = 0; k < n; ++k) {
    x0[k] = glm::clamp(linearOf(strokes[k].color), glm::vec3(0.0f), glm::vec3(1.0f));
    x0Lab[k] = linearRgbToLab(x0[k]);
    for (std::uint32_t s = L.strokeStart[k]; s < L.strokeStart[k + 1]; ++s) mass[k] += L.layerWeight[L.strokeLayers[s]];
  }
  x = x0;
  const float lambda = float(settings.regularization);

  std::vector<PigmentLatent> latents(n);
  std::vector<double> pixelCost(covered.size()), strokeCost(n);
  // Objective (and the mean ΔE) of colours `colors`; fills `latents`.
  auto evaluate = [&](const std::vector<glm::vec3>& colors, double* meanDeltaE) {
    parallelFor(
        ctx, 0, std::int64_t(n),
        [&](std::int64_t k) { latents[std::size_t(k)] = model.encode(colors[std::size_t(k)]); }, 256);
    std::vector<double> deltaE(covered.size());
    parallelFor(
        ctx, 0, std::int64_t(covered.size()),
        [&](std::int64_t i) {
          const glm::vec3 lab = linearRgbToLab(model.decode(compositeLatent(L, covered[std::size_t(i)], latents, bg)));
          const glm::vec3 d = lab - targetLab[std::size_t(i)];
          pixelCost[std::size_t(i)] = double(glm::dot(d, d));
          deltaE[std::size_t(i)] = std::sqrt(pixelCost[std::size_t(i)]);
        },
        1024);
    parallelFor(
        ctx, 0, std::int64_t(n),
        [&](std::int64_t k) {
          const glm::vec3 d = linearRgbToLab(colors[std::size_t(k)]) - x0Lab[std::size_t(k)];
          strokeCost[std::size_t(k)] = double(lambda) * mass[std::size_t(k)] * double(glm::dot(d, d));
        },
        256);
    double total = 0.0, sumDeltaE = 0.0;  // sequential sums: independent of the thread count
    for (std::size_t i = 0; i < covered.size(); ++i) total += pixelCost[i], sumDeltaE += deltaE[i];
    for (double c : strokeCost) total += c;
    if (meanDeltaE) *meanDeltaE = sumDeltaE / double(covered.size());
    return total;
  };

  double cost = evaluate(x, &report.meanDeltaEBefore);
  report.meanDeltaEAfter = report.meanDeltaEBefore;
  std::vector<std::uint32_t> coveredIndex(pixels, 0);
  for (std::size_t i = 0; i < covered.size(); ++i) coveredIndex[covered[i]] = std::uint32_t(i);
  // Gauss–Seidel sweeps in draw order: stroke k's 3×3 Gauss–Newton step with its neighbours'
  // colours as they are now, accepted only when it lowers the stroke's own terms of the
  // objective (the only ones its colour changes), so the objective decreases monotonically.
  std::vector<PigmentLatent> pixelLatent;
  for (int iteration = 0; iteration < settings.iterations; ++iteration) {
    ctx.cancel.check();
    ctx.report(double(iteration) / settings.iterations, "colour optimisation");
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t s0 = L.strokeStart[k], s1 = L.strokeStart[k + 1];
      if (s0 == s1) continue;
      const std::size_t m = s1 - s0;
      pixelLatent.resize(m);
      double current = 0.0;
      glm::vec3 e[7];
      encodeJacobian(model, x[k], e);
      glm::mat3 H(0.0f);
      glm::vec3 g(0.0f);
      for (std::size_t j = 0; j < m; ++j) {
        const std::uint32_t pixel = L.strokePixel[s0 + j];
        const float w = L.layerWeight[L.strokeLayers[s0 + j]];
        const PigmentLatent z = compositeLatent(L, pixel, latents, bg);
        glm::vec3 jc[4];
        const glm::vec3 rgb = model.mixtureRgb(z.c, jc) + glm::vec3(z.residual[0], z.residual[1], z.residual[2]);
        const glm::mat3 jl = labJacobian(rgb);
        const glm::vec3 err = linearRgbToLab(rgb) - targetLab[coveredIndex[pixel]];
        current += double(glm::dot(err, err));
        glm::mat3 G(0.0f);  // ∂Lab(p)/∂x_k, one column per rgb axis
        for (int axis = 0; axis < 3; ++axis) {
          for (int c = 0; c < 4; ++c) G[axis] += (jl * jc[c]) * (w * e[c][axis]);
          for (int r = 0; r < 3; ++r) G[axis] += jl[r] * (w * e[4 + r][axis]);
        }
        H += glm::transpose(G) * G;
        g += glm::transpose(G) * err;
        pixelLatent[j] = z;
      }
      const glm::mat3 jr = labJacobian(x[k]);
      const float reg = lambda * mass[k];
      const glm::vec3 dReg = linearRgbToLab(x[k]) - x0Lab[k];
      current += double(reg) * double(glm::dot(dReg, dReg));
      H += reg * glm::transpose(jr) * jr;
      g += reg * (glm::transpose(jr) * dReg);
      const float trace = H[0][0] + H[1][1] + H[2][2];
      for (int a = 0; a < 3; ++a) H[a][a] += 1e-4f * trace + 1e-12f;
      if (!(std::abs(glm::determinant(H)) > 0.0f)) continue;
      const glm::vec3 delta = -(glm::inverse(H) * g);
      if (!(std::isfinite(delta.x) && std::isfinite(delta.y) && std::isfinite(delta.z))) continue;
      for (float scale = 1.0f; scale >= 0.125f; scale *= 0.5f) {
        const glm::vec3 candidate = glm::clamp(x[k] + scale * delta, glm::vec3(0.0f), glm::vec3(1.0f));
        const PigmentLatent zk = model.encode(candidate);
        double trialCost = 0.0;
        for (std::size_t j = 0; j < m && trialCost < current; ++j) {
          const float w = L.layerWeight[L.strokeLayers[s0 + j]];
          PigmentLatent z = pixelLatent[j];  // linear in stroke k's latent
          for (int c = 0; c < 4; ++c) z.c[c] += w * (zk.c[c] - latents[k].c[c]);
          for (int r = 0; r < 3; ++r) z.residual[r] += w * (zk.residual[r] - latents[k].residual[r]);
          const glm::vec3 err = linearRgbToLab(model.decode(z)) - targetLab[coveredIndex[L.strokePixel[s0 + j]]];
          trialCost += double(glm::dot(err, err));
        }
        const glm::vec3 d = linearRgbToLab(candidate) - x0Lab[k];
        trialCost += double(reg) * double(glm::dot(d, d));
        if (trialCost < current) {
          x[k] = candidate;
          latents[k] = zk;
          break;
        }
      }
    }
    const double newCost = evaluate(x, nullptr);
    report.iterations = iteration + 1;
    const double decrease = (cost - newCost) / std::max(cost, 1e-30);
    cost = newCost;
    if (decrease < settings.tolerance) break;
  }
  evaluate(x, &report.meanDeltaEAfter);
  if (report.meanDeltaEAfter > report.meanDeltaEBefore) {  // the squared objective fell, the mean ΔE did not
    report.meanDeltaEAfter = report.meanDeltaEBefore;
    return finish();
  }
  for (std::size_t k = 0; k < n; ++k)
    for (int c = 0; c < 3; ++c) strokes[k].color[c] = std::clamp(linearToSrgb(x[k][c]), 0.0f, 1.0f);
  return finish();
}

}  // namespace plume::paint
