#include "learn/densify.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include <Eigen/Dense>
#include <glm/glm.hpp>

#include "features/image_ops.h"
#include "util/error.h"
#include "util/hash.h"
#include "util/parallel.h"

namespace plume::learn {
namespace {

/// Interpolant of one coordinate over parameters t (strictly increasing, t_0 = 0, t_{m−1} = 1):
/// Lagrange through ≤ 4 points, the not-a-knot cubic spline beyond.
class Interpolant {
 public:
  Interpolant(std::vector<double> t, std::vector<double> y) : t_(std::move(t)), y_(std::move(y)) {
    const std::size_t m = t_.size();
    if (m < 5) return;
    // Second derivatives M of the cubic spline; not-a-knot: M''' continuous at t_1 and t_{m−2}.
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(Eigen::Index(m), Eigen::Index(m));
    Eigen::VectorXd b = Eigen::VectorXd::Zero(Eigen::Index(m));
    auto h = [&](std::size_t i) { return t_[i + 1] - t_[i]; };
    for (std::size_t i = 1; i + 1 < m; ++i) {
      const auto r = Eigen::Index(i);
      A(r, r - 1) = h(i - 1);
      A(r, r) = 2.0 * (h(i - 1) + h(i));
      A(r, r + 1) = h(i);
      b(r) = 6.0 * ((y_[i + 1] - y_[i]) / h(i) - (y_[i] - y_[i - 1]) / h(i - 1));
    }
    A(0, 0) = h(1);
    A(0, 1) = -(h(0) + h(1));
    A(0, 2) = h(0);
    const auto e = Eigen::Index(m - 1);
    A(e, e - 2) = h(m - 2);
    A(e, e - 1) = -(h(m - 3) + h(m - 2));
    A(e, e) = h(m - 3);
    Eigen::VectorXd M = A.partialPivLu().solve(b);
    second_.assign(M.data(), M.data() + M.size());
  }

  double operator()(double x) const {
    const std::size_t m = t_.size();
    if (m < 5) {  // the polynomial of degree m − 1 through the points
      double v = 0.0;
      for (std::size_t i = 0; i < m; ++i) {
        double l = 1.0;
        for (std::size_t j = 0; j < m; ++j)
          if (j != i) l *= (x - t_[j]) / (t_[i] - t_[j]);
        v += l * y_[i];
      }
      return v;
    }
    std::size_t i = std::size_t(std::upper_bound(t_.begin(), t_.end(), x) - t_.begin());
    i = std::clamp<std::size_t>(i, 1, m - 1) - 1;
    const double h = t_[i + 1] - t_[i], a = (t_[i + 1] - x) / h, c = (x - t_[i]) / h;
    return a * y_[i] + c * y_[i + 1] + ((a * a * a - a) * second_[i] + (c * c * c - c) * second_[i + 1]) * h * h / 6.0;
  }

 private:
  std::vector<double> t_, y_, second_;
};

/// Adds Σ_i √(xPart_i[x] + yPart_i)·c_i,k to sums[k·ew + x] for every x of a row (the
/// densification's hot loop; the AVX2 clone doubles the square roots per instruction).
__attribute__((target_clones("avx2", "default"))) void accumulateRow(const double* __restrict xPart,
                                                                     const double* __restrict yPart,
                                                                     const double* __restrict weights, long n,
                                                                     int ew, double* __restrict sums) {
  double* __restrict v0 = sums;
  double* __restrict v1 = v0 + ew;
  double* __restrict v2 = v1 + ew;
  double* __restrict v3 = v2 + ew;
  for (long i = 0; i < n; ++i) {
    const double* __restrict xp = xPart + i * ew;
    const double y = yPart[i], c0 = weights[4 * i], c1 = weights[4 * i + 1], c2 = weights[4 * i + 2],
                 c3 = weights[4 * i + 3];
    for (int x = 0; x < ew; ++x) {
      const double w = std::sqrt(xp[x] + y);
      v0[x] += w * c0;
      v1[x] += w * c1;
      v2[x] += w * c2;
      v3[x] += w * c3;
    }
  }
}

struct Centre {
  glm::dvec2 position;
  double target[4];  // u_x, u_y (y down), length, width
};

}  // namespace

void DensifySettings::validate() const {
  auto bad = [](const char* name, double v) {
    throw InputError(fmt::format("densify setting {} = {} is out of range", name, v), {.key = name});
  };
  if (maxSamples < 1) bad("max_samples", maxSamples);
  if (!(smooth >= 0.0 && std::isfinite(smooth))) bad("smooth", smooth);
  if (!(minPixels >= 0.0 && std::isfinite(minPixels))) bad("min_pixels", minPixels);
  if (!(maxValue > 0.0 && std::isfinite(maxValue))) bad("max_value", maxValue);
}

bool resampleStroke(const StrokeAnnotation& stroke, StrokeSamples& out, std::string* reason) {
  std::vector<glm::dvec2> p;
  for (const glm::dvec2& q : stroke.points) {
    if (!std::isfinite(q.x) || !std::isfinite(q.y)) {
      if (reason) *reason = "a vertex is not finite";
      return false;
    }
    if (p.empty() || glm::length(q - p.back()) > 1e-9) p.push_back(q);
  }
  if (p.size() < 2) {
    if (reason) *reason = fmt::format("{} distinct vertex(es), 2 needed", p.size());
    return false;
  }
  if (!(stroke.width > 0.0 && std::isfinite(stroke.width))) {
    if (reason) *reason = fmt::format("width {} is not positive", stroke.width);
    return false;
  }
  const std::size_t m = p.size();
  std::vector<double> t(m, 0.0), xs(m), ys(m);
  for (std::size_t i = 1; i < m; ++i) t[i] = t[i - 1] + glm::length(p[i] - p[i - 1]);
  const double total = t.back();
  for (std::size_t i = 0; i < m; ++i) {
    t[i] /= total;
    xs[i] = p[i].x;
    ys[i] = p[i].y;
  }
  t.back() = 1.0;
  const Interpolant fx(t, xs), fy(t, ys);
  auto at = [&](double s) { return glm::dvec2(fx(s), fy(s)); };
  const std::size_t n = 2 * m;
  out = {};
  out.width = stroke.width;
  for (std::size_t j = 0; j < n; ++j) {
    const double s = double(j) / double(n - 1);
    out.positions.push_back(at(s));
    const glm::dvec2 d = at(std::min(s + 0.001, 1.0)) - at(std::max(s - 0.001, 0.0));
    out.tangents.push_back(d / (glm::length(d) + 1e-10));
  }
  for (std::size_t j = 1; j < n; ++j) out.length += glm::length(out.positions[j] - out.positions[j - 1]);
  return true;
}

std::vector<float> resizeLinear(const std::vector<float>& src, int sw, int sh, int dw, int dh) {
  return features::resizeBilinear(src, sw, sh, dw, dh);
}

DenseAnnotation densifyAnnotations(const std::vector<StrokeAnnotation>& strokes, int W, int H,
                                   const DensifySettings& settings, const RunContext& ctx,
                                   const ErrorContext& where) {
  settings.validate();
  if (W < 2 || H < 2) throw InputError(fmt::format("annotation image size {}×{} is too small", W, H), where);
  DenseAnnotation out;
  out.width = W;
  out.height = H;
  // Samples of every usable stroke; coincident centres merged (targets averaged).
  std::map<std::pair<double, double>, std::pair<Centre, int>> merged;
  std::vector<std::pair<double, double>> order;
  for (std::size_t i = 0; i < strokes.size(); ++i) {
    StrokeSamples s;
    std::string reason;
    if (!resampleStroke(strokes[i], s, &reason)) {
      out.warnings.push_back(fmt::format("stroke {} skipped: {}", i, reason));
      continue;
    }
    ++out.strokesUsed;
    for (std::size_t j = 0; j < s.positions.size(); ++j) {
      const std::pair<double, double> key{s.positions[j].x, s.positions[j].y};
      auto [it, inserted] = merged.try_emplace(key);
      auto& [c, count] = it->second;
      if (inserted) {
        c.position = s.positions[j];
        order.push_back(key);
      }
      const double t[4] = {s.tangents[j].x, s.tangents[j].y, s.length, s.width};
      for (int k = 0; k < 4; ++k) c.target[k] += t[k];
      ++count;
    }
  }
  if (out.strokesUsed == 0)
    throw InputError(fmt::format("no usable stroke among {} annotation(s){}", strokes.size(),
                                 out.warnings.empty() ? "" : ": " + out.warnings.front()),
                     where);
  std::vector<Centre> centres;
  int duplicates = 0;
  for (const auto& key : order) {
    auto& [c, count] = merged.at(key);
    if (count > 1) ++duplicates;
    for (double& v : c.target) v /= count;
    centres.push_back(c);
  }
  if (duplicates > 0)
    out.warnings.push_back(fmt::format("{} coincident sample(s) of different strokes merged", duplicates));
  if (int(centres.size()) > settings.maxSamples) {
    Rng rng(hashValues({settings.seed, 0x5AB5u}));
    for (std::size_t i = centres.size() - 1; i > 0; --i) std::swap(centres[i], centres[rng.nextU64() % (i + 1)]);
    centres.resize(std::size_t(settings.maxSamples));
  }
  const Eigen::Index n = Eigen::Index(centres.size());
  out.centres = int(n);
  // ε: the average node spacing over the nonzero extents.
  glm::dvec2 lo(1e300), hi(-1e300);
  for (const Centre& c : centres) {
    lo = glm::min(lo, c.position);
    hi = glm::max(hi, c.position);
  }
  double prod = 1.0;
  int dims = 0;
  for (int k = 0; k < 2; ++k)
    if (hi[k] - lo[k] > 0.0) {
      prod *= hi[k] - lo[k];
      ++dims;
    }
  const double eps = dims > 0 ? std::pow(prod / double(n), 1.0 / dims) : 1.0;
  auto phi = [eps](double r) { return std::sqrt((r / eps) * (r / eps) + 1.0); };
  Eigen::MatrixXd A(n, n);
  Eigen::MatrixXd Y(n, 4);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) A(i, j) = phi(glm::length(centres[i].position - centres[j].position));
    A(i, i) -= settings.smooth;
    for (int k = 0; k < 4; ++k) Y(i, k) = centres[std::size_t(i)].target[k];
  }
  const Eigen::MatrixXd C = A.partialPivLu().solve(Y);
  if (!C.allFinite())
    throw InputError(fmt::format("the exemplar's {} stroke(s) cannot be interpolated: the system of their {} samples "
                                 "is singular (samples on top of one another or a degenerate layout); redraw or "
                                 "delete the strokes of this frame",
                                 strokes.size(), n),
                     where);

  // Evaluate at half-resolution pixel centres (or every pixel), in normalised coordinates.
  const int ew = settings.halfResolution ? std::max(1, W / 2) : W;
  const int eh = settings.halfResolution ? std::max(1, H / 2) : H;
  const double norm = 1.0 / double(std::max(W, H) - 1);
  std::vector<float> field[4];
  for (auto& f : field) f.resize(std::size_t(ew) * eh);
  // Φ(q, centres)·C a row of evaluation points at a time: φ² = dx²/ε² + dy²/ε² + 1, where the
  // x part is the same in every row (computed once, centre-major) and the y part the same along
  // a row; the sums run along the row, so the loop over x vectorises.
  auto pixelX = [&](int x) { return settings.halfResolution ? (double(x) + 0.5) * double(W) / ew - 0.5 : double(x); };
  auto pixelY = [&](int y) { return settings.halfResolution ? (double(y) + 0.5) * double(H) / eh - 0.5 : double(y); };
  const double inv2 = 1.0 / (eps * eps);
  std::vector<double> xPart(std::size_t(n) * ew);
  for (Eigen::Index i = 0; i < n; ++i)
    for (int x = 0; x < ew; ++x) {
      const double dx = pixelX(x) * norm - centres[std::size_t(i)].position.x;
      xPart[std::size_t(i) * ew + x] = dx * dx * inv2 + 1.0;
    }
  std::vector<double> weights(4 * std::size_t(n));  // centre-major
  for (Eigen::Index i = 0; i < n; ++i)
    for (int k = 0; k < 4; ++k) weights[4 * std::size_t(i) + k] = C(i, k);
  parallelFor(ctx, 0, eh, [&](std::int64_t y) {
    std::vector<double> sums(4 * std::size_t(ew), 0.0), yPart(static_cast<std::size_t>(n));
    const double qy = pixelY(int(y)) * norm;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double dy = qy - centres[std::size_t(i)].position.y;
      yPart[std::size_t(i)] = dy * dy * inv2;
    }
    accumulateRow(xPart.data(), yPart.data(), weights.data(), long(n), ew, sums.data());
    for (int k = 0; k < 4; ++k)
      for (int x = 0; x < ew; ++x) field[k][std::size_t(y) * ew + x] = float(sums[std::size_t(k) * ew + x]);
  });
  if (ew != W || eh != H)
    for (auto& f : field) f = resizeLinear(f, ew, eh, W, H);
  const double minValue = settings.minPixels / double(std::max(W, H));
  const std::size_t count = std::size_t(W) * H;
  out.orientationX.resize(count);
  out.orientationY.resize(count);
  out.strokeLength.resize(count);
  out.strokeWidth.resize(count);
  for (std::size_t p = 0; p < count; ++p) {
    const double ux = field[0][p], uy = field[1][p];
    const double len = std::hypot(ux, uy) + 1e-10;
    out.orientationX[p] = float(ux / len);
    out.orientationY[p] = float(-uy / len);  // y down → y up
    out.strokeLength[p] = float(std::clamp(double(field[2][p]), minValue, settings.maxValue));
    out.strokeWidth[p] = float(std::clamp(double(field[3][p]), minValue, settings.maxValue));
  }
  return out;
}

}  // namespace plume::learn
