#include "strokes/fields.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace plume::strokes {

namespace {

ErrorContext withKey(const ErrorContext& ctx, const char* key) {
  ErrorContext c = ctx;
  c.key = key;
  return c;
}

void checkSize(std::size_t size, std::size_t expected, bool mayBeEmpty, const char* name, const ErrorContext& ctx) {
  if (size == expected || (mayBeEmpty && size == 0)) return;
  throw InputError(fmt::format("stroke field {} has {} values, expected {}{}", name, size, expected,
                               mayBeEmpty ? " (or none)" : ""),
                   withKey(ctx, name));
}

void checkFinite(const std::vector<float>& v, int width, int channels, bool nonNegative, const char* name,
                 const ErrorContext& ctx) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    const bool bad = !std::isfinite(v[i]) || (nonNegative && v[i] < 0.0f);
    if (!bad) continue;
    const std::size_t pixel = i / std::size_t(channels);
    throw InputError(fmt::format("stroke field {} is {} at pixel ({}, {}) (column, row from the top)", name,
                                 std::isfinite(v[i]) ? fmt::format("negative ({})", v[i]) : fmt::format("{}", v[i]),
                                 pixel % std::size_t(width), pixel / std::size_t(width)),
                     withKey(ctx, name));
  }
}

}  // namespace

void StrokeFields::validate(const ErrorContext& ctx) const {
  if (width < 1 || height < 1)
    throw InputError(fmt::format("stroke fields have size {}×{}", width, height), withKey(ctx, "width"));
  const std::size_t n = std::size_t(width) * height;
  checkSize(color.size(), 4 * n, false, "color", ctx);
  checkSize(strokeWidth.size(), n, false, "width", ctx);
  checkSize(strokeLength.size(), n, false, "length", ctx);
  checkSize(orientationX.size(), n, false, "orientation_x", ctx);
  checkSize(orientationY.size(), n, false, "orientation_y", ctx);
  checkSize(velocityU.size(), n, true, "velocity_u", ctx);
  checkSize(velocityV.size(), velocityU.empty() ? 0 : n, false, "velocity_v", ctx);
  checkSize(mask.size(), n, true, "mask", ctx);
  checkSize(labels.size(), n, true, "labels", ctx);
  checkFinite(color, width, 4, false, "color", ctx);
  checkFinite(strokeWidth, width, 1, true, "width", ctx);
  checkFinite(strokeLength, width, 1, true, "length", ctx);
  checkFinite(orientationX, width, 1, false, "orientation_x", ctx);
  checkFinite(orientationY, width, 1, false, "orientation_y", ctx);
  checkFinite(velocityU, width, 1, false, "velocity_u", ctx);
  checkFinite(velocityV, width, 1, false, "velocity_v", ctx);
  checkFinite(mask, width, 1, false, "mask", ctx);
}

FieldSampler::FieldSampler(const StrokeFields& fields)
    : fields_(&fields), m_(double(std::max(fields.width, fields.height))) {}

std::size_t FieldSampler::nearest(glm::dvec2 p) const {
  const double fx = std::floor(m_ * p.x), fy = std::floor(m_ * p.y);
  const int w = fields_->width, h = fields_->height;
  // NaN positions fall to pixel 0 rather than to undefined behaviour.
  const int i = fx >= 0.0 ? int(std::min(fx, double(w - 1))) : 0;
  const int j = fy >= 0.0 ? int(std::min(fy, double(h - 1))) : 0;
  return std::size_t(h - 1 - j) * w + i;
}

glm::vec4 FieldSampler::color(glm::dvec2 p) const {
  const float* c = &fields_->color[4 * nearest(p)];
  return {c[0], c[1], c[2], c[3]};
}

glm::dvec2 FieldSampler::velocity(glm::dvec2 p) const {
  if (fields_->velocityU.empty()) return {0.0, 0.0};
  return bilinear(fields_->velocityU, fields_->velocityV, p);
}

glm::dvec2 FieldSampler::bilinear(const std::vector<float>& fx, const std::vector<float>& fy, glm::dvec2 p) const {
  const int w = fields_->width, h = fields_->height;
  double cx = m_ * p.x - 0.5, cy = m_ * p.y - 0.5;
  if (!std::isfinite(cx) || !std::isfinite(cy)) return {NAN, NAN};
  cx = std::clamp(cx, -1.0, double(w));
  cy = std::clamp(cy, -1.0, double(h));
  const double flx = std::floor(cx), fly = std::floor(cy);
  const double ax = cx - flx, ay = cy - fly;
  const int i0 = std::clamp(int(flx), 0, w - 1), i1 = std::clamp(int(flx) + 1, 0, w - 1);
  const int j0 = std::clamp(int(fly), 0, h - 1), j1 = std::clamp(int(fly) + 1, 0, h - 1);
  const std::size_t r0 = std::size_t(h - 1 - j0) * w, r1 = std::size_t(h - 1 - j1) * w;
  auto lerp2 = [&](const std::vector<float>& f) {
    return (1.0 - ay) * ((1.0 - ax) * f[r0 + i0] + ax * f[r0 + i1]) + ay * ((1.0 - ax) * f[r1 + i0] + ax * f[r1 + i1]);
  };
  return {lerp2(fx), lerp2(fy)};
}

}  // namespace plume::strokes
