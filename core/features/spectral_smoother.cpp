#include "features/spectral_smoother.h"

#include <cmath>
#include <numbers>

#include <fftw3.h>

#include "util/error.h"
#include "util/parallel.h"

namespace plume::features {
namespace {

/// FFTW's planner is not thread-safe; execution of an existing plan on new arrays is.
std::mutex& plannerMutex() {
  static std::mutex m;
  return m;
}

/// ν_k = 2 − 2cos(πk/N), the eigenvalues of the Neumann path Laplacian of N nodes.
std::vector<double> pathEigenvalues(int n) {
  std::vector<double> v(std::size_t(std::max(n, 0)));
  for (int k = 0; k < n; ++k) v[std::size_t(k)] = 2.0 - 2.0 * std::cos(std::numbers::pi * k / n);
  return v;
}

constexpr std::size_t kMaxCachedTables = 4;

}  // namespace

SpectralWindowSmoother::SpectralWindowSmoother(int width, int height, const BasisSmoothingSettings& settings)
    : width_(width), height_(height) {
  settings.validate();
  if (width < 1 || height < 1) throw InputError(fmt::format("basis smoothing: bad image size {}×{}", width, height));
  const double dt = double(settings.frameStep) / settings.framesPerSecond;
  cx_ = settings.lambdaSpatial * double(width) * width;
  cy_ = settings.lambdaSpatial * double(height) * height;
  ct_ = settings.lambdaTemporal / (dt * dt);
  const std::size_t n = std::size_t(width) * height;
  std::lock_guard lock(plannerMutex());
  float* in = fftwf_alloc_real(n);
  float* out = fftwf_alloc_real(n);
  const unsigned flags = FFTW_ESTIMATE | FFTW_UNALIGNED;
  forwardPlan_ = fftwf_plan_r2r_2d(height, width, in, out, FFTW_REDFT10, FFTW_REDFT10, flags);
  inversePlan_ = fftwf_plan_r2r_2d(height, width, in, out, FFTW_REDFT01, FFTW_REDFT01, flags);
  fftwf_free(in);
  fftwf_free(out);
  if (!forwardPlan_ || !inversePlan_) throw InternalError("FFTW could not plan the cosine transforms");
}

SpectralWindowSmoother::~SpectralWindowSmoother() {
  std::lock_guard lock(plannerMutex());
  if (forwardPlan_) fftwf_destroy_plan(static_cast<fftwf_plan>(forwardPlan_));
  if (inversePlan_) fftwf_destroy_plan(static_cast<fftwf_plan>(inversePlan_));
}

std::vector<float> SpectralWindowSmoother::forward(const std::vector<float>& image) const {
  const std::size_t n = std::size_t(width_) * height_;
  if (image.size() != n)
    throw InputError(fmt::format("basis smoothing: image of {} values, expected {}×{}", image.size(), width_, height_));
  std::vector<float> in(image), out(n);
  fftwf_execute_r2r(static_cast<fftwf_plan>(forwardPlan_), in.data(), out.data());
  return out;
}

std::shared_ptr<const SpectralWindowSmoother::Weights> SpectralWindowSmoother::weights(std::size_t n,
                                                                                       std::size_t centre) const {
  {
    std::lock_guard lock(mutex_);
    auto it = weights_.find({n, centre});
    if (it != weights_.end()) return it->second;
  }
  const std::size_t plane = std::size_t(width_) * height_;
  const std::vector<double> nuX = pathEigenvalues(width_), nuY = pathEigenvalues(height_);
  const std::vector<double> nuT = pathEigenvalues(int(n));
  // φ_k(j) for the orthonormal DCT-II basis of length n, and the products φ_k(c)φ_k(j).
  std::vector<double> prod(n * n);
  for (std::size_t k = 0; k < n; ++k) {
    const double a = k == 0 ? std::sqrt(1.0 / double(n)) : std::sqrt(2.0 / double(n));
    auto phi = [&](std::size_t j) {
      return a * std::cos(std::numbers::pi * double(k) * (double(j) + 0.5) / double(n));
    };
    for (std::size_t j = 0; j < n; ++j) prod[k * n + j] = phi(centre) * phi(j);
  }
  // REDFT01(REDFT10(x)) = 4WH·x in 2D: the normalisation goes into the weights.
  const double norm = 1.0 / (4.0 * double(width_) * double(height_));
  auto table = std::make_shared<Weights>(n * plane);
  parallelFor(RunContext{}, 0, height_, [&](std::int64_t ky) {
    std::vector<double> g(n);
    for (int kx = 0; kx < width_; ++kx) {
      const double lambda = 1.0 + cx_ * nuX[std::size_t(kx)] + cy_ * nuY[std::size_t(ky)];
      std::fill(g.begin(), g.end(), 0.0);
      for (std::size_t k = 0; k < n; ++k) {
        const double inv = norm / (lambda + ct_ * nuT[k]);
        for (std::size_t j = 0; j < n; ++j) g[j] += prod[k * n + j] * inv;
      }
      const std::size_t p = std::size_t(ky) * width_ + std::size_t(kx);
      for (std::size_t j = 0; j < n; ++j) (*table)[j * plane + p] = float(g[j]);
    }
  });
  std::lock_guard lock(mutex_);
  if (weights_.size() >= kMaxCachedTables) weights_.clear();
  weights_[{n, centre}] = table;
  return table;
}

std::vector<float> SpectralWindowSmoother::solveCentre(const std::vector<const std::vector<float>*>& spectra,
                                                       std::size_t centre) const {
  const std::size_t n = spectra.size(), plane = std::size_t(width_) * height_;
  if (n == 0 || centre >= n)
    throw InputError(fmt::format("basis smoothing: centre {} of a {}-frame window", centre, n));
  for (const std::vector<float>* s : spectra)
    if (!s || s->size() != plane) throw InputError("basis smoothing: a window frame's transform differs in size");
  std::shared_ptr<const Weights> g = weights(n, centre);
  std::vector<float> acc(plane, 0.0f);
  for (std::size_t j = 0; j < n; ++j) {
    const float* w = g->data() + j * plane;
    const float* s = spectra[j]->data();
    for (std::size_t p = 0; p < plane; ++p) acc[p] += w[p] * s[p];
  }
  std::vector<float> out(plane);
  fftwf_execute_r2r(static_cast<fftwf_plan>(inversePlan_), acc.data(), out.data());
  return out;
}

BasisSpectra basisSpectra(const SpectralWindowSmoother& smoother, const BasisFields& raw, const RunContext& ctx) {
  std::vector<std::string> names;
  for (const auto& [name, field] : raw.fields)
    if (name.size() > 5 && name.compare(name.size() - 5, 5, "_perp") == 0) names.push_back(name);
  std::vector<std::pair<std::vector<float>, std::vector<float>>> out(names.size());
  parallelFor(ctx, 0, std::int64_t(names.size()), [&](std::int64_t i) {
    const VectorField& f = raw.field(names[std::size_t(i)]);
    std::vector<float> x(f.size()), y(f.size());
    for (std::size_t p = 0; p < f.size(); ++p) {
      const double len = std::hypot(double(f.x[p]), double(f.y[p])) + 1e-16;
      x[p] = std::isfinite(len) ? float(f.x[p] / len) : 0.0f;
      y[p] = std::isfinite(len) ? float(f.y[p] / len) : 0.0f;
    }
    out[std::size_t(i)] = {smoother.forward(x), smoother.forward(y)};
  });
  BasisSpectra s;
  for (std::size_t i = 0; i < names.size(); ++i) s.fields[names[i]] = std::move(out[i]);
  return s;
}

BasisFields smoothBasisSpectral(const SpectralWindowSmoother& smoother, const std::vector<const BasisSpectra*>& window,
                                std::size_t centre, const RunContext& ctx) {
  if (window.empty() || centre >= window.size() || !window[centre])
    throw InputError(fmt::format("basis smoothing: centre {} of a {}-frame window", centre, window.size()));
  std::vector<std::string> names;
  for (const auto& [name, s] : window[centre]->fields) names.push_back(name);
  for (const BasisSpectra* w : window)
    for (const std::string& name : names)
      if (!w || !w->fields.count(name))
        throw InputError(fmt::format("basis smoothing: a frame of the window lacks '{}'", name));
  const int W = smoother.width(), H = smoother.height();
  std::vector<VectorField> smooth(names.size());
  parallelFor(ctx, 0, std::int64_t(2 * names.size()), [&](std::int64_t task) {
    const std::size_t i = std::size_t(task / 2);
    const bool yComponent = task % 2 == 1;
    std::vector<const std::vector<float>*> spectra;
    for (const BasisSpectra* w : window) {
      const auto& pair = w->fields.at(names[i]);
      spectra.push_back(yComponent ? &pair.second : &pair.first);
    }
    std::vector<float> v = smoother.solveCentre(spectra, centre);
    (yComponent ? smooth[i].y : smooth[i].x) = std::move(v);
  });
  BasisFields out;
  out.width = W;
  out.height = H;
  for (std::size_t i = 0; i < names.size(); ++i) {
    VectorField& v = smooth[i];
    v.width = W;
    v.height = H;
    for (std::size_t p = 0; p < v.x.size(); ++p) {
      const double len = std::hypot(double(v.x[p]), double(v.y[p]));
      const double scale = len >= kSmoothedZero ? 1.0 / (len + 1e-16) : 0.0;
      v.x[p] = float(v.x[p] * scale);
      v.y[p] = float(v.y[p] * scale);
    }
    const std::string pair = names[i].substr(0, names[i].size() - 5);
    out.fields[pair + "_para"] = rotateClockwise(v);
    out.fields[names[i]] = std::move(v);
  }
  return out;
}

}  // namespace plume::features
