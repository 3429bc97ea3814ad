#include "project/validation.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "learn/color_model.h"
#include "learn/densify.h"
#include "learn/transfer.h"
#include "util/error.h"

namespace plume::project {

const learn::ExemplarAnnotation* paintedValidationExemplar(const Project& p) {
  if (!p.validationFrame) return nullptr;
  const learn::ExemplarAnnotation* e = p.exemplar(*p.validationFrame);
  return e && !e->color.empty() && !e->strokes.empty() ? e : nullptr;
}

ValidationError validationError(const learn::Style& style, const learn::FeatureStack& stack,
                                const learn::ExemplarAnnotation& e, const RunContext& ctx,
                                const learn::DenseAnnotation* dense) {
  const ErrorContext where{.frame = e.frame};
  const int W = stack.width, H = stack.height;
  if (e.color.width != W || e.color.height != H)
    throw InputError(fmt::format("the validation frame's painting is {}×{}, its features {}×{}", e.color.width,
                                 e.color.height, W, H),
                     where);
  const learn::TransferredFields a = learn::transferFrame(style, stack, ctx, where);
  if (dense && (dense->width != W || dense->height != H))
    throw InternalError("a densified annotation of another size was given");
  const learn::DenseAnnotation own = dense ? learn::DenseAnnotation{} : learn::densifyAnnotations(e.strokes, W, H, {}, ctx, where);
  const learn::DenseAnnotation& truth = dense ? *dense : own;
  const bool masked = !e.mask.empty() && e.mask.width == W && e.mask.height == H;
  ValidationError r{.frame = e.frame};
  const std::size_t n = std::size_t(W) * H;
  for (std::size_t i = 0; i < n; ++i) {
    const float* paint = &e.color.pixels[i * std::size_t(e.color.channels)];
    const float coverage = masked ? e.mask.pixels[i * std::size_t(e.mask.channels)]
                                  : (e.color.channels == 4 ? paint[3] : 1.0f);
    if (!(coverage > 0.5f)) continue;
    const float painted[3] = {paint[0], paint[std::min(1, e.color.channels - 1)], paint[std::min(2, e.color.channels - 1)]};
    r.colorDeltaE += learn::deltaE(&a.color[i * 4], painted);
    r.widthRelative += std::abs(a.strokeWidth[i] - truth.strokeWidth[i]) / truth.strokeWidth[i];
    r.lengthRelative += std::abs(a.strokeLength[i] - truth.strokeLength[i]) / truth.strokeLength[i];
    const double dot = std::clamp(double(a.orientationX[i]) * truth.orientationX[i] +
                                      double(a.orientationY[i]) * truth.orientationY[i],
                                  -1.0, 1.0);
    r.orientationDegrees += std::acos(dot) * 180.0 / std::numbers::pi;
    ++r.pixels;
  }
  if (r.pixels == 0) throw InputError("the validation frame has no painted pixel to compare", where);
  const double count = double(r.pixels);
  r.colorDeltaE /= count;
  r.widthRelative /= count;
  r.lengthRelative /= count;
  r.orientationDegrees /= count;
  return r;
}

json::Json toJson(const ValidationError& e) {
  return {{"frame", e.frame},
          {"pixels", e.pixels},
          {"color_delta_e", e.colorDeltaE},
          {"width_relative_error", e.widthRelative},
          {"length_relative_error", e.lengthRelative},
          {"orientation_error_degrees", e.orientationDegrees}};
}

}  // namespace plume::project
