#include "features/silhouette.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "features/image_ops.h"
#include "util/error.h"
#include "util/parallel.h"

namespace plume::features {

void SilhouetteSettings::validate() const {
  if (!(thresholdMean > 0.0 && thresholdMean <= 1.0))
    throw InputError(fmt::format("silhouette thresholdMean {} is outside (0, 1]", thresholdMean));
  if (!(thresholdSigma > 0.0 && std::isfinite(thresholdSigma)))
    throw InputError(fmt::format("silhouette thresholdSigma {} must be positive", thresholdSigma));
  if (thresholds < 1 || thresholds > 256)
    throw InputError(fmt::format("silhouette thresholds {} is outside 1..256", thresholds));
}

namespace {

double normalCdf(double z) {
  return 0.5 * std::erfc(-z / std::sqrt(2.0));
}

void checkImage(const std::vector<float>& image, int width, int height) {
  if (width < 1 || height < 1 || image.size() != std::size_t(width) * std::size_t(height))
    throw InputError(
        fmt::format("silhouette: transmittance has {} values, expected {}×{}", image.size(), width, height));
}

/// The transmittance padded with a one-pixel vacuum border (T = 1), (W + 2) × (H + 2).
std::vector<float> padWithVacuum(const std::vector<float>& t, int width, int height) {
  const int pw = width + 2;
  std::vector<float> p(std::size_t(pw) * (height + 2), 1.0f);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      float v = t[std::size_t(y) * width + x];
      p[std::size_t(y + 1) * pw + x + 1] = std::isfinite(v) ? v : 1.0f;
    }
  return p;
}

double minimumOf(const std::vector<float>& t) {
  double m = 1.0;
  for (float v : t)
    if (std::isfinite(v)) m = std::min(m, double(v));
  return m;
}

/// The part of the unpadded image whose distances are wanted: columns [x0, x0 + w), rows
/// [y0, y0 + h).
struct Window {
  int x0 = 0, y0 = 0, w = 0, h = 0;
};

/// Sub-pixel signed distance on the padded image, written for the window of the unpadded image
/// (out is window.w × window.h).
void levelDistance(const std::vector<float>& padded, int width, int height, const Window& window, double eta,
                   const RunContext& ctx, std::vector<float>& out) {
  const int pw = width + 2, ph = height + 2;
  const std::size_t n = padded.size();
  auto inside = [&](std::size_t i) { return double(padded[i]) <= eta; };
  std::vector<float> cost(n, kDistanceInfinity);
  std::vector<unsigned char> side(n);
  bool anyIn = false, anyOut = false;
  for (std::size_t i = 0; i < n; ++i) {
    side[i] = inside(i) ? 1 : 0;
    anyIn = anyIn || side[i];
    anyOut = anyOut || !side[i];
  }
  out.assign(std::size_t(window.w) * window.h, 0.0f);
  if (!anyIn || !anyOut) return;
  parallelFor(
      ctx, 0, ph,
      [&](std::int64_t yi) {
        const int y = int(yi);
        for (int x = 0; x < pw; ++x) {
          std::size_t i = std::size_t(y) * pw + x;
          bool b = (x > 0 && side[i - 1] != side[i]) || (x + 1 < pw && side[i + 1] != side[i]) ||
                   (y > 0 && side[i - pw] != side[i]) || (y + 1 < ph && side[i + pw] != side[i]);
          if (b) cost[i] = 0.0f;
        }
      },
      16);
  std::vector<std::int32_t> nearest;
  squaredDistanceTransform(cost, pw, ph, ctx, &nearest);
  // Crossing of the level set on the edge to the right of / below each pixel, as the fraction
  // s ∈ [0, 1] of the way to the neighbour (linear interpolation of T), or −1 for none.
  std::vector<float> right(n, -1.0f), down(n, -1.0f);
  auto crossing = [&](std::size_t a, std::size_t b) {
    const double ta = padded[a], tb = padded[b];
    return float(std::clamp((eta - ta) / (tb - ta), 0.0, 1.0));
  };
  parallelFor(
      ctx, 0, ph,
      [&](std::int64_t yi) {
        const int y = int(yi);
        for (int x = 0; x < pw; ++x) {
          const std::size_t i = std::size_t(y) * pw + x;
          if (x + 1 < pw && side[i] != side[i + 1]) right[i] = crossing(i, i + 1);
          if (y + 1 < ph && side[i] != side[i + pw]) down[i] = crossing(i, i + pw);
        }
      },
      16);
  parallelFor(
      ctx, 0, window.h,
      [&](std::int64_t yi) {
        const int uy = window.y0 + int(yi) + 1;
        for (int ux = window.x0 + 1; ux <= window.x0 + window.w; ++ux) {
          const std::size_t ui = std::size_t(uy) * pw + ux;
          // Candidate boundary pixels: the nearest one of u and of its 4-neighbours (so that ties
          // across a medial axis see both sides); each is searched with the edges of its 3×3
          // neighbourhood.
          std::int32_t cand[5] = {nearest[ui], nearest[ui - 1], nearest[ui + 1], nearest[ui - pw], nearest[ui + pw]};
          double best = std::numeric_limits<double>::max();
          for (int c = 0; c < 5; ++c) {
            const std::int32_t b = cand[c];
            if (b < 0 || std::find(cand, cand + c, b) != cand + c) continue;
            const int bx = b % pw, by = b / pw;
            for (int qy = std::max(by - 1, 0); qy <= std::min(by + 1, ph - 1); ++qy)
              for (int qx = std::max(bx - 2, 0); qx <= std::min(bx + 1, pw - 2); ++qx) {
                const float e = right[std::size_t(qy) * pw + qx];
                if (e < 0.0f) continue;
                const double cx = qx + double(e) - ux, cy = double(qy - uy);
                best = std::min(best, cx * cx + cy * cy);
              }
            for (int qy = std::max(by - 2, 0); qy <= std::min(by + 1, ph - 2); ++qy)
              for (int qx = std::max(bx - 1, 0); qx <= std::min(bx + 1, pw - 1); ++qx) {
                const float e = down[std::size_t(qy) * pw + qx];
                if (e < 0.0f) continue;
                const double cx = double(qx - ux), cy = qy + double(e) - uy;
                best = std::min(best, cx * cx + cy * cy);
              }
          }
          if (best == std::numeric_limits<double>::max()) continue;
          const double d = std::sqrt(best);
          out[std::size_t(uy - 1 - window.y0) * window.w + (ux - 1 - window.x0)] = float(side[ui] ? d : -d);
        }
      },
      8);
}

}  // namespace

double thresholdCdf(const SilhouetteSettings& s, double eta) {
  if (eta <= 0.0) return 0.0;
  if (eta >= 1.0) return 1.0;
  const double lo = normalCdf(-s.thresholdMean / s.thresholdSigma);
  const double hi = normalCdf((1.0 - s.thresholdMean) / s.thresholdSigma);
  return (normalCdf((eta - s.thresholdMean) / s.thresholdSigma) - lo) / (hi - lo);
}

double thresholdQuantile(const SilhouetteSettings& s, double t) {
  if (t <= 0.0) return 0.0;
  if (t >= 1.0) return 1.0;
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 80; ++i) {
    double mid = 0.5 * (lo + hi);
    (thresholdCdf(s, mid) < t ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

void gaussLegendre(int n, std::vector<double>& nodes, std::vector<double>& weights) {
  if (n < 1) throw InputError(fmt::format("gaussLegendre: {} nodes", n));
  nodes.assign(std::size_t(n), 0.0);
  weights.assign(std::size_t(n), 0.0);
  const double pi = 3.14159265358979323846;
  for (int i = 0; i < (n + 1) / 2; ++i) {
    double x = std::cos(pi * (i + 0.75) / (n + 0.5));
    double dp = 1.0;
    for (int iter = 0; iter < 100; ++iter) {
      double p0 = 1.0, p1 = x;
      for (int k = 2; k <= n; ++k) {
        double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (x * p1 - p0) / (x * x - 1.0);
      double step = p1 / dp;
      x -= step;
      if (std::abs(step) < 1e-15) break;
    }
    double w = 2.0 / ((1.0 - x * x) * dp * dp);
    nodes[std::size_t(i)] = -x;
    nodes[std::size_t(n - 1 - i)] = x;
    weights[std::size_t(i)] = weights[std::size_t(n - 1 - i)] = w;
  }
  if (n % 2 == 1) nodes[std::size_t(n / 2)] = 0.0;
}

ThresholdQuadrature thresholdQuadrature(const SilhouetteSettings& s, double minTransmittance) {
  s.validate();
  ThresholdQuadrature q;
  if (!(minTransmittance < 1.0)) return q;
  const double t0 = thresholdCdf(s, std::max(minTransmittance, 0.0));
  std::vector<double> x, w;
  gaussLegendre(s.thresholds, x, w);
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double t = t0 + (1.0 - t0) * 0.5 * (x[k] + 1.0);
    q.eta.push_back(thresholdQuantile(s, t));
    q.weight.push_back(0.5 * (1.0 - t0) * w[k]);
  }
  return q;
}

namespace {

/// Eq. (17) by the fast method over the window of the image (vacuum outside the image).
std::vector<float> windowedSilhouette(const std::vector<float>& transmittance, int width, int height,
                                      const Window& window, const SilhouetteSettings& settings, const RunContext& ctx,
                                      double unit) {
  const std::vector<float> padded = padWithVacuum(transmittance, width, height);
  // Thresholds below the smallest T of the whole image (not only of the window) are empty.
  const ThresholdQuadrature q = thresholdQuadrature(settings, minimumOf(transmittance));
  std::vector<double> sum(std::size_t(window.w) * window.h, 0.0);
  std::vector<float> level;
  for (std::size_t k = 0; k < q.eta.size(); ++k) {
    levelDistance(padded, width, height, window, q.eta[k], ctx, level);
    for (std::size_t i = 0; i < sum.size(); ++i) sum[i] += q.weight[k] * level[i];
    ctx.report(double(k + 1) / double(q.eta.size()), "silhouette distance");
  }
  std::vector<float> out(sum.size());
  for (std::size_t i = 0; i < sum.size(); ++i) out[i] = float(sum[i] / unit);
  return out;
}

}  // namespace

std::vector<float> signedDistanceToLevel(const std::vector<float>& transmittance, int width, int height, double eta,
                                         const RunContext& ctx) {
  checkImage(transmittance, width, height);
  std::vector<float> out;
  levelDistance(padWithVacuum(transmittance, width, height), width, height, Window{0, 0, width, height}, eta, ctx, out);
  return out;
}

std::vector<float> silhouetteDistance(const std::vector<float>& transmittance, int width, int height,
                                      const SilhouetteSettings& settings, const RunContext& ctx, double unitPixels) {
  checkImage(transmittance, width, height);
  settings.validate();
  const double unit = unitPixels > 0.0 ? unitPixels : double(width);
  return windowedSilhouette(transmittance, width, height, Window{0, 0, width, height}, settings, ctx, unit);
}

std::vector<float> silhouetteDistanceInFrame(const std::vector<float>& context, int contextWidth, int contextHeight,
                                             int frameWidth, int frameHeight, const SilhouetteSettings& settings,
                                             const RunContext& ctx) {
  checkImage(context, contextWidth, contextHeight);
  settings.validate();
  if (frameWidth < 1 || frameHeight < 1 || frameWidth > contextWidth || frameHeight > contextHeight)
    throw InputError(fmt::format("silhouette: a {}×{} frame does not fit the {}×{} context image", frameWidth,
                                 frameHeight, contextWidth, contextHeight));
  const Window frame{(contextWidth - frameWidth) / 2, (contextHeight - frameHeight) / 2, frameWidth, frameHeight};
  // A margin that is vacuum everywhere (T = 1 exactly, the common case of a medium inside the
  // frame) is what the frame's own vacuum padding assumes: the same level sets and crossings.
  bool vacuumMargin = true;
  for (int y = 0; y < contextHeight && vacuumMargin; ++y)
    for (int x = 0; x < contextWidth; ++x) {
      const bool inFrame = x >= frame.x0 && x < frame.x0 + frame.w && y >= frame.y0 && y < frame.y0 + frame.h;
      const float v = context[std::size_t(y) * contextWidth + x];
      if (!inFrame && std::isfinite(v) && v < 1.0f) {
        vacuumMargin = false;
        break;
      }
    }
  if (vacuumMargin)
    return silhouetteDistance(cropCentre(context, contextWidth, contextHeight, frameWidth, frameHeight), frameWidth,
                              frameHeight, settings, ctx);
  return windowedSilhouette(context, contextWidth, contextHeight, frame, settings, ctx, double(frameWidth));
}

std::vector<float> silhouetteDistanceReference(const std::vector<float>& transmittance, int width, int height,
                                               const SilhouetteSettings& settings, int count, const RunContext& ctx,
                                               double unitPixels) {
  checkImage(transmittance, width, height);
  settings.validate();
  if (count < 1) throw InputError(fmt::format("silhouette reference: {} thresholds", count));
  const double unit = unitPixels > 0.0 ? unitPixels : double(width);
  const std::vector<float> padded = padWithVacuum(transmittance, width, height);
  const int pw = width + 2, ph = height + 2;
  std::vector<double> sum(transmittance.size(), 0.0);
  std::vector<float> toOutside(padded.size()), toInside(padded.size());
  for (int i = 0; i < count; ++i) {
    const double eta = thresholdQuantile(settings, (i + 0.5) / count);
    bool anyIn = false, anyOut = false;
    for (std::size_t p = 0; p < padded.size(); ++p) {
      const bool in = double(padded[p]) <= eta;
      anyIn = anyIn || in;
      anyOut = anyOut || !in;
      toOutside[p] = in ? kDistanceInfinity : 0.0f;
      toInside[p] = in ? 0.0f : kDistanceInfinity;
    }
    if (!anyIn || !anyOut) continue;
    const std::vector<float> dPlus = squaredDistanceTransform(toOutside, pw, ph, ctx);
    const std::vector<float> dMinus = squaredDistanceTransform(toInside, pw, ph, ctx);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        const std::size_t p = std::size_t(y + 1) * pw + x + 1;
        sum[std::size_t(y) * width + x] += (std::sqrt(double(dPlus[p])) - std::sqrt(double(dMinus[p]))) / count;
      }
  }
  std::vector<float> out(sum.size());
  for (std::size_t i = 0; i < sum.size(); ++i) out[i] = float(sum[i] / unit);
  return out;
}

SilhouetteError silhouetteError(const std::vector<float>& field, const std::vector<float>& reference,
                                const std::vector<float>& transmittance, double unitPixels) {
  double num = 0.0, den = 0.0, mx = 0.0;
  for (std::size_t i = 0; i < field.size(); ++i) {
    if (!(1.0 - transmittance[i] > 0.01)) continue;
    double d = double(field[i]) - double(reference[i]);
    num += d * d;
    den += double(reference[i]) * double(reference[i]);
    mx = std::max(mx, std::abs(d) * unitPixels);
  }
  return {den > 0.0 ? std::sqrt(num / den) : 0.0, mx};
}

}  // namespace plume::features
