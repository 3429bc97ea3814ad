#include "features/basis_fields.h"

#include <algorithm>
#include <cmath>

#include "util/error.h"
#include "util/parallel.h"

namespace plume::features {

const VectorField& BasisFields::field(const std::string& name) const {
  auto it = fields.find(name);
  if (it == fields.end()) throw InternalError(fmt::format("basis field '{}' was not computed", name));
  return it->second;
}

BasisPair normalizeAndRotate(const VectorField& a, double guard) {
  BasisPair b;
  b.perp = VectorField::zeros(a.width, a.height);
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double n = std::hypot(double(a.x[i]), double(a.y[i]));
    if (n > guard && std::isfinite(n)) {
      b.perp.x[i] = float(a.x[i] / n);
      b.perp.y[i] = float(a.y[i] / n);
    }
  }
  b.para = rotateClockwise(b.perp);
  return b;
}

VectorField rotateClockwise(const VectorField& v) {
  VectorField r = VectorField::zeros(v.width, v.height);
  for (std::size_t i = 0; i < v.size(); ++i) {
    r.x[i] = v.y[i];
    r.y[i] = -v.x[i];
  }
  return r;
}

namespace {

void checkImage(const std::vector<float>* image, int width, int height, const char* name) {
  if (image && image->size() != std::size_t(width) * std::size_t(height))
    throw InputError(fmt::format("basis fields: {} has {} values, expected {}×{}", name, image->size(), width, height));
}

VectorField pack(const std::vector<float>& x, const std::vector<float>& y, int width, int height) {
  VectorField v;
  v.width = width;
  v.height = height;
  v.x = x;
  v.y = y;
  return v;
}

void addPair(BasisFields& out, std::string_view pair, const VectorField& a, double guard) {
  BasisPair b = normalizeAndRotate(a, guard);
  out.fields[std::string(pair) + "_perp"] = std::move(b.perp);
  out.fields[std::string(pair) + "_para"] = std::move(b.para);
}

}  // namespace

BasisFields computeBasisFields(const BasisSources& s, const RunContext& ctx, double normGuard) {
  const int W = s.width, H = s.height;
  if (W < 1 || H < 1) throw InputError(fmt::format("basis fields: bad size {}×{}", W, H));
  checkImage(s.lightness, W, H, "lightness");
  checkImage(s.silhouetteDistance, W, H, "silhouette distance");
  checkImage(s.normalX, W, H, "apparent normal x");
  checkImage(s.normalY, W, H, "apparent normal y");
  checkImage(s.velocityU, W, H, "velocity u");
  checkImage(s.velocityV, W, H, "velocity v");
  checkImage(s.meanFreePath, W, H, "mean free path");
  if (bool(s.normalX) != bool(s.normalY)) throw InputError("basis fields: apparent normal needs both x and y");
  if (bool(s.velocityU) != bool(s.velocityV)) throw InputError("basis fields: velocity needs both u and v");
  BasisFields out;
  out.width = W;
  out.height = H;
  if (s.lightness) {
    VectorField g = bsplineGradient(*s.lightness, W, H, ctx);
    out.intensityGradientNorm = vectorNorm(g);
    addPair(out, kBasisPairNames[0], g, normGuard);
  }
  if (s.silhouetteDistance)
    addPair(out, kBasisPairNames[1], bsplineGradient(*s.silhouetteDistance, W, H, ctx), normGuard);
  if (s.normalX) addPair(out, kBasisPairNames[2], pack(*s.normalX, *s.normalY, W, H), normGuard);
  if (s.velocityU) {
    VectorField v = pack(*s.velocityU, *s.velocityV, W, H);
    out.velocityNorm = vectorNorm(v);
    addPair(out, kBasisPairNames[3], v, normGuard);
  }
  if (s.meanFreePath) addPair(out, kBasisPairNames[4], bsplineGradient(*s.meanFreePath, W, H, ctx), normGuard);
  return out;
}

void BasisSmoothingSettings::validate() const {
  auto bad = [](const char* name, double v) {
    throw InputError(fmt::format("basis smoothing {} = {} is out of range", name, v));
  };
  if (!(lambdaSpatial >= 0.0 && std::isfinite(lambdaSpatial))) bad("lambdaSpatial", lambdaSpatial);
  if (!(lambdaTemporal >= 0.0 && std::isfinite(lambdaTemporal))) bad("lambdaTemporal", lambdaTemporal);
  if (!(framesPerSecond > 0.0 && std::isfinite(framesPerSecond))) bad("framesPerSecond", framesPerSecond);
  if (frameStep < 1) bad("frameStep", frameStep);
  if (windowRadius < -1) bad("windowRadius", windowRadius);
  if (!(windowTolerance > 0.0 && windowTolerance < 1.0)) bad("windowTolerance", windowTolerance);
  if (!(tolerance > 0.0 && tolerance < 1.0)) bad("tolerance", tolerance);
  if (maxIterations < 1) bad("maxIterations", maxIterations);
  if (!(outsideWeight > 0.0 && outsideWeight <= 1.0)) bad("outsideWeight", outsideWeight);
}

int temporalWindowRadius(const BasisSmoothingSettings& s) {
  s.validate();
  if (s.windowRadius >= 0) return s.windowRadius;
  const double dt = double(s.frameStep) / s.framesPerSecond;
  const double a = s.lambdaTemporal / (dt * dt);
  if (!(a > 0.0)) return 0;
  const double c = 1.0 + 0.5 / a;
  const double rho = c - std::sqrt(c * c - 1.0);
  if (!(rho > 0.0)) return 0;
  const double steps = std::log(s.windowTolerance) / std::log(rho);
  return std::max(0, int(std::ceil(steps - 1e-9)) - 1);
}

namespace {

/// The operator W + DᵀΛD on an F×H×W grid, applied matrix-free (7-point stencil).
struct SpaceTimeOperator {
  int width, height, frames;
  double cx, cy, ct;
  const std::vector<double>* weight;

  std::size_t size() const { return std::size_t(width) * height * frames; }
  std::int64_t lines() const { return std::int64_t(height) * frames; }

  template <typename F>
  void forLine(std::int64_t line, F&& f) const {
    const int t = int(line / height), y = int(line % height);
    f(t, y, (std::size_t(t) * height + y) * width);
  }

  void apply(const std::vector<double>& x, std::vector<double>& out, const RunContext& ctx) const {
    const std::size_t plane = std::size_t(width) * height;
    parallelFor(
        ctx, 0, lines(),
        [&](std::int64_t line) {
          forLine(line, [&](int t, int y, std::size_t row) {
            for (int i = 0; i < width; ++i) {
              const std::size_t p = row + i;
              const double v = x[p];
              double r = (*weight)[p] * v;
              if (i > 0) r += cx * (v - x[p - 1]);
              if (i + 1 < width) r += cx * (v - x[p + 1]);
              if (y > 0) r += cy * (v - x[p - width]);
              if (y + 1 < height) r += cy * (v - x[p + width]);
              if (t > 0) r += ct * (v - x[p - plane]);
              if (t + 1 < frames) r += ct * (v - x[p + plane]);
              out[p] = r;
            }
          });
        },
        4);
  }

  double diagonal(std::size_t p) const {
    const std::size_t plane = std::size_t(width) * height;
    const int t = int(p / plane), y = int((p % plane) / width), i = int(p % width);
    double d = (*weight)[p];
    d += cx * ((i > 0) + (i + 1 < width));
    d += cy * ((y > 0) + (y + 1 < height));
    d += ct * ((t > 0) + (t + 1 < frames));
    return d;
  }
};

/// Σ a·b with per-line partial sums (the result does not depend on the thread count).
double dot(const SpaceTimeOperator& op, const std::vector<double>& a, const std::vector<double>& b,
           const RunContext& ctx) {
  std::vector<double> partial(std::size_t(op.lines()), 0.0);
  parallelFor(
      ctx, 0, op.lines(),
      [&](std::int64_t line) {
        const std::size_t row = std::size_t(line) * op.width;
        double s = 0.0;
        for (int i = 0; i < op.width; ++i) s += a[row + i] * b[row + i];
        partial[std::size_t(line)] = s;
      },
      16);
  double s = 0.0;
  for (double v : partial) s += v;
  return s;
}

/// body(i) for every unknown, in parallel by grid lines.
template <typename Body>
void forEachUnknown(const SpaceTimeOperator& op, const RunContext& ctx, Body&& body) {
  parallelFor(
      ctx, 0, op.lines(),
      [&](std::int64_t line) {
        const std::size_t row = std::size_t(line) * op.width;
        for (int i = 0; i < op.width; ++i) body(row + std::size_t(i));
      },
      16);
}

/// Jacobi-preconditioned conjugate gradient from x = 0.
std::vector<double> solve(const SpaceTimeOperator& op, const std::vector<double>& b, double tolerance,
                          int maxIterations, const RunContext& ctx) {
  const std::size_t n = op.size();
  std::vector<double> x(n, 0.0), r = b, z(n), p(n), q(n), invDiag(n);
  forEachUnknown(op, ctx, [&](std::size_t i) { invDiag[i] = 1.0 / op.diagonal(i); });
  const double bNorm = std::sqrt(dot(op, b, b, ctx));
  if (!(bNorm > 0.0)) return x;
  forEachUnknown(op, ctx, [&](std::size_t i) { z[i] = invDiag[i] * r[i]; });
  p = z;
  double rz = dot(op, r, z, ctx);
  for (int it = 0; it < maxIterations; ++it) {
    op.apply(p, q, ctx);
    const double pq = dot(op, p, q, ctx);
    if (!(pq > 0.0)) break;
    const double alpha = rz / pq;
    forEachUnknown(op, ctx, [&](std::size_t i) {
      x[i] += alpha * p[i];
      r[i] -= alpha * q[i];
      z[i] = invDiag[i] * r[i];
    });
    if (std::sqrt(dot(op, r, r, ctx)) <= tolerance * bNorm) break;
    const double rzNew = dot(op, r, z, ctx);
    const double beta = rzNew / rz;
    rz = rzNew;
    forEachUnknown(op, ctx, [&](std::size_t i) { p[i] = z[i] + beta * p[i]; });
  }
  return x;
}

}  // namespace

VectorField smoothVectorWindow(const std::vector<const VectorField*>& window, std::size_t centre,
                               const BasisSmoothingSettings& settings, const RunContext& ctx,
                               const std::vector<const std::vector<float>*>& masks) {
  settings.validate();
  if (window.empty() || centre >= window.size())
    throw InputError(fmt::format("basis smoothing: centre {} of a {}-frame window", centre, window.size()));
  const int W = window[centre]->width, H = window[centre]->height;
  const std::size_t plane = std::size_t(W) * H;
  for (const VectorField* f : window)
    if (!f || f->width != W || f->height != H || f->x.size() != plane || f->y.size() != plane)
      throw InputError("basis smoothing: the window's fields differ in size");
  if (!masks.empty() && masks.size() != window.size())
    throw InputError(fmt::format("basis smoothing: {} masks for {} frames", masks.size(), window.size()));
  for (const std::vector<float>* m : masks)
    if (!m || m->size() != plane) throw InputError("basis smoothing: a mask differs in size from the fields");
  const int F = int(window.size());
  const double dt = double(settings.frameStep) / settings.framesPerSecond;
  std::vector<double> weight(plane * F, 1.0);
  if (!masks.empty())
    for (int t = 0; t < F; ++t)
      for (std::size_t i = 0; i < plane; ++i) {
        const double m = std::clamp(double((*masks[std::size_t(t)])[i]), 0.0, 1.0);
        weight[std::size_t(t) * plane + i] = settings.outsideWeight + (1.0 - settings.outsideWeight) * m;
      }
  SpaceTimeOperator op{W,
                       H,
                       F,
                       settings.lambdaSpatial * double(W) * W,
                       settings.lambdaSpatial * double(H) * H,
                       F > 1 ? settings.lambdaTemporal / (dt * dt) : 0.0,
                       &weight};
  std::vector<double> bx(plane * F), by(plane * F);
  for (int t = 0; t < F; ++t) {
    const VectorField& f = *window[std::size_t(t)];
    for (std::size_t i = 0; i < plane; ++i) {
      const double n = std::hypot(double(f.x[i]), double(f.y[i])) + 1e-16;
      const std::size_t p = std::size_t(t) * plane + i;
      bx[p] = std::isfinite(n) ? weight[p] * f.x[i] / n : 0.0;
      by[p] = std::isfinite(n) ? weight[p] * f.y[i] / n : 0.0;
    }
  }
  const std::vector<double> sx = solve(op, bx, settings.tolerance, settings.maxIterations, ctx);
  const std::vector<double> sy = solve(op, by, settings.tolerance, settings.maxIterations, ctx);
  VectorField out = VectorField::zeros(W, H);
  const std::size_t base = centre * plane;
  for (std::size_t i = 0; i < plane; ++i) {
    const double x = sx[base + i], y = sy[base + i];
    const double n = std::hypot(x, y);
    if (!(n >= kSmoothedZero)) continue;
    out.x[i] = float(x / (n + 1e-16));
    out.y[i] = float(y / (n + 1e-16));
  }
  return out;
}

BasisFields smoothBasisWindow(const std::vector<const BasisFields*>& window, std::size_t centre,
                              const BasisSmoothingSettings& settings, const RunContext& ctx,
                              const std::vector<const std::vector<float>*>& masks) {
  if (window.empty() || centre >= window.size() || !window[centre])
    throw InputError(fmt::format("basis smoothing: centre {} of a {}-frame window", centre, window.size()));
  const BasisFields& mid = *window[centre];
  BasisFields out;
  out.width = mid.width;
  out.height = mid.height;
  out.intensityGradientNorm = mid.intensityGradientNorm;
  out.velocityNorm = mid.velocityNorm;
  for (const auto& [name, field] : mid.fields) {
    const std::string suffix = "_perp";
    if (name.size() <= suffix.size() || name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
    std::vector<const VectorField*> fields;
    for (const BasisFields* f : window) {
      if (!f || !f->has(name)) throw InputError(fmt::format("basis smoothing: a frame of the window lacks '{}'", name));
      fields.push_back(&f->field(name));
    }
    VectorField smooth = smoothVectorWindow(fields, centre, settings, ctx, masks);
    const std::string pair = name.substr(0, name.size() - suffix.size());
    out.fields[pair + "_para"] = rotateClockwise(smooth);
    out.fields[name] = std::move(smooth);
  }
  return out;
}

FrameWindow temporalWindow(std::size_t count, std::size_t frame, const BasisSmoothingSettings& settings) {
  if (frame >= count) throw InputError(fmt::format("basis smoothing: frame {} of a {}-frame run", frame, count));
  const std::size_t w = std::size_t(temporalWindowRadius(settings));
  return {frame >= w ? frame - w : 0, std::min(count - 1, frame + w)};
}

BasisFields smoothBasisInShot(const std::vector<const BasisFields*>& shot, std::size_t frame,
                              const BasisSmoothingSettings& settings, const RunContext& ctx,
                              const std::vector<const std::vector<float>*>& masks) {
  if (!masks.empty() && masks.size() != shot.size())
    throw InputError(fmt::format("basis smoothing: {} masks for {} frames", masks.size(), shot.size()));
  const FrameWindow win = temporalWindow(shot.size(), frame, settings);
  const auto first = std::ptrdiff_t(win.first), end = std::ptrdiff_t(win.last + 1);
  std::vector<const BasisFields*> window(shot.begin() + first, shot.begin() + end);
  std::vector<const std::vector<float>*> windowMasks;
  if (!masks.empty()) windowMasks.assign(masks.begin() + first, masks.begin() + end);
  return smoothBasisWindow(window, frame - win.first, settings, ctx, windowMasks);
}

}  // namespace plume::features
