#pragma once
/// Gaussian mixture models with full covariances, fitted by expectation–maximisation (used by the
/// exemplar-frame selection of paper §6, eq. 18; spec learning.md §1.2; reusable elsewhere).
///
/// The fit follows scikit-learn's `GaussianMixture(covariance_type='full', init='kmeans')`:
///   1. k-means++ seeding (2 + ⌊ln K⌋ local trials per centre) and Lloyd iterations (stop when
///      the squared centre shift ≤ kmeansTolerance × mean per-feature variance or the labels
///      stop changing); empty clusters are re-seeded with the point farthest from its centre;
///   2. the hard labels become one-hot responsibilities, from which weights, means and
///      covariances (+ regularization·I) are initialised;
///   3. EM: the E-step computes log-domain responsibilities (log-sum-exp over components) from
///      Cholesky log-densities; the M-step uses N_k = Σ_i r_ik + 10 ε and adds
///      regularization·I to each covariance; iterations stop when the mean per-sample
///      log-likelihood changes by less than `tolerance`, or after `maxIterations` (the last
///      parameters are kept and `converged` is false).
///
/// Numerics: samples are float. Every pass runs over fixed blocks of `kBlockRows` samples copied
/// feature-major, with vectorised float kernels (x86-64 builds carry an AVX2/FMA clone chosen at
/// load time): Mahalanobis terms through the upper-triangular precision factor on centred data,
/// and one fused E/M pass per iteration whose sufficient statistics are centred on the current
/// means (so they keep float precision for narrow components) and accumulated per block in
/// float, across blocks in double. Per-block partial sums are reduced in block order, so results
/// do not depend on the thread count. A covariance whose
/// Cholesky factorisation fails is retried with 10× the regularization (up to 10 times; logged).
/// Randomness (k-means++) is Rng(hashValues({ctx.seed, stream})): a fixed seed repeats a fit.
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "util/run_context.h"

namespace plume::learn {

/// n × d samples, one sample per row (row-major, so a block of rows is contiguous).
using SampleMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Samples per block of the EM passes and of density evaluation (a multiple of 8).
inline constexpr int kBlockRows = 256;

/// Options of fitGmm. Defaults are scikit-learn's.
struct GmmSettings {
  int components = 15;            ///< K, number of Gaussians, 1..256 (default 15 = paper's N_GMM)
  int maxIterations = 100;        ///< EM iteration cap, 1..100000 (default 100)
  double tolerance = 1e-3;        ///< convergence: |Δ mean log-likelihood| < this, ≥ 0 (default 1e-3)
  double regularization = 1e-6;   ///< added to each covariance diagonal per M-step, ≥ 0 (default 1e-6)
  int kmeansMaxIterations = 300;  ///< Lloyd iteration cap, 0..100000 (default 300; 0 = seeding only)
  double kmeansTolerance = 1e-4;  ///< Lloyd stop: centre shift² ≤ this·mean variance, ≥ 0 (default 1e-4)

  /// Throws InputError naming the first member out of range.
  void validate() const;
};

/// A fitted mixture: p(x) = Σ_k w_k 𝒩(x; μ_k, Σ_k).
struct GaussianMixture {
  Eigen::VectorXd weights;                         ///< K, sum 1
  Eigen::MatrixXd means;                           ///< K × d, one mean per row
  std::vector<Eigen::MatrixXd> covariances;        ///< K matrices d × d (regularised)
  std::vector<Eigen::MatrixXd> precisionCholesky;  ///< K upper-triangular P_k, Σ_k⁻¹ = P_k P_kᵀ
  Eigen::VectorXd logNormalizers;                  ///< K: ln w_k + ln det P_k − (d/2) ln 2π

  int components() const { return int(weights.size()); }
  int dims() const { return int(means.cols()); }

  /// Recomputes precisionCholesky and logNormalizers from weights and covariances. A
  /// covariance that is not positive definite gets 10× `regularization` more on its diagonal
  /// (up to 10 times, logged); returns the largest regularization added (0 when none).
  /// Throws InputError when a covariance stays indefinite or is not finite.
  double updateDerived(double regularization);

  /// ln p(x_i) for every row of `samples` into `out` (size = rows). Throws InternalError on a
  /// size mismatch.
  void logDensity(const SampleMatrix& samples, std::span<double> out, const RunContext& ctx) const;
  /// Same for rows [begin, end) of `samples` on the calling thread (out has end − begin values).
  void logDensityRows(const SampleMatrix& samples, std::int64_t begin, std::int64_t end, std::span<double> out) const;
  /// Mean of ln p(x_i) over the rows.
  double meanLogLikelihood(const SampleMatrix& samples, const RunContext& ctx) const;
};

/// Diagnostics of a fit.
struct GmmFit {
  GaussianMixture model;
  int iterations = 0;                  ///< EM iterations run
  bool converged = false;              ///< |Δ mean log-likelihood| < tolerance before the cap
  int kmeansIterations = 0;            ///< Lloyd iterations run
  double extraRegularization = 0.0;    ///< largest regularization added by Cholesky retries
  std::vector<double> logLikelihoods;  ///< mean log-likelihood at each E-step (iterations values)
};

/// Fits a K-component full-covariance mixture to the rows of `samples` (see the file comment).
/// `stream` selects the random stream (e.g. the frame number): Rng(hashValues({ctx.seed, stream})).
/// Throws InputError when there are fewer rows than components, no columns, or a non-finite
/// value (naming the row and column); Cancelled when ctx is cancelled.
GmmFit fitGmm(const SampleMatrix& samples, const GmmSettings& settings, const RunContext& ctx,
              std::uint64_t stream = 0);

}  // namespace plume::learn
