#include "paint/color_optimization.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>

#include <glm/mat3x3.hpp>

#include "paint/pigment.h"
#include "paint/transparent.h"
#include "util/error.h"
#include "util/parallel.h"

namespace plume::paint {
namespace {

constexpr float kLabDelta = 6.0f / 29.0f;
/// ε of the Charbonnier penalty ρ(t) = sqrt(t² + ε²) − ε on ΔE (so ρ ≈ ΔE − ε beyond a few ε).
constexpr float kCharbonnier = 1.0f;
/// Levenberg–Marquardt damping of each stroke's 3×3 block, as a fraction of its mean diagonal.
constexpr float kDamping = 0.03f;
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

/// Bilinear sample of channel c of `image` at canvas pixel (px, py) of a width × height canvas.
float sampleChannel(const Image& image, int c, int px, int py, int width, int height) {
  const float sx = std::clamp((px + 0.5f) * image.width / width - 0.5f, 0.0f, float(image.width - 1));
  const float sy = std::clamp((py + 0.5f) * image.height / height - 0.5f, 0.0f, float(image.height - 1));
  const int x0 = int(sx), y0 = int(sy), x1 = std::min(x0 + 1, image.width - 1), y1 = std::min(y0 + 1, image.height - 1);
  const float fx = sx - x0, fy = sy - y0;
  const float top = (1 - fx) * image.at(x0, y0, c) + fx * image.at(x1, y0, c);
  const float bottom = (1 - fx) * image.at(x0, y1, c) + fx * image.at(x1, y1, c);
  return (1 - fy) * top + fy * bottom;
}

/// Bilinear sample of `image` (sRGB values) at canvas pixel (px, py), decoded to linear RGB.
glm::vec3 sampleTarget(const Image& image, int px, int py, int width, int height) {
  glm::vec3 out;
  for (int c = 0; c < 3; ++c)
    out[c] = srgbToLinear(std::clamp(sampleChannel(image, c, px, py, width, height), 0.0f, 1.0f));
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

/// ∂Lab/∂z of a pixel at its current composite latent: seven columns (c0..c3, r0..r2).
struct PixelJacobian {
  glm::vec3 col[7];
};

/// d encode / d rgb of a colour node: seven rows (c0..c3, r0..r2), each a gradient over rgb.
struct NodeJacobian {
  glm::vec3 row[7];
};

using Latent7 = std::array<float, 7>;

/// The unknowns are colour nodes: one per one-coloured stroke, four (its corners) per stroke with
/// corner colours. A layer of stroke k at a pixel with weight w contributes w to a one-coloured
/// stroke's node, and w·b_i(s, v) to corner node i (strokes::cornerWeights).
struct NodeLayers {
  std::vector<std::uint32_t> strokeNode;  ///< per stroke: its first node
  std::vector<std::uint32_t> pixelStart;  ///< per covered pixel: its entries [pixelStart[i], pixelStart[i+1])
  std::vector<std::uint32_t> pixelNode;   ///< per pixel entry: the node
  std::vector<float> pixelWeight;         ///< per pixel entry: the latent weight
  std::vector<std::uint32_t> nodeStart;   ///< per node: its entries [nodeStart[n], nodeStart[n+1])
  std::vector<std::uint32_t> nodeCovered; ///< per node entry: the covered pixel index
  std::vector<float> nodeWeight;          ///< per node entry: the latent weight
  std::vector<float> backgroundWeight;    ///< per covered pixel: w_bg

  std::size_t nodes() const { return nodeStart.size() - 1; }
};

NodeLayers buildNodeLayers(const TransparentLayers& L, const std::vector<strokes::Stroke>& strokes,
                           const std::vector<std::uint32_t>& covered) {
  NodeLayers N;
  N.strokeNode.resize(strokes.size());
  auto nodesOf = [&](std::size_t k) { return strokes[k].corners ? 4u : 1u; };
  std::uint32_t nodes = 0;
  for (std::size_t k = 0; k < strokes.size(); ++k) N.strokeNode[k] = nodes, nodes += nodesOf(k);
  N.pixelStart.assign(covered.size() + 1, 0);
  for (std::size_t i = 0; i < covered.size(); ++i) {
    std::uint32_t entries = 0;
    for (std::uint32_t l = L.pixelStart[covered[i]]; l < L.pixelStart[covered[i] + 1]; ++l)
      entries += nodesOf(L.layerStroke[l]);
    N.pixelStart[i + 1] = N.pixelStart[i] + entries;
  }
  N.pixelNode.resize(N.pixelStart.back());
  N.pixelWeight.resize(N.pixelStart.back());
  N.nodeStart.assign(std::size_t(nodes) + 1, 0);
  N.backgroundWeight.resize(covered.size());
  for (std::size_t i = 0; i < covered.size(); ++i) {
    N.backgroundWeight[i] = L.backgroundWeight[covered[i]];
    std::uint32_t e = N.pixelStart[i];
    for (std::uint32_t l = L.pixelStart[covered[i]]; l < L.pixelStart[covered[i] + 1]; ++l) {
      const std::uint32_t k = L.layerStroke[l], node = N.strokeNode[k];
      const float w = L.layerWeight[l];
      if (strokes[k].corners) {
        const auto b = strokes::cornerWeights(L.layerArc[l], L.layerAcross[l]);
        for (std::uint32_t j = 0; j < 4; ++j) {
          N.pixelNode[e] = node + j, N.pixelWeight[e++] = w * b[j];
          ++N.nodeStart[node + j + 1];
        }
      } else {
        N.pixelNode[e] = node, N.pixelWeight[e++] = w;
        ++N.nodeStart[node + 1];
      }
    }
  }
  for (std::size_t n = 0; n < nodes; ++n) N.nodeStart[n + 1] += N.nodeStart[n];
  N.nodeCovered.resize(N.nodeStart.back());
  N.nodeWeight.resize(N.nodeStart.back());
  std::vector<std::uint32_t> fill(N.nodeStart.begin(), N.nodeStart.end() - 1);
  for (std::size_t i = 0; i < covered.size(); ++i)
    for (std::uint32_t e = N.pixelStart[i]; e < N.pixelStart[i + 1]; ++e) {
      const std::uint32_t slot = fill[N.pixelNode[e]]++;
      N.nodeCovered[slot] = std::uint32_t(i);
      N.nodeWeight[slot] = N.pixelWeight[e];
    }
  return N;
}

/// The objective over the covered pixels and its Gauss–Newton model at the current colours.
struct Solver {
  const NodeLayers& N;
  const PigmentModel& model;
  const RunContext& ctx;
  PigmentLatent bg{};
  std::vector<PigmentLatent> ground;  ///< per covered pixel, when an underlay is given (else bg)
  float lambda = 0.0f;
  float eps = kCharbonnier;
  std::vector<glm::vec3> targetLab;  ///< per covered pixel
  std::vector<glm::vec3> x0Lab;      ///< per node
  std::vector<float> mass;           ///< per node: n = Σ_p of its weights

  // At the colours last evaluated:
  std::vector<PigmentLatent> latents;    ///< per node
  std::unique_ptr<PixelJacobian[]> jac;  ///< per covered pixel (not zeroed: written by evaluate first)
  std::vector<glm::vec3> err;            ///< per covered pixel: Lab(composite) − Lab(target)
  std::vector<double> pixelCost, pixelDeltaE, nodeCost;

  std::size_t nodeCount() const { return latents.size(); }
  std::size_t coveredCount() const { return targetLab.size(); }
  template <typename F>
  void forNodeEntries(std::size_t n, F&& f) const {
    for (std::uint32_t e = N.nodeStart[n]; e < N.nodeStart[n + 1]; ++e) f(N.nodeCovered[e], N.nodeWeight[e]);
  }
  PigmentLatent composite(std::size_t i) const {
    PigmentLatent z = ground.empty() ? bg : ground[i];
    const float wb = N.backgroundWeight[i];
    for (float& c : z.c) c *= wb;
    for (float& r : z.residual) r *= wb;
    for (std::uint32_t e = N.pixelStart[i]; e < N.pixelStart[i + 1]; ++e) {
      const float w = N.pixelWeight[e];
      const PigmentLatent& s = latents[N.pixelNode[e]];
      for (int c = 0; c < 4; ++c) z.c[c] += w * s.c[c];
      for (int c = 0; c < 3; ++c) z.residual[c] += w * s.residual[c];
    }
    return z;
  }

  /// The objective at colours x (and the mean ΔE); refreshes latents, jac and err.
  double evaluate(const std::vector<glm::vec3>& x, double* meanDeltaE) {
    const std::size_t n = nodeCount(), m = coveredCount();
    parallelFor(
        ctx, 0, std::int64_t(n), [&](std::int64_t k) { latents[std::size_t(k)] = model.encode(x[std::size_t(k)]); },
        256);
    parallelFor(
        ctx, 0, std::int64_t(m),
        [&](std::int64_t ii) {
          const std::size_t i = std::size_t(ii);
          const PigmentLatent z = composite(i);
          glm::vec3 jc[4];
          const glm::vec3 rgb = model.mixtureRgb(z.c, jc) + glm::vec3(z.residual[0], z.residual[1], z.residual[2]);
          const glm::mat3 jl = labJacobian(rgb);
          for (int c = 0; c < 4; ++c) jac[i].col[c] = jl * jc[c];
          for (int r = 0; r < 3; ++r) jac[i].col[4 + r] = jl[r];
          const glm::vec3 e = linearRgbToLab(rgb) - targetLab[i];
          const float e2 = glm::dot(e, e), root = std::sqrt(e2 + eps * eps);
          pixelDeltaE[i] = std::sqrt(double(e2));
          pixelCost[i] = double(root) - eps;
          const float sw = std::sqrt(1.0f / root);  // IRLS weight of the Gauss–Newton model
          err[i] = sw * e;
          for (auto& c : jac[i].col) c *= sw;
        },
        512);
    parallelFor(
        ctx, 0, std::int64_t(n),
        [&](std::int64_t kk) {
          const std::size_t k = std::size_t(kk);
          const glm::vec3 d = linearRgbToLab(x[k]) - x0Lab[k];
          nodeCost[k] = double(lambda) * mass[k] * (std::sqrt(double(glm::dot(d, d)) + eps * eps) - eps);
        },
        256);
    double total = 0.0, sumDeltaE = 0.0;  // sequential sums: independent of the thread count
    for (std::size_t i = 0; i < m; ++i) total += pixelCost[i], sumDeltaE += pixelDeltaE[i];
    for (double c : nodeCost) total += c;
    if (meanDeltaE) *meanDeltaE = sumDeltaE / double(m);
    return total;
  }
};

double dot(const std::vector<glm::vec3>& a, const std::vector<glm::vec3>& b) {
  double s = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) s += double(glm::dot(a[k], b[k]));
  return s;
}

}  // namespace

void ColorOptimizationSettings::validate() const {
  validateRanges(*this, colorOptimizationSettingsTable(), "colour optimisation setting");
}

const std::vector<SettingsField<ColorOptimizationSettings>>& colorOptimizationSettingsTable() {
  using S = ColorOptimizationSettings;
  static const std::vector<SettingsField<S>> table = {{"opacity", &S::opacity, rangeOpenClosed(0, 1)},
                                                      {"iterations", &S::iterations, rangeClosed(0, 1000)},
                                                      {"solver_iterations", &S::solverIterations, rangeClosed(1, 1000)},
                                                      {"regularization", &S::regularization, rangeAtLeast(0)},
                                                      {"tolerance", &S::tolerance, rangeAtLeast(0)}};
  return table;
}

ColorOptimizationReport optimizeStrokeColors(std::vector<strokes::Stroke>& strokes, const strokes::BrushAtlas& brush,
                                             int canvasWidth, int canvasHeight, const Image& target,
                                             glm::vec3 background, const ColorOptimizationSettings& settings,
                                             const RunContext& ctx, const ColorOptimizationInputs& inputs) {
  const Image* underlay = inputs.underlay;
  const double underlayOpacity = inputs.underlayOpacity;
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
  std::vector<std::uint32_t> covered;  // pixel of each covered index
  NodeLayers N;
  const Image* mask = inputs.mask;
  if (mask) {
    if (mask->width <= 0 || mask->height <= 0 || mask->channels < 1 || mask->empty())
      throw InputError("colour optimisation mask has no pixels", {.key = "mask"});
    for (float v : mask->pixels)
      if (!std::isfinite(v)) throw InputError("colour optimisation mask has non-finite values", {.key = "mask"});
  }
  {
    const TransparentLayers L = buildTransparentLayers(strokes, brush, canvasWidth, canvasHeight, settings.opacity, ctx);
    for (std::size_t p = 0; p < L.backgroundWeight.size(); ++p) {
      if (L.pixelStart[p + 1] == L.pixelStart[p]) continue;
      if (mask && sampleChannel(*mask, 0, int(p % canvasWidth), int(p / canvasWidth), canvasWidth, canvasHeight) < 0.5f) {
        ++report.pixelsOutsideMask;
        continue;
      }
      covered.push_back(std::uint32_t(p));
    }
    N = buildNodeLayers(L, strokes, covered);
  }
  report.pixels = covered.size();
  Solver S{.N = N, .model = PigmentModel::standard(), .ctx = ctx};
  const std::size_t m = covered.size(), n = N.nodes();
  report.colorNodes = n;
  auto finish = [&] {
    report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return report;
  };
  if (m == 0) return finish();

  S.targetLab.resize(m);
  parallelFor(
      ctx, 0, std::int64_t(m),
      [&](std::int64_t i) {
        const std::uint32_t p = covered[std::size_t(i)];
        S.targetLab[std::size_t(i)] =
            linearRgbToLab(sampleTarget(target, int(p % canvasWidth), int(p / canvasWidth), canvasWidth, canvasHeight));
      },
      1024);
  S.bg = S.model.encode(background);
  if (underlay) {
    if (underlay->width <= 0 || underlay->height <= 0 || underlay->channels < 3)
      throw InputError("colour optimisation underlay needs RGB or RGBA pixels", {.key = "underlay"});
    for (float v : underlay->pixels)
      if (!std::isfinite(v)) throw InputError("colour optimisation underlay has non-finite values", {.key = "underlay"});
    // The painter's transparent ground: the underlay's latents over the background's, weighted
    // by its alpha × opacity (shaders/paint_latent_ground.frag.glsl), sampled like the target.
    S.ground.resize(m);
    parallelFor(
        ctx, 0, std::int64_t(m),
        [&](std::int64_t i) {
          const std::uint32_t p = covered[std::size_t(i)];
          const int px = int(p % canvasWidth), py = int(p / canvasWidth);
          const glm::vec3 rgb = sampleTarget(*underlay, px, py, canvasWidth, canvasHeight);
          float a = float(underlayOpacity);
          if (underlay->channels >= 4)
            a *= std::clamp(sampleChannel(*underlay, 3, px, py, canvasWidth, canvasHeight), 0.0f, 1.0f);
          const PigmentLatent u = S.model.encode(rgb);
          PigmentLatent& g = S.ground[std::size_t(i)];
          for (int c = 0; c < 4; ++c) g.c[c] = a * u.c[c] + (1 - a) * S.bg.c[c];
          for (int c = 0; c < 3; ++c) g.residual[c] = a * u.residual[c] + (1 - a) * S.bg.residual[c];
        },
        1024);
  }
  S.lambda = float(settings.regularization);
  std::vector<glm::vec3> x0(n), x(n);
  S.x0Lab.resize(n);
  S.mass.assign(n, 0.0f);
  for (std::size_t k = 0; k < strokes.size(); ++k) {
    if (!strokes[k].corners) {
      x0[N.strokeNode[k]] = linearOf(strokes[k].color);
      continue;
    }
    for (std::size_t j = 0; j < 4; ++j) x0[N.strokeNode[k] + j] = linearOf(glm::vec4((*strokes[k].corners)[j], 1.0f));
  }
  for (std::size_t k = 0; k < n; ++k) {
    x0[k] = glm::clamp(x0[k], glm::vec3(0.0f), glm::vec3(1.0f));
    S.x0Lab[k] = linearRgbToLab(x0[k]);
    S.forNodeEntries(k, [&](std::uint32_t, float w) { S.mass[k] += w; });
  }
  x = x0;
  S.latents.resize(n);
  S.jac.reset(new PixelJacobian[m]);
  S.err.resize(m);
  S.pixelCost.resize(m);
  S.pixelDeltaE.resize(m);
  S.nodeCost.resize(n);

  double cost = S.evaluate(x, &report.meanDeltaEBefore);
  report.meanDeltaEAfter = report.meanDeltaEBefore;
  report.objectiveBefore = report.objectiveAfter = cost;

  // Per outer iteration: the Gauss–Newton model of the whole objective at x (per-pixel ∂Lab/∂z,
  // per-node ∂encode/∂x), its normal equations solved by block-Jacobi preconditioned conjugate
  // gradients (matrix-free: every product is one pass over the pixels' entries and one over the
  // nodes'), then a backtracking line search on the exact objective, accepting only a decrease.
  std::vector<NodeJacobian> E(n);
  std::vector<glm::mat3> R(n), Hinv(n);  // regularisation Gauss–Newton block (with damping), preconditioner
  std::vector<glm::vec3> g(n), free(n), delta(n), r(n), zv(n), pv(n), q(n), candidate(n);
  std::vector<Latent7> nodeDir(n);
  const std::unique_ptr<Latent7[]> pixelBack(new Latent7[m]);  // every pass writes it before reading
  // pixelBack[i] = J_iᵀ J_i Σ_k w_k(i) E_k v_k for per-node directions v, then q_k = E_kᵀ Σ_i w_k(i) pixelBack[i].
  auto applyNormal = [&](const std::vector<glm::vec3>& v, std::vector<glm::vec3>& out) {
    parallelFor(
        ctx, 0, std::int64_t(n),
        [&](std::int64_t kk) {
          const std::size_t k = std::size_t(kk);
          for (int j = 0; j < 7; ++j) nodeDir[k][j] = glm::dot(E[k].row[j], v[k]);
        },
        256);
    parallelFor(
        ctx, 0, std::int64_t(m),
        [&](std::int64_t ii) {
          const std::size_t i = std::size_t(ii);
          Latent7 dz{};
          for (std::uint32_t e = N.pixelStart[i]; e < N.pixelStart[i + 1]; ++e) {
            const float w = N.pixelWeight[e];
            const Latent7& d = nodeDir[N.pixelNode[e]];
            for (int j = 0; j < 7; ++j) dz[j] += w * d[j];
          }
          glm::vec3 u(0.0f);
          for (int j = 0; j < 7; ++j) u += S.jac[i].col[j] * dz[j];
          for (int j = 0; j < 7; ++j) pixelBack[i][j] = glm::dot(S.jac[i].col[j], u);
        },
        1024);
    parallelFor(
        ctx, 0, std::int64_t(n),
        [&](std::int64_t kk) {
          const std::size_t k = std::size_t(kk);
          Latent7 acc{};
          S.forNodeEntries(k, [&](std::uint32_t i, float w) {
            for (int j = 0; j < 7; ++j) acc[j] += w * pixelBack[i][j];
          });
          glm::vec3 o = R[k] * v[k];
          for (int j = 0; j < 7; ++j) o += E[k].row[j] * acc[j];
          out[k] = o;
        },
        64);
  };

  for (int iteration = 0; iteration < settings.iterations; ++iteration) {
    ctx.cancel.check();
    ctx.report(double(iteration) / settings.iterations, "colour optimisation");
    // Gradient (of half the objective) and the block-Jacobi preconditioner.
    parallelFor(
        ctx, 0, std::int64_t(m),
        [&](std::int64_t ii) {
          const std::size_t i = std::size_t(ii);
          for (int j = 0; j < 7; ++j) pixelBack[i][j] = glm::dot(S.jac[i].col[j], S.err[i]);
        },
        1024);
    parallelFor(
        ctx, 0, std::int64_t(n),
        [&](std::int64_t kk) {
          const std::size_t k = std::size_t(kk);
          encodeJacobian(S.model, x[k], E[k].row);
          Latent7 acc{};
          glm::mat3 H(0.0f);
          S.forNodeEntries(k, [&](std::uint32_t i, float w) {
            for (int j = 0; j < 7; ++j) acc[j] += w * pixelBack[i][j];
            glm::mat3 B(0.0f);  // ∂Lab(i)/∂x_k, one column per rgb axis
            for (int a = 0; a < 3; ++a)
              for (int j = 0; j < 7; ++j) B[a] += S.jac[i].col[j] * (w * E[k].row[j][a]);
            H += glm::transpose(B) * B;
          });
          glm::vec3 gk(0.0f);
          for (int j = 0; j < 7; ++j) gk += E[k].row[j] * acc[j];
          const glm::mat3 jr = labJacobian(x[k]);
          const glm::vec3 dr = linearRgbToLab(x[k]) - S.x0Lab[k];
          const float reg = S.lambda * S.mass[k] / std::sqrt(glm::dot(dr, dr) + S.eps * S.eps);
          R[k] = reg * glm::transpose(jr) * jr;
          gk += reg * (glm::transpose(jr) * dr);
          H += R[k];
          const float damping = kDamping * (H[0][0] + H[1][1] + H[2][2]) / 3.0f + 1e-9f;
          for (int a = 0; a < 3; ++a) R[k][a][a] += damping, H[a][a] += damping;
          g[k] = gk;
          Hinv[k] = glm::inverse(H);
        },
        64);
    // Preconditioned conjugate gradients on (JᵀJ + R) δ = −g from δ = 0.
    // Components at a bound of [0,1] that the gradient pushes outward stay fixed (the active set).
    for (std::size_t k = 0; k < n; ++k) {
      for (int a = 0; a < 3; ++a)
        free[k][a] = (x[k][a] <= 0.0f && g[k][a] > 0.0f) || (x[k][a] >= 1.0f && g[k][a] < 0.0f) ? 0.0f : 1.0f;
      delta[k] = glm::vec3(0.0f);
      r[k] = -g[k] * free[k];
      zv[k] = free[k] * (Hinv[k] * r[k]);
    }
    pv = zv;
    double rz = dot(r, zv);
    const double rz0 = rz;
    for (int it = 0; it < settings.solverIterations && rz > 1e-12 * rz0 && rz > 0.0; ++it) {
      applyNormal(pv, q);
      for (std::size_t k = 0; k < n; ++k) q[k] *= free[k];
      const double pq = dot(pv, q);
      if (!(pq > 0.0)) break;
      const float alpha = float(rz / pq);
      for (std::size_t k = 0; k < n; ++k)
        delta[k] += alpha * pv[k], r[k] -= alpha * q[k], zv[k] = free[k] * (Hinv[k] * r[k]);
      const double rzNext = dot(r, zv);
      const float beta = float(rzNext / rz);
      rz = rzNext;
      for (std::size_t k = 0; k < n; ++k) pv[k] = zv[k] + beta * pv[k];
    }
    bool finite = true;
    for (const glm::vec3& d : delta) finite = finite && std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z);
    if (!finite) break;
    // Backtracking on the exact objective.
    report.iterations = iteration + 1;
    double newCost = cost, newMean = report.meanDeltaEAfter;
    bool accepted = false;
    for (float scale = 1.0f; scale >= 0.125f && !accepted; scale *= 0.5f) {
      for (std::size_t k = 0; k < n; ++k)
        candidate[k] = glm::clamp(x[k] + scale * delta[k], glm::vec3(0.0f), glm::vec3(1.0f));
      newCost = S.evaluate(candidate, &newMean);
      accepted = newCost < cost;
    }
    if (!accepted) break;  // S now describes a rejected candidate; x and the report keep the accepted state
    x.swap(candidate);
    report.meanDeltaEAfter = newMean;
    report.objectiveAfter = newCost;
    const double decrease = (cost - newCost) / std::max(cost, 1e-30);
    cost = newCost;
    if (decrease < settings.tolerance) break;
  }
  if (report.meanDeltaEAfter > report.meanDeltaEBefore) {  // the objective fell, the mean ΔE did not
    report.meanDeltaEAfter = report.meanDeltaEBefore;
    report.objectiveAfter = report.objectiveBefore;
    return finish();
  }
  // Colours the solver left where they started are not rewritten (the sRGB round trip is not exact).
  auto writeBack = [&](float* colour, std::size_t node) {
    if (x[node] == x0[node]) return;
    for (int c = 0; c < 3; ++c) colour[c] = std::clamp(linearToSrgb(x[node][c]), 0.0f, 1.0f);
  };
  for (std::size_t k = 0; k < strokes.size(); ++k) {
    strokes::Stroke& st = strokes[k];
    if (!st.corners) {
      writeBack(&st.color[0], N.strokeNode[k]);
      continue;
    }
    for (std::size_t j = 0; j < 4; ++j) writeBack(&(*st.corners)[j][0], N.strokeNode[k] + j);
    const glm::vec4 centre = strokes::colorAt(st, 0.5f, 0.5f);
    st.color = centre;
  }
  return finish();
}

}  // namespace plume::paint
