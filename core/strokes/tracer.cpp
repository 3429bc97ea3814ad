#include "strokes/tracer.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>
#include <glm/geometric.hpp>

#include "util/hash.h"

namespace plume::strokes {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDtCap = 1e4;               // spec §2: a larger dt means the field is ~zero
constexpr double kBracketAccuracy = 1e-3;    // relative width of a converged dt bracket
constexpr double kUnnormalizedSq = 1.05;     // |d|² above this is normalised
constexpr std::size_t kMaxPoints = 1u << 16; // safety net against pathological length fields
constexpr int kMaxBisections = 256;

/// The traced direction at p, or false when it is not finite.
struct Direction {
  double sign, c, s;
  bool operator()(const FieldSampler& f, glm::dvec2 p, glm::dvec2& d) const {
    const glm::dvec2 o = sign * f.orientation(p);
    d = {c * o.x + s * o.y, -s * o.x + c * o.y};
    if (!std::isfinite(d.x) || !std::isfinite(d.y)) return false;
    const double n2 = glm::dot(d, d);
    if (n2 > kUnnormalizedSq) d /= std::sqrt(n2);
    return true;
  }
};

}  // namespace

AnchorRandoms anchorRandoms(const StrokeSettings& settings, std::uint64_t anchorId) {
  Rng rng(hashValues({std::uint64_t(settings.seed), 0x616e63686f72ull /* "anchor" */, anchorId}));
  AnchorRandoms r;
  for (float& v : r) v = std::min(float(rng.uniform()), 0.99999994f);
  return r;
}

HalfStroke traceHalfStroke(const FieldSampler& fields, const StrokeSettings& settings, glm::dvec2 start, double sign,
                           double thetaRad, double k, int label0) {
  const Direction dir{sign, std::cos(thetaRad), std::sin(thetaRad)};
  const double h = settings.strokeStepLength, a = settings.strokeStepLengthAccuracy;
  HalfStroke half;
  half.points.push_back(start);
  double target = k * fields.strokeLength(start);
  int samples = 1;
  glm::dvec2 q = start;
  while (half.points.size() < kMaxPoints) {
    glm::dvec2 d0;
    if (!dir(fields, q, d0)) return half;
    // Released code starts every bracket at dt = 1; starting at h/|d| needs far fewer bisections
    // and accepts the same steps (the acceptance test is unchanged).
    const double n0 = glm::length(d0);
    double lo = 0.0, mid = n0 > 1e-12 ? h / n0 : 1.0, hi = mid;
    bool accepted = false;
    glm::dvec2 next{0.0};
    double delta = 0.0;
    for (int it = 0; it < kMaxBisections; ++it) {
      glm::dvec2 d1, d2;
      const glm::dvec2 q1 = q + mid * d0;
      if (!dir(fields, q1, d1)) return half;
      const glm::dvec2 q2 = 0.75 * q + 0.25 * q1 + 0.25 * mid * d1;
      if (!dir(fields, q2, d2)) return half;
      next = (1.0 / 3.0) * q + (2.0 / 3.0) * q2 + (2.0 / 3.0) * mid * d2;
      delta = glm::length(next - q);
      const bool converged = std::abs(hi - lo) < kBracketAccuracy * 0.5 * (hi + lo);
      if (std::abs(delta - h) < a * h || (converged && std::abs(delta - h) < 0.8 * h)) {
        accepted = true;
        break;
      }
      if (converged) {  // abrupt change of the field: the whole half-stroke is dropped
        half.points.assign(1, start);
        half.length = 0.0;
        return half;
      }
      if (delta < h) {
        if (mid >= hi) {
          lo = mid;
          mid *= 2.0;
          hi = mid;
        } else {
          lo = mid;
          mid = 0.5 * (mid + hi);
        }
      } else if (mid <= lo) {
        hi = mid;
        mid *= 0.5;
        lo = mid;
      } else {
        hi = mid;
        mid = 0.5 * (lo + mid);
      }
      if (lo >= kDtCap) return half;  // (near) zero field
    }
    if (!accepted) return half;
    half.length += delta;
    q = next;
    half.points.push_back(q);
    if (fields.mask(q) < 0.5f || fields.label(q) != label0) return half;
    target = (target * samples + k * fields.strokeLength(q)) / (samples + 1);
    ++samples;
    if (half.length >= target) return half;
  }
  return half;
}

namespace {

/// Least-squares fit of the corner colours (strokes/stroke.h) to the colour field sampled at the
/// centre line's points and at the ribbon's two sides beside them (v = 0, ½, 1), the samples
/// outside the mask left out; the corners are clamped to [0, 1] and `color` becomes the
/// centre's colour (alpha stays the anchor's: coverage and visibility use one alpha per
/// stroke). Leaves the stroke one-coloured when the samples do not determine the fit.
void fitCornerColors(const FieldSampler& fields, Stroke& stroke) {
  const std::size_t n = stroke.points.size();
  std::vector<double> s(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) s[i] = s[i - 1] + double(glm::length(stroke.points[i] - stroke.points[i - 1]));
  if (!(s[n - 1] > 0.0)) return;
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  Eigen::Matrix<double, 4, 3> B = Eigen::Matrix<double, 4, 3>::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    // The ribbon's averaged tangent at point i (as makeRibbon), its side B = T rotated by −90°.
    const glm::dvec2 a(stroke.points[i > 0 ? i - 1 : i]), b(stroke.points[i + 1 < n ? i + 1 : i]);
    const glm::dvec2 d = b - a;
    const double len = glm::length(d);
    if (!(len > 0.0)) continue;
    const glm::dvec2 side = glm::dvec2(d.y, -d.x) / len;
    for (double v : {0.0, 0.5, 1.0}) {
      const glm::dvec2 p = glm::dvec2(stroke.points[i]) + (v - 0.5) * double(stroke.width) * side;
      if (fields.mask(p) < 0.5f) continue;
      const auto w = cornerWeights(float(s[i] / s[n - 1]), float(v));
      const Eigen::Vector4d phi(w[0], w[1], w[2], w[3]);
      const glm::vec4 c = fields.color(p);
      A += phi * phi.transpose();
      B += phi * Eigen::RowVector3d(c.r, c.g, c.b);
    }
  }
  const Eigen::LDLT<Eigen::Matrix4d> ldlt(A);
  if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-6)) return;
  const Eigen::Matrix<double, 4, 3> X = ldlt.solve(B);
  CornerColors corners;
  for (int k = 0; k < 4; ++k)
    corners[std::size_t(k)] = glm::clamp(glm::vec3(float(X(k, 0)), float(X(k, 1)), float(X(k, 2))), glm::vec3(0.0f),
                                         glm::vec3(1.0f));
  stroke.corners = corners;
  stroke.color = colorAt(stroke, 0.5f, 0.5f);
}

}  // namespace

bool buildStroke(const FieldSampler& fields, const StrokeSettings& settings, const BrushAtlas& brush,
                 glm::vec2 position, const AnchorRandoms& r, std::uint64_t anchorId, Stroke& out) {
  const glm::dvec2 c(position);
  if (!std::isfinite(c.x) || !std::isfinite(c.y) || fields.mask(c) < 0.5f) return false;
  const double width = double(fields.strokeWidth(c)) * settings.widthFactor *
                       (1.0 - (2.0 * r[2] - 1.0) * settings.widthRandomFactorRelative);
  if (!(width > 0.0)) return false;
  const double theta =
      (2.0 * r[0] - 1.0) * settings.angularRandomOffsetDeg * settings.randomOffsetFactor * kPi / 180.0;
  const double k = 0.5 * settings.lengthFactor * (1.0 - (2.0 * r[1] - 1.0) * settings.lengthRandomFactorRelative);
  const int label0 = fields.label(c);
  const HalfStroke fwd = traceHalfStroke(fields, settings, c, +1.0, theta, k, label0);
  const HalfStroke bwd = traceHalfStroke(fields, settings, c, -1.0, theta, k, label0);
  if (fwd.points.size() + bwd.points.size() - 1 <= 1) return false;

  out.anchorId = anchorId;
  out.points.clear();
  out.points.reserve(fwd.points.size() + bwd.points.size() - 1);
  for (std::size_t i = bwd.points.size(); i-- > 1;) out.points.emplace_back(bwd.points[i]);
  for (const glm::dvec2& p : fwd.points) out.points.emplace_back(p);
  out.width = float(width);
  out.color = fields.color(c);
  out.corners.reset();
  if (settings.colorGradient) fitCornerColors(fields, out);
  out.length = float(fwd.length + bwd.length);
  const int variants = std::max(1, brush.variants), levels = std::max(1, brush.lengthLevels);
  out.texId = std::clamp(int(std::floor(double(r[3]) * variants)), 0, variants - 1);
  // Spec §5.1 with the tile aspect as a real number (the released code divides integers).
  const double tileRatio = brush.tileHeight() > 0 ? double(brush.tileWidth()) / brush.tileHeight() : 1.0;
  const double ratio = (out.length / width) / std::max(tileRatio, 1e-6);
  const int level = ratio > 0.0 ? int(std::floor(std::log2(ratio) + 0.5)) : 0;
  out.mipLevel = std::clamp(level, 0, levels - 1);
  out.texStart = float(r[4] * settings.textureStartMaxRandomOffset);
  out.texEnd = float(r[5] * settings.textureEndMaxRandomOffset);
  return true;
}

}  // namespace plume::strokes
