#include "learn/orientation_smoothing.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "features/basis_fields.h"
#include "features/spectral_smoother.h"
#include "util/error.h"
#include "util/hash.h"
#include "util/parallel.h"

namespace plume::learn {

namespace {

features::BasisSmoothingSettings solverSettings(double fps, const OrientationSmoothingSettings& s) {
  features::BasisSmoothingSettings b;
  b.lambdaSpatial = s.lambdaSpatial;
  b.lambdaTemporal = s.lambdaTemporal;
  b.framesPerSecond = fps;
  b.frameStep = 1;
  b.windowRadius = s.windowRadius;
  b.windowTolerance = s.windowTolerance;
  return b;
}

}  // namespace

void OrientationSmoothingSettings::validate() const {
  validateRanges(*this, orientationSmoothingSettingsFields(), "orientation smoothing");
}

const std::vector<SettingsField<OrientationSmoothingSettings>>& orientationSmoothingSettingsFields() {
  using S = OrientationSmoothingSettings;
  static const std::vector<SettingsField<S>> fields = {
      {"enabled", &S::enabled},
      {"lambda_spatial", &S::lambdaSpatial, rangeAtLeast(0)},
      {"lambda_temporal", &S::lambdaTemporal, rangeAtLeast(0)},
      {"window_radius", &S::windowRadius, rangeClosed(-1, 1000)},
      {"window_tolerance", &S::windowTolerance, rangeOpen(0, 1)},
      {"noise", &S::noise, rangeClosed(0, 0.1)},
      {"seed", &S::seed, rangeClosed(0, 2147483647.0)},
  };
  return fields;
}

OrientationSmoother::OrientationSmoother(int width, int height, double fps, const OrientationSmoothingSettings& s)
    : width_(width), height_(height), settings_(s) {
  s.validate();
  if (width < 1 || height < 1)
    throw InputError(fmt::format("orientation smoothing: bad image size {}×{}", width, height));
  if (!(fps > 0.0 && std::isfinite(fps)))
    throw InputError(fmt::format("orientation smoothing: frame rate {} must be > 0", fps), {.key = "fps"});
  if (!s.enabled) return;
  const features::BasisSmoothingSettings b = solverSettings(fps, s);
  radius_ = features::temporalWindowRadius(b);
  solver_ = std::make_unique<features::SpectralWindowSmoother>(width, height, b);
}

OrientationSmoother::~OrientationSmoother() = default;

std::pair<int, int> OrientationSmoother::window(int frame, int shotFirst, int shotLast) const {
  return {std::max(shotFirst, frame - radius_), std::min(shotLast, frame + radius_)};
}

OrientationSpectra OrientationSmoother::spectra(const OrientationFrame& raw, int frame, const RunContext& ctx) const {
  const std::size_t n = std::size_t(width_) * height_;
  if (raw.x.size() != n || raw.y.size() != n)
    throw InputError(fmt::format("orientation smoothing: frame {} has {} values, expected {}×{}", frame, raw.x.size(),
                                 width_, height_),
                     {.frame = frame});
  if (!solver_) throw InternalError("orientation smoothing is disabled: no spectra");
  OrientationFrame noisy = raw;
  const double a = settings_.noise;
  if (a > 0.0)
    for (std::size_t p = 0; p < n; ++p) {
      Rng rng(hashValues({std::uint64_t(settings_.seed), 0x0713u, std::uint64_t(std::int64_t(frame)), std::uint64_t(p)}));
      noisy.x[p] += float(rng.uniform(-a, a));
      noisy.y[p] += float(rng.uniform(-a, a));
    }
  OrientationSpectra s;
  parallelFor(ctx, 0, 2, [&](std::int64_t c) {
    if (c == 0)
      s.x = solver_->forward(noisy.x);
    else
      s.y = solver_->forward(noisy.y);
  });
  return s;
}

OrientationFrame OrientationSmoother::smooth(const std::vector<const OrientationSpectra*>& window, std::size_t centre,
                                             const RunContext& ctx) const {
  if (!solver_) throw InternalError("orientation smoothing is disabled: nothing to solve");
  if (window.empty() || centre >= window.size())
    throw InputError(fmt::format("orientation smoothing: centre {} of a {}-frame window", centre, window.size()));
  std::vector<const std::vector<float>*> sx, sy;
  for (const OrientationSpectra* s : window) {
    if (!s) throw InputError("orientation smoothing: a window frame is missing");
    sx.push_back(&s->x);
    sy.push_back(&s->y);
  }
  OrientationFrame out;
  parallelFor(ctx, 0, 2, [&](std::int64_t c) {
    if (c == 0)
      out.x = solver_->solveCentre(sx, centre);
    else
      out.y = solver_->solveCentre(sy, centre);
  });
  for (std::size_t p = 0; p < out.x.size(); ++p) {
    const double len = std::hypot(double(out.x[p]), double(out.y[p])) + 1e-16;
    out.x[p] = float(out.x[p] / len);
    out.y[p] = float(out.y[p] / len);
  }
  return out;
}

OrientationStream::OrientationStream(const OrientationSmoother& smoother, int shotFirst, int shotLast, RawSource raw)
    : smoother_(smoother), first_(shotFirst), last_(shotLast), raw_(std::move(raw)), lastOutput_(shotFirst - 1) {
  if (shotLast < shotFirst)
    throw InputError(fmt::format("orientation smoothing: empty shot {}–{}", shotFirst, shotLast));
}

OrientationFrame OrientationStream::next(int frame, const RunContext& ctx) {
  if (frame < first_ || frame > last_)
    throw InputError(fmt::format("frame {} is outside the shot {}–{}", frame, first_, last_), {.frame = frame});
  if (frame <= lastOutput_)
    throw InputError(fmt::format("orientation frames must ascend: {} after {}", frame, lastOutput_), {.frame = frame});
  lastOutput_ = frame;
  if (!smoother_.settings().enabled) {
    ++pulled_;
    return raw_(frame);
  }
  const auto [a, b] = smoother_.window(frame, first_, last_);
  ring_.erase(ring_.begin(), ring_.lower_bound(a));  // later windows start at a or after
  std::vector<const OrientationSpectra*> window;
  for (int f = a; f <= b; ++f) {
    auto it = ring_.find(f);
    if (it == ring_.end()) {
      ctx.cancel.check();
      const OrientationFrame r = raw_(f);
      ++pulled_;
      it = ring_.emplace(f, smoother_.spectra(r, f, ctx)).first;
    }
    window.push_back(&it->second);
  }
  return smoother_.smooth(window, std::size_t(frame - a), ctx);
}

double meanAngleChange(const OrientationFrame& a, const OrientationFrame& b) {
  double sum = 0.0, count = 0.0;
  const std::size_t n = std::min(a.x.size(), b.x.size());
  for (std::size_t p = 0; p < n; ++p) {
    const double la = std::hypot(a.x[p], a.y[p]), lb = std::hypot(b.x[p], b.y[p]);
    if (!(la > 0.5 && lb > 0.5)) continue;
    const double c = (double(a.x[p]) * b.x[p] + double(a.y[p]) * b.y[p]) / (la * lb);
    sum += std::acos(std::clamp(c, -1.0, 1.0));
    count += 1.0;
  }
  return count > 0.0 ? sum / count : 0.0;
}

}  // namespace plume::learn
