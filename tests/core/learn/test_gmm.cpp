// Truths of the EM fit (core/learn/gmm.h): recovery of known mixtures, monotone likelihood,
// determinism across thread counts and runs, and degenerate input.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include <Eigen/LU>

#include "learn/gmm.h"
#include "learn_test_data.h"
#include "util/error.h"

using namespace plume;
using namespace plume::learn;
using plume::test::sampleMixture;
using plume::test::TrueComponent;

namespace {

RunContext threads(int n) {
  RunContext ctx;
  ctx.threads = n;
  return ctx;
}

Eigen::MatrixXd mat2(double a, double b, double c) {
  Eigen::MatrixXd m(2, 2);
  m << a, b, b, c;
  return m;
}

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(Eigen::Index(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out[i++] = x;
  return out;
}

/// Index of the fitted component whose mean is nearest to `mean`.
int nearest(const GaussianMixture& g, const Eigen::VectorXd& mean) {
  int best = 0;
  for (int k = 1; k < g.components(); ++k)
    if ((g.means.row(k).transpose() - mean).norm() < (g.means.row(best).transpose() - mean).norm()) best = k;
  return best;
}

}  // namespace

TEST_CASE("GMM recovers the weights, means and covariances of a known 3-component mixture") {
  std::vector<TrueComponent> truth = {{0.5, vec({0.0, 0.0}), mat2(1.0, 0.3, 0.5)},
                                      {0.3, vec({6.0, 5.0}), mat2(0.4, -0.2, 0.8)},
                                      {0.2, vec({-5.0, 4.0}), mat2(0.25, 0.0, 0.25)}};
  SampleMatrix x = sampleMixture(truth, 20000, 11);
  GmmSettings s;
  s.components = 3;
  s.tolerance = 1e-6;
  s.maxIterations = 500;
  GmmFit fit = fitGmm(x, s, threads(0));
  CHECK(fit.converged);
  std::vector<int> used;
  for (const auto& t : truth) {
    int k = nearest(fit.model, t.mean);
    used.push_back(k);
    INFO("component at " << t.mean.transpose());
    CHECK(std::abs(fit.model.weights[k] - t.weight) < 0.02);
    CHECK((fit.model.means.row(k).transpose() - t.mean).norm() < 0.05);
    CHECK((fit.model.covariances[std::size_t(k)] - t.cov).cwiseAbs().maxCoeff() < 0.06);
  }
  CHECK(used[0] != used[1]);
  CHECK(used[1] != used[2]);
  CHECK(used[0] != used[2]);
  CHECK(fit.model.weights.sum() == doctest::Approx(1.0).epsilon(1e-12));
}

TEST_CASE("GMM recovers a 2-component mixture in 3 dimensions") {
  Eigen::MatrixXd c0 = Eigen::MatrixXd::Identity(3, 3), c1(3, 3);
  c1 << 0.5, 0.1, 0.0, 0.1, 0.3, 0.05, 0.0, 0.05, 0.2;
  std::vector<TrueComponent> truth = {{0.7, vec({0.0, 1.0, 2.0}), c0}, {0.3, vec({4.0, -3.0, 0.0}), c1}};
  SampleMatrix x = sampleMixture(truth, 15000, 5);
  GmmSettings s;
  s.components = 2;
  s.tolerance = 1e-6;
  GmmFit fit = fitGmm(x, s, threads(2));
  for (const auto& t : truth) {
    int k = nearest(fit.model, t.mean);
    CHECK(std::abs(fit.model.weights[k] - t.weight) < 0.02);
    CHECK((fit.model.means.row(k).transpose() - t.mean).norm() < 0.05);
    CHECK((fit.model.covariances[std::size_t(k)] - t.cov).cwiseAbs().maxCoeff() < 0.05);
  }
}

TEST_CASE("GMM log-likelihood never decreases over EM iterations") {
  std::vector<TrueComponent> truth = {{0.4, vec({0.0, 0.0}), mat2(1.0, 0.6, 1.0)},
                                      {0.35, vec({2.0, 1.0}), mat2(0.5, 0.0, 2.0)},
                                      {0.25, vec({-1.0, 3.0}), mat2(0.3, 0.1, 0.3)}};
  SampleMatrix x = sampleMixture(truth, 8000, 3);
  GmmSettings s;
  s.components = 5;  // more components than the truth: a slow, long EM run
  s.tolerance = 0.0;
  s.maxIterations = 200;
  s.kmeansMaxIterations = 1;
  GmmFit fit = fitGmm(x, s, threads(0));
  REQUIRE(fit.logLikelihoods.size() == 200);
  CHECK_FALSE(fit.converged);
  for (std::size_t i = 1; i < fit.logLikelihoods.size(); ++i) {
    INFO("iteration " << i);
    CHECK(fit.logLikelihoods[i] >= fit.logLikelihoods[i - 1] - 1e-6);
  }
  CHECK(fit.logLikelihoods.back() > fit.logLikelihoods.front());
}

TEST_CASE("GMM fit is identical for 1 and 2 threads and for repeated runs; the seed changes it") {
  std::vector<TrueComponent> truth = {{0.5, vec({0.0, 0.0}), mat2(1.0, 0.3, 0.5)},
                                      {0.5, vec({3.0, 1.0}), mat2(0.4, -0.2, 0.8)}};
  SampleMatrix x = sampleMixture(truth, 5000, 21);
  GmmSettings s;
  s.components = 6;
  GmmFit a = fitGmm(x, s, threads(1), 4);
  GmmFit b = fitGmm(x, s, threads(2), 4);
  GmmFit c = fitGmm(x, s, threads(2), 4);
  CHECK(a.iterations == b.iterations);
  CHECK(a.logLikelihoods == b.logLikelihoods);
  CHECK(a.model.means == b.model.means);
  CHECK(a.model.weights == b.model.weights);
  CHECK(b.model.means == c.model.means);
  for (int k = 0; k < s.components; ++k)
    CHECK(a.model.covariances[std::size_t(k)] == b.model.covariances[std::size_t(k)]);
  RunContext other = threads(2);
  other.seed = 99;
  GmmFit d = fitGmm(x, s, other, 4);
  GmmFit e = fitGmm(x, s, threads(2), 5);
  CHECK((d.model.means != a.model.means || e.model.means != a.model.means));
}

TEST_CASE("GMM log-density of one component matches the closed form") {
  std::vector<TrueComponent> truth = {{1.0, vec({1.0, -2.0}), mat2(2.0, 0.5, 1.0)}};
  SampleMatrix x = sampleMixture(truth, 4000, 8);
  GmmSettings s;
  s.components = 1;
  GmmFit fit = fitGmm(x, s, threads(0));
  const auto& g = fit.model;
  Eigen::Vector2d mu = g.means.row(0).transpose();
  Eigen::Matrix2d cov = g.covariances[0];
  std::vector<double> lp(std::size_t(x.rows()));
  g.logDensity(x, lp, threads(0));
  for (int i : {0, 17, 3999}) {
    Eigen::Vector2d v(x(i, 0), x(i, 1));
    double expected =
        -std::log(2.0 * M_PI) - 0.5 * std::log(cov.determinant()) - 0.5 * (v - mu).dot(cov.inverse() * (v - mu));
    CHECK(lp[std::size_t(i)] == doctest::Approx(expected).epsilon(1e-5));
  }
  // One component: the mean is the sample mean.
  Eigen::Vector2d sampleMean = x.cast<double>().colwise().mean().transpose();
  CHECK((mu - sampleMean).norm() < 1e-5);
  CHECK(g.meanLogLikelihood(x, threads(0)) == doctest::Approx(fit.logLikelihoods.back()).epsilon(1e-3));
}

TEST_CASE("GMM on constant features is finite (regularised covariances)") {
  SampleMatrix x = SampleMatrix::Constant(500, 4, 0.25f);
  GmmSettings s;
  s.components = 15;
  GmmFit fit = fitGmm(x, s, threads(0));
  CHECK(fit.model.weights.allFinite());
  CHECK(fit.model.means.allFinite());
  CHECK(fit.model.logNormalizers.allFinite());
  std::vector<double> lp(500);
  fit.model.logDensity(x, lp, threads(0));
  for (double v : lp) REQUIRE(std::isfinite(v));
  // 𝒩 at its mean with Σ = 1e-6·I in 4-d: −2 ln(2π·1e-6).
  CHECK(lp[0] == doctest::Approx(-2.0 * std::log(2.0 * M_PI * 1e-6)).epsilon(1e-4));
}

TEST_CASE("GMM degenerate input throws InputError") {
  GmmSettings s;
  s.components = 15;
  SampleMatrix few = SampleMatrix::Random(10, 3);
  CHECK_THROWS_AS(fitGmm(few, s, threads(0)), InputError);
  try {
    fitGmm(few, s, threads(0));
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("fewer than the 15 components") != std::string::npos);
  }
  SampleMatrix nan = SampleMatrix::Random(100, 3);
  nan(42, 1) = std::numeric_limits<float>::quiet_NaN();
  try {
    fitGmm(nan, s, threads(0));
    FAIL("no exception");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("sample 42 column 1") != std::string::npos);
  }
  GmmSettings bad;
  bad.tolerance = -1.0;
  try {
    bad.validate();
    FAIL("no exception");
  } catch (const InputError& e) {
    CHECK(e.context().key == "tolerance");
  }
}
