#include "learn/ridge.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "util/error.h"

namespace plume::learn {

RegressionSums::RegressionSums(int p, int q)
    : sx(Eigen::VectorXd::Zero(p)),
      sy(Eigen::VectorXd::Zero(q)),
      sxx(Eigen::MatrixXd::Zero(p, p)),
      sxy(Eigen::MatrixXd::Zero(p, q)),
      syy(Eigen::VectorXd::Zero(q)) {}

RegressionSums& RegressionSums::operator+=(const RegressionSums& o) {
  n += o.n;
  sx += o.sx;
  sy += o.sy;
  sxx += o.sxx;
  sxy += o.sxy;
  syy += o.syy;
  return *this;
}

RegressionSums& RegressionSums::operator-=(const RegressionSums& o) {
  n -= o.n;
  sx -= o.sx;
  sy -= o.sy;
  sxx -= o.sxx;
  sxy -= o.sxy;
  syy -= o.syy;
  return *this;
}

RegressionSums RegressionSums::select(const std::vector<int>& cols) const {
  const int p = int(cols.size()), q = int(sy.size());
  RegressionSums r(p, q);
  r.n = n;
  r.sy = sy;
  r.syy = syy;
  for (int a = 0; a < p; ++a) {
    r.sx[a] = sx[cols[a]];
    r.sxy.row(a) = sxy.row(cols[a]);
    for (int b = 0; b < p; ++b) r.sxx(a, b) = sxx(cols[a], cols[b]);
  }
  return r;
}

double LinearScalarModel::predictRaw(const float* x) const {
  double v = intercept;
  for (int i = 0; i < int(coef.size()); ++i) v += coef[i] * double(x[i]);
  return v;
}

double LinearScalarModel::predict(const float* x) const {
  const double v = predictRaw(x);
  return std::isfinite(v) ? std::clamp(v, clipMin, clipMax) : clipMin;
}

LinearScalarModel fitBayesianRidge(const RegressionSums& s, int target, const BayesianRidgeSettings& settings) {
  PLUME_CHECK_OP(s.n, >=, 1.0);
  const int p = s.inputs();
  const double n = s.n;
  const Eigen::VectorXd xm = s.sx / n;
  const double ym = s.sy[target] / n;
  // Centred sums.
  Eigen::MatrixXd c = s.sxx - n * xm * xm.transpose();
  c = 0.5 * (c + c.transpose()).eval();
  const Eigen::VectorXd xty = s.sxy.col(target) - n * xm * ym;
  const double yy = std::max(s.syy[target] - n * ym * ym, 0.0);
  LinearScalarModel m;
  m.coef = Eigen::VectorXd::Zero(p);
  Eigen::VectorXd e = Eigen::VectorXd::Zero(p), b = Eigen::VectorXd::Zero(p);
  Eigen::MatrixXd v = Eigen::MatrixXd::Identity(p, p);
  if (p > 0) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(c);
    e = eig.eigenvalues();
    v = eig.eigenvectors();
    const double emax = std::max(e.maxCoeff(), 0.0);
    b = v.transpose() * xty;
    for (int i = 0; i < p; ++i)
      if (!(e[i] > 1e-12 * emax) || emax <= 0.0) e[i] = 0.0, b[i] = 0.0;
  }
  const double eps = std::numeric_limits<double>::epsilon();
  double alpha = 1.0 / (yy / n + eps), lambda = 1.0;
  Eigen::VectorXd z(p), zOld(p);
  auto update = [&] {
    for (int i = 0; i < p; ++i) z[i] = b[i] / (e[i] + lambda / alpha);
  };
  int it = 0;
  for (; it < settings.maxIterations; ++it) {
    update();
    double rmse = yy;
    for (int i = 0; i < p; ++i) rmse += -2.0 * z[i] * b[i] + e[i] * z[i] * z[i];
    rmse = std::max(rmse, 0.0);
    double gamma = 0.0;
    for (int i = 0; i < p; ++i) gamma += alpha * e[i] / (lambda + alpha * e[i]);
    lambda = (gamma + 2.0 * settings.lambda1) / (z.squaredNorm() + 2.0 * settings.lambda2);
    alpha = (n - gamma + 2.0 * settings.alpha1) / (rmse + 2.0 * settings.alpha2);
    // Σ|Δcoef| in feature coordinates (V is orthogonal, but the L1 norm is not
    // invariant).
    if (it != 0 && (v * (zOld - z)).cwiseAbs().sum() < settings.tolerance) break;
    zOld = z;
  }
  update();
  m.coef = v * z;
  m.intercept = ym - xm.dot(m.coef);
  m.alpha = alpha;
  m.lambda = lambda;
  m.iterations = std::min(it + 1, settings.maxIterations);
  return m;
}

double sumsMeanSquaredError(const LinearScalarModel& m, const RegressionSums& s, int target) {
  if (s.n <= 0.0) return 0.0;
  const double b0 = m.intercept;
  const Eigen::VectorXd& w = m.coef;
  double sse = s.syy[target] - 2.0 * (b0 * s.sy[target] + w.dot(s.sxy.col(target))) +
               (b0 * b0 * s.n + 2.0 * b0 * w.dot(s.sx) + w.dot(s.sxx * w));
  return std::max(sse, 0.0) / s.n;
}

}  // namespace plume::learn
