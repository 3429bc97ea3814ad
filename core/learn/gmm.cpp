#include "learn/gmm.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <Eigen/Cholesky>

#include "util/error.h"
#include "util/hash.h"
#include "util/log.h"
#include "util/parallel.h"

namespace plume::learn {

namespace {

constexpr int B = kBlockRows;
static_assert(B % 8 == 0, "kBlockRows must be a multiple of 8");
constexpr double kLn2Pi = 1.8378770664093454835606594728112;
/// scikit-learn's 10·ε_machine added to N_k.
constexpr double kCountEpsilon = 10.0 * std::numeric_limits<double>::epsilon();

// Kernels get an AVX2/FMA clone on x86-64 GCC, picked at load time (ifunc); plain builds use the
// default clone (SSE2). Both vectorise over the samples of a block.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define PLUME_SIMD_CLONES __attribute__((target_clones("default", "arch=haswell")))
#else
#define PLUME_SIMD_CLONES
#endif

/// Sum of a[i]·b[i] over a block, with 8 independent lanes (vectorises without reassociation).
[[gnu::always_inline]] inline float dotBlock(const float* __restrict a, const float* __restrict b) {
  float acc[8] = {};
  for (int i = 0; i < B; i += 8)
    for (int j = 0; j < 8; ++j) acc[j] += a[i + j] * b[i + j];
  return ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
}

[[gnu::always_inline]] inline float sumBlock(const float* __restrict a) {
  float acc[8] = {};
  for (int i = 0; i < B; i += 8)
    for (int j = 0; j < 8; ++j) acc[j] += a[i + j];
  return ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
}

/// out[i] = |Pᵀ(x_i − μ)|² for the feature-major block xb (xb[l·B + i]); P is d × d row-major,
/// upper triangular (P[l·d + j] = 0 for l > j). xc (d·B) and y (B) are scratch.
PLUME_SIMD_CLONES void mahalanobisBlock(const float* __restrict xb, int d, const float* __restrict mu,
                                        const float* __restrict p, float* __restrict xc, float* __restrict y,
                                        float* __restrict out) {
  for (int l = 0; l < d; ++l) {
    const float m = mu[l];
    const float* src = xb + l * B;
    float* dst = xc + l * B;
    for (int i = 0; i < B; ++i) dst[i] = src[i] - m;
  }
  for (int i = 0; i < B; ++i) out[i] = 0.0f;
  for (int j = 0; j < d; ++j) {
    const float p0 = p[j];
    for (int i = 0; i < B; ++i) y[i] = xc[i] * p0;
    for (int l = 1; l <= j; ++l) {
      const float pl = p[l * d + j];
      const float* xl = xc + l * B;
      for (int i = 0; i < B; ++i) y[i] += xl[i] * pl;
    }
    for (int i = 0; i < B; ++i) out[i] += y[i] * y[i];
  }
}

/// Sufficient statistics of one component over a block, centred on μ: n = Σ r_i,
/// s1[l] = Σ r_i (x_il − μ_l), s2[l·d + m] = Σ r_i (x_il − μ_l)(x_im − μ_m) for l ≤ m.
/// xc and w (d·B each) are scratch.
PLUME_SIMD_CLONES void statsBlock(const float* __restrict xb, int d, const float* __restrict mu,
                                  const float* __restrict r, float* __restrict xc, float* __restrict w,
                                  float* __restrict n, float* __restrict s1, float* __restrict s2) {
  for (int l = 0; l < d; ++l) {
    const float m = mu[l];
    const float* src = xb + l * B;
    float* c = xc + l * B;
    float* ww = w + l * B;
    for (int i = 0; i < B; ++i) {
      c[i] = src[i] - m;
      ww[i] = c[i] * r[i];
    }
  }
  *n = sumBlock(r);
  for (int l = 0; l < d; ++l) {
    s1[l] = sumBlock(w + l * B);
    for (int m = l; m < d; ++m) s2[l * d + m] = dotBlock(w + l * B, xc + m * B);
  }
}

/// out[i] = |x_i − c|² for the feature-major block xb.
PLUME_SIMD_CLONES void squaredDistanceBlock(const float* __restrict xb, int d, const float* __restrict c,
                                            float* __restrict out) {
  for (int i = 0; i < B; ++i) out[i] = 0.0f;
  for (int l = 0; l < d; ++l) {
    const float cl = c[l];
    const float* src = xb + l * B;
    for (int i = 0; i < B; ++i) {
      float t = src[i] - cl;
      out[i] += t * t;
    }
  }
}

/// Samples regrouped as blocks of B, feature-major inside a block, zero-padded.
struct Blocks {
  std::int64_t n = 0;
  int d = 0;
  std::int64_t count = 0;
  std::vector<float> data;

  Blocks(const SampleMatrix& x, std::int64_t begin, std::int64_t end)
      : n(end - begin), d(int(x.cols())), count((end - begin + B - 1) / B) {
    data.assign(static_cast<std::size_t>(count * d * B), 0.0f);
    for (std::int64_t b = 0; b < count; ++b) {
      float* dst = data.data() + b * d * B;
      const int v = valid(b);
      for (int i = 0; i < v; ++i) {
        const float* row = x.data() + (begin + b * B + i) * d;
        for (int l = 0; l < d; ++l) dst[l * B + i] = row[l];
      }
    }
  }
  const float* block(std::int64_t b) const { return data.data() + b * d * B; }
  int valid(std::int64_t b) const { return int(std::min<std::int64_t>(B, n - b * B)); }
};

/// Float copies of the means and precision factors, made once per pass.
struct FloatModel {
  int d = 0, k = 0;
  std::vector<float> means;       ///< K × d
  std::vector<float> precisions;  ///< K × d × d, row-major upper triangles
  explicit FloatModel(const GaussianMixture& m) : d(m.dims()), k(m.components()) {
    means.resize(std::size_t(k) * d);
    precisions.assign(std::size_t(k) * d * d, 0.0f);
    for (int c = 0; c < k; ++c) {
      for (int l = 0; l < d; ++l) means[std::size_t(c) * d + l] = float(m.means(c, l));
      const Eigen::MatrixXd& p = m.precisionCholesky[std::size_t(c)];
      for (int l = 0; l < d; ++l)
        for (int j = l; j < d; ++j) precisions[(std::size_t(c) * d + l) * d + j] = float(p(l, j));
    }
  }
  const float* mean(int c) const { return means.data() + std::size_t(c) * d; }
  const float* precision(int c) const { return precisions.data() + std::size_t(c) * d * d; }
};

/// ln p(x_i) of one block into lse (B values, padded ones arbitrary) and, when resp is set, the
/// responsibilities (K × B, padded ones 0). Returns Σ ln p over the valid samples.
double eBlock(const GaussianMixture& m, const FloatModel& f, const float* xb, int valid, double* lse, float* resp) {
  const int K = f.k, d = f.d;
  // Terms more than this below the largest add less than e^−50 relative to the sum: skipped
  // (which also avoids libm's slow underflow path).
  constexpr double kCut = -50.0;
  thread_local std::vector<float> xc, y, maha;
  thread_local std::vector<double> logp;
  xc.resize(std::size_t(d) * B);
  y.resize(B);
  maha.resize(B);
  logp.resize(std::size_t(K) * B);
  for (int c = 0; c < K; ++c) {
    mahalanobisBlock(xb, d, f.mean(c), f.precision(c), xc.data(), y.data(), maha.data());
    const double norm = m.logNormalizers[c];
    double* lp = logp.data() + std::size_t(c) * B;
    for (int i = 0; i < B; ++i) lp[i] = norm - 0.5 * double(maha[i]);
  }
  double sum = 0.0;
  for (int i = 0; i < valid; ++i) {
    double hi = -std::numeric_limits<double>::infinity();
    for (int c = 0; c < K; ++c) hi = std::max(hi, logp[std::size_t(c) * B + i]);
    double v = hi;
    if (std::isfinite(hi)) {
      double s = 0.0;
      for (int c = 0; c < K; ++c) {
        double t = logp[std::size_t(c) * B + i] - hi;
        if (t > kCut) s += std::exp(t);
      }
      v = hi + std::log(s);
    }
    lse[i] = v;
    sum += v;
    if (resp)
      for (int c = 0; c < K; ++c) {
        double t = logp[std::size_t(c) * B + i] - v;
        resp[std::size_t(c) * B + i] = t > kCut ? std::exp(float(t)) : 0.0f;
      }
  }
  if (resp)
    for (int c = 0; c < K; ++c)
      for (int i = valid; i < B; ++i) resp[std::size_t(c) * B + i] = 0.0f;
  return sum;
}

/// Per-block statistics of all components: K × (1 + d + d²) floats (n, s1, s2).
std::size_t statsSize(int K, int d) {
  return std::size_t(K) * (1 + d + std::size_t(d) * d);
}

void accumulateStats(const float* xb, int K, int d, const std::vector<float>& centres, const float* resp,
                     std::vector<double>& out) {
  std::vector<float> xc(std::size_t(d) * B), w(std::size_t(d) * B), s1(d), s2(std::size_t(d) * d, 0.0f);
  out.assign(statsSize(K, d), 0.0);
  for (int c = 0; c < K; ++c) {
    float n = 0.0f;
    statsBlock(xb, d, centres.data() + std::size_t(c) * d, resp + std::size_t(c) * B, xc.data(), w.data(), &n,
               s1.data(), s2.data());
    double* o = out.data() + std::size_t(c) * (1 + d + std::size_t(d) * d);
    o[0] = n;
    for (int l = 0; l < d; ++l) o[1 + l] = s1[l];
    for (int l = 0; l < d; ++l)
      for (int mm = l; mm < d; ++mm) o[1 + d + l * d + mm] = s2[std::size_t(l) * d + mm];
  }
}

/// M-step from statistics centred on `centres` (the float means they were taken about).
double mUpdate(const std::vector<std::vector<double>>& blockStats, const std::vector<float>& centres, int K, int d,
               double reg, GaussianMixture& m) {
  std::vector<double> total(statsSize(K, d), 0.0);
  for (const auto& bs : blockStats)
    for (std::size_t i = 0; i < total.size(); ++i) total[i] += bs[i];
  m.weights.resize(K);
  m.means.resize(K, d);
  m.covariances.assign(std::size_t(K), Eigen::MatrixXd::Zero(d, d));
  double sumN = 0.0;
  for (int c = 0; c < K; ++c) {
    const double* o = total.data() + std::size_t(c) * (1 + d + std::size_t(d) * d);
    const double nk = o[0] + kCountEpsilon;
    sumN += nk;
    m.weights[c] = nk;
    Eigen::VectorXd delta(d);
    for (int l = 0; l < d; ++l) delta[l] = o[1 + l] / nk;
    for (int l = 0; l < d; ++l) m.means(c, l) = double(centres[std::size_t(c) * d + l]) + delta[l];
    Eigen::MatrixXd& cov = m.covariances[std::size_t(c)];
    for (int l = 0; l < d; ++l)
      for (int mm = l; mm < d; ++mm) {
        double v = o[1 + d + l * d + mm] / nk - delta[l] * delta[mm];
        cov(l, mm) = cov(mm, l) = v;
      }
    cov.diagonal().array() += reg;
  }
  m.weights /= sumN;
  return m.updateDerived(reg);
}

struct KMeansResult {
  std::vector<int> labels;
  std::vector<float> centres;  ///< K × d
  int iterations = 0;
};

/// k-means++ seeding then Lloyd iterations (scikit-learn's KMeans, n_init = 1).
KMeansResult kmeans(const SampleMatrix& x, const Blocks& blocks, const GmmSettings& s, Rng& rng,
                    const RunContext& ctx) {
  const std::int64_t n = x.rows();
  const int K = s.components;
  const int d = int(x.cols());
  std::vector<float> centres(std::size_t(K) * d);
  auto setCentre = [&](int c, std::int64_t idx) {
    for (int l = 0; l < d; ++l) centres[std::size_t(c) * d + l] = x(idx, l);
  };
  auto randomIndex = [&] { return std::int64_t(rng.nextU64() % std::uint64_t(n)); };
  // Distances of every sample to one point, via the block kernel.
  auto distancesTo = [&](const float* point, std::vector<double>& out) {
    out.resize(static_cast<std::size_t>(n));
    parallelFor(ctx, 0, blocks.count, [&](std::int64_t b) {
      float dist[B];
      squaredDistanceBlock(blocks.block(b), d, point, dist);
      for (int i = 0; i < blocks.valid(b); ++i) out[std::size_t(b * B + i)] = dist[i];
    });
  };

  // k-means++ with 2 + ⌊ln K⌋ local trials.
  const int trials = 2 + int(std::log(double(K)));
  setCentre(0, randomIndex());
  std::vector<double> closest, cumulative(static_cast<std::size_t>(n)), dist, candidate(static_cast<std::size_t>(n)),
      best;
  distancesTo(centres.data(), closest);
  double potential = std::accumulate(closest.begin(), closest.end(), 0.0);
  std::vector<float> point(static_cast<std::size_t>(d));
  for (int c = 1; c < K; ++c) {
    std::partial_sum(closest.begin(), closest.end(), cumulative.begin());
    double bestPotential = std::numeric_limits<double>::infinity();
    std::int64_t bestIndex = 0;
    for (int t = 0; t < trials; ++t) {
      std::int64_t idx;
      if (potential > 0.0) {
        double r = rng.uniform() * potential;
        idx = std::int64_t(std::lower_bound(cumulative.begin(), cumulative.end(), r) - cumulative.begin());
        idx = std::min(idx, n - 1);
      } else {
        idx = randomIndex();
      }
      for (int l = 0; l < d; ++l) point[std::size_t(l)] = x(idx, l);
      distancesTo(point.data(), dist);
      double pot = 0.0;
      for (std::int64_t i = 0; i < n; ++i) {
        candidate[std::size_t(i)] = std::min(closest[std::size_t(i)], dist[std::size_t(i)]);
        pot += candidate[std::size_t(i)];
      }
      if (pot < bestPotential) {
        bestPotential = pot;
        bestIndex = idx;
        best = candidate;
      }
    }
    setCentre(c, bestIndex);
    closest.swap(best);
    potential = bestPotential;
  }

  // Lloyd iterations.
  double meanVariance = 0.0;
  for (int l = 0; l < d; ++l) {
    double mean = x.col(l).cast<double>().mean();
    meanVariance += (x.col(l).cast<double>().array() - mean).square().sum() / double(n);
  }
  meanVariance /= double(d);
  const double tol = s.kmeansTolerance * meanVariance;

  KMeansResult out;
  std::vector<int> labels(static_cast<std::size_t>(n), 0);
  std::vector<double> labelDist(static_cast<std::size_t>(n), 0.0);
  auto assign = [&] {
    parallelFor(ctx, 0, blocks.count, [&](std::int64_t b) {
      float dist[B], bestDist[B];
      int lab[B];
      for (int c = 0; c < K; ++c) {
        squaredDistanceBlock(blocks.block(b), d, centres.data() + std::size_t(c) * d, dist);
        for (int i = 0; i < B; ++i)
          if (c == 0 || dist[i] < bestDist[i]) bestDist[i] = dist[i], lab[i] = c;
      }
      for (int i = 0; i < blocks.valid(b); ++i) {
        labels[std::size_t(b * B + i)] = lab[i];
        labelDist[std::size_t(b * B + i)] = bestDist[i];
      }
    });
  };
  assign();
  for (int it = 0; it < s.kmeansMaxIterations; ++it) {
    ++out.iterations;
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(K, d);
    std::vector<std::int64_t> count(static_cast<std::size_t>(K), 0);
    for (std::int64_t i = 0; i < n; ++i) {
      const int lab = labels[std::size_t(i)];
      sum.row(lab) += x.row(i).cast<double>();
      ++count[std::size_t(lab)];
    }
    std::vector<float> next = centres;
    std::vector<std::int64_t> order;
    for (int c = 0; c < K; ++c) {
      if (count[std::size_t(c)] > 0) {
        for (int l = 0; l < d; ++l) next[std::size_t(c) * d + l] = float(sum(c, l) / double(count[std::size_t(c)]));
        continue;
      }
      // Empty cluster: re-seed with the farthest point not used yet (ties: lowest index).
      if (order.empty()) {
        order.resize(static_cast<std::size_t>(n));
        std::iota(order.begin(), order.end(), 0);
        std::stable_sort(order.begin(), order.end(), [&](std::int64_t a, std::int64_t b) {
          return labelDist[std::size_t(a)] > labelDist[std::size_t(b)];
        });
      }
      std::int64_t pick = order.front();
      order.erase(order.begin());
      for (int l = 0; l < d; ++l) next[std::size_t(c) * d + l] = x(pick, l);
    }
    double shift = 0.0;
    for (std::size_t i = 0; i < next.size(); ++i) shift += double(next[i] - centres[i]) * double(next[i] - centres[i]);
    centres = next;
    std::vector<int> previous = labels;
    assign();
    if (labels == previous || shift <= tol) break;
  }
  out.labels = std::move(labels);
  out.centres = std::move(centres);
  return out;
}

}  // namespace

void GmmSettings::validate() const {
  auto bad = [](const char* member, const std::string& why) {
    throw InputError(fmt::format("GmmSettings.{} {}", member, why), {.key = member});
  };
  if (components < 1 || components > 256) bad("components", fmt::format("= {} is outside 1..256", components));
  if (maxIterations < 1 || maxIterations > 100000)
    bad("maxIterations", fmt::format("= {} is outside 1..100000", maxIterations));
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance))
    bad("tolerance", fmt::format("= {} must be finite and ≥ 0", tolerance));
  if (!(regularization >= 0.0) || !std::isfinite(regularization))
    bad("regularization", fmt::format("= {} must be finite and ≥ 0", regularization));
  if (kmeansMaxIterations < 0 || kmeansMaxIterations > 100000)
    bad("kmeansMaxIterations", fmt::format("= {} is outside 0..100000", kmeansMaxIterations));
  if (!(kmeansTolerance >= 0.0) || !std::isfinite(kmeansTolerance))
    bad("kmeansTolerance", fmt::format("= {} must be finite and ≥ 0", kmeansTolerance));
}

double GaussianMixture::updateDerived(double regularization) {
  const int K = components();
  const int d = dims();
  if (int(covariances.size()) != K) throw InternalError("GaussianMixture: covariances do not match the weights");
  precisionCholesky.resize(static_cast<std::size_t>(K));
  logNormalizers.resize(K);
  double added = 0.0;
  for (int k = 0; k < K; ++k) {
    Eigen::MatrixXd& cov = covariances[std::size_t(k)];
    if (!cov.allFinite())
      throw InputError(fmt::format("GMM component {} has a non-finite covariance", k), {.key = "covariance"});
    Eigen::LLT<Eigen::MatrixXd> llt(cov);
    double extra = std::max(regularization, 1e-12);
    int retries = 0;
    while (llt.info() != Eigen::Success || llt.matrixL().toDenseMatrix().diagonal().minCoeff() <= 0.0) {
      if (++retries > 10)
        throw InputError(fmt::format("GMM component {} covariance is not positive definite", k), {.key = "covariance"});
      extra *= 10.0;
      cov.diagonal().array() += extra;
      added = std::max(added, extra);
      log::warn("GMM component {}: covariance not positive definite, added {:.3g} to its diagonal", k, extra);
      llt.compute(cov);
    }
    Eigen::MatrixXd lower = llt.matrixL();
    Eigen::MatrixXd inv = lower.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(d, d));
    precisionCholesky[std::size_t(k)] = inv.transpose();
    double logDet = -lower.diagonal().array().log().sum();
    logNormalizers[k] = std::log(weights[k]) + logDet - 0.5 * d * kLn2Pi;
  }
  return added;
}

void GaussianMixture::logDensityRows(const SampleMatrix& samples, std::int64_t begin, std::int64_t end,
                                     std::span<double> out) const {
  if (samples.cols() != dims() || std::int64_t(out.size()) != end - begin)
    throw InternalError(fmt::format("GaussianMixture::logDensityRows: {} columns for {} dims, {} outputs for {} rows",
                                    samples.cols(), dims(), out.size(), end - begin));
  FloatModel f(*this);
  double lse[B];
  for (std::int64_t b0 = begin; b0 < end; b0 += B) {
    std::int64_t b1 = std::min(end, b0 + B);
    Blocks blocks(samples, b0, b1);
    eBlock(*this, f, blocks.block(0), blocks.valid(0), lse, nullptr);
    for (std::int64_t i = 0; i < b1 - b0; ++i) out[std::size_t(b0 - begin + i)] = lse[i];
  }
}

void GaussianMixture::logDensity(const SampleMatrix& samples, std::span<double> out, const RunContext& ctx) const {
  const std::int64_t n = samples.rows();
  if (std::int64_t(out.size()) != n)
    throw InternalError(fmt::format("GaussianMixture::logDensity: {} outputs for {} rows", out.size(), n));
  parallelFor(ctx, 0, (n + B - 1) / B, [&](std::int64_t b) {
    std::int64_t b0 = b * B, b1 = std::min(n, b0 + B);
    logDensityRows(samples, b0, b1, out.subspan(std::size_t(b0), std::size_t(b1 - b0)));
  });
}

double GaussianMixture::meanLogLikelihood(const SampleMatrix& samples, const RunContext& ctx) const {
  std::vector<double> lp(static_cast<std::size_t>(samples.rows()));
  logDensity(samples, lp, ctx);
  double s = 0.0;
  for (double v : lp) s += v;
  return lp.empty() ? 0.0 : s / double(lp.size());
}

GmmFit fitGmm(const SampleMatrix& samples, const GmmSettings& settings, const RunContext& ctx, std::uint64_t stream) {
  settings.validate();
  const std::int64_t n = samples.rows();
  const int d = int(samples.cols());
  const int K = settings.components;
  if (d < 1) throw InputError("GMM fit: the samples have no feature columns");
  if (n < K) throw InputError(fmt::format("GMM fit: {} samples are fewer than the {} components", n, K));
  for (std::int64_t i = 0; i < n; ++i)
    for (int j = 0; j < d; ++j)
      if (!std::isfinite(samples(i, j)))
        throw InputError(fmt::format("GMM fit: sample {} column {} is not finite ({})", i, j, samples(i, j)));

  GmmFit fit;
  const Blocks blocks(samples, 0, n);
  Rng rng(hashValues({ctx.seed, stream}));
  KMeansResult km = kmeans(samples, blocks, settings, rng, ctx);
  fit.kmeansIterations = km.iterations;

  // Initial parameters from the hard k-means labels (one-hot responsibilities).
  std::vector<std::vector<double>> stats(static_cast<std::size_t>(blocks.count));
  {
    parallelFor(ctx, 0, blocks.count, [&](std::int64_t b) {
      std::vector<float> resp(std::size_t(K) * B, 0.0f);
      for (int i = 0; i < blocks.valid(b); ++i) resp[std::size_t(km.labels[std::size_t(b * B + i)]) * B + i] = 1.0f;
      accumulateStats(blocks.block(b), K, d, km.centres, resp.data(), stats[std::size_t(b)]);
    });
    fit.extraRegularization = mUpdate(stats, km.centres, K, d, settings.regularization, fit.model);
  }

  // EM: one fused pass per iteration (E-step with the current parameters, statistics for the
  // M-step centred on the current means).
  double previous = -std::numeric_limits<double>::infinity();
  std::vector<double> blockLL(static_cast<std::size_t>(blocks.count));
  for (int it = 0; it < settings.maxIterations; ++it) {
    ctx.cancel.check();
    FloatModel f(fit.model);
    parallelFor(ctx, 0, blocks.count, [&](std::int64_t b) {
      std::vector<float> resp(std::size_t(K) * B);
      double lse[B];
      blockLL[std::size_t(b)] = eBlock(fit.model, f, blocks.block(b), blocks.valid(b), lse, resp.data());
      accumulateStats(blocks.block(b), K, d, f.means, resp.data(), stats[std::size_t(b)]);
    });
    double ll = 0.0;
    for (double v : blockLL) ll += v;
    ll /= double(n);
    fit.extraRegularization =
        std::max(fit.extraRegularization, mUpdate(stats, f.means, K, d, settings.regularization, fit.model));
    fit.logLikelihoods.push_back(ll);
    ++fit.iterations;
    if (std::abs(ll - previous) < settings.tolerance) {
      fit.converged = true;
      break;
    }
    previous = ll;
  }
  return fit;
}

}  // namespace plume::learn
