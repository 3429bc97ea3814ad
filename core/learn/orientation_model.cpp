#include "learn/orientation_model.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <Eigen/Eigenvalues>

#include "util/error.h"
#include "util/parallel.h"

namespace plume::learn {

namespace {

constexpr int kBlock = 256;  // pixels per GEMM block

/// Index of the pair (a ≤ b) among n items in row order (0,0), (0,1), …, (1,1),
/// …
inline int pairIndex(int a, int b, int n) {
  if (a > b) std::swap(a, b);
  return a * n - a * (a - 1) / 2 + (b - a);
}

using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

}  // namespace

OrientationSums::OrientationSums(int bases, int inputs)
    : nb(bases),
      P(inputs),
      m(Eigen::MatrixXd::Zero(bases * (bases + 1) / 2, inputs * (inputs + 1) / 2)),
      r(Eigen::MatrixXd::Zero(bases, inputs)) {}

OrientationSums& OrientationSums::operator+=(const OrientationSums& o) {
  n += o.n;
  m += o.m;
  r += o.r;
  yy += o.yy;
  return *this;
}

OrientationSums& OrientationSums::operator-=(const OrientationSums& o) {
  n -= o.n;
  m -= o.m;
  r -= o.r;
  yy -= o.yy;
  return *this;
}

void OrientationSums::assemble(const std::vector<int>& cols, Eigen::MatrixXd& ata, Eigen::VectorXd& aty) const {
  const int s = int(cols.size());
  ata.resize(nb * s, nb * s);
  aty.resize(nb * s);
  for (int j = 0; j < nb; ++j)
    for (int a = 0; a < s; ++a) {
      aty[j * s + a] = r(j, cols[a]);
      for (int jj = 0; jj < nb; ++jj)
        for (int b = 0; b < s; ++b)
          ata(j * s + a, jj * s + b) = m(pairIndex(j, jj, nb), pairIndex(cols[a], cols[b], P));
    }
}

OrientationSums FoldedOrientationSums::total() const {
  OrientationSums t = folds[0];
  for (int f = 1; f < kFolds; ++f) t += folds[f];
  return t;
}

FoldedOrientationSums accumulateOrientationSums(const std::vector<const TrainingFrame*>& frames, int blockSize,
                                                const RunContext& ctx) {
  if (frames.empty()) throw InputError("orientation model: no exemplar frames");
  const FeatureStack& first = frames.front()->features;
  const int d = first.dims(), nb = first.basisCount(), P = d + 1;
  if (nb == 0) throw InputError("orientation model: the feature stacks have no basis fields");
  for (const auto* f : frames) {
    if (f->features.featureNames != first.featureNames || f->features.basisNames != first.basisNames)
      throw InputError("orientation model: exemplars disagree on their features or bases", {.frame = f->frame});
    if (f->targets.width != f->features.width || f->targets.height != f->features.height)
      throw InputError("exemplar targets and features differ in size", {.frame = f->frame});
  }
  const int Q = nb * (nb + 1) / 2, S = P * (P + 1) / 2;
  // Bases that are non-zero somewhere, per frame (the others do not take part
  // in Ω's min).
  std::vector<std::vector<char>> active(frames.size(), std::vector<char>(nb, 0));
  for (std::size_t fi = 0; fi < frames.size(); ++fi) {
    const FeatureStack& fs = frames[fi]->features;
    for (int i = 0; i < fs.pixels(); ++i)
      for (int j = 0; j < nb; ++j) {
        const float* b = fs.basis(i) + 2 * j;
        if (b[0] != 0.0f || b[1] != 0.0f) active[fi][j] = 1;
      }
  }
  struct Task {
    int frame, y0, y1;
  };
  std::vector<Task> tasks;
  for (std::size_t fi = 0; fi < frames.size(); ++fi)
    for (int y = 0; y < frames[fi]->features.height; y += blockSize)
      tasks.push_back({int(fi), y, std::min(y + blockSize, frames[fi]->features.height)});
  std::vector<std::array<OrientationSums, kFolds>> partial(tasks.size());
  parallelFor(ctx, 0, std::int64_t(tasks.size()), [&](std::int64_t ti) {
    const Task& t = tasks[ti];
    const FeatureStack& fs = frames[t.frame]->features;
    const ExemplarTargets& tg = frames[t.frame]->targets;
    const std::vector<char>& act = active[t.frame];
    auto& out = partial[ti];
    for (int f = 0; f < kFolds; ++f) out[f] = OrientationSums(nb, P);
    std::array<RowMat, kFolds> G, Z, R, W;
    std::array<int, kFolds> count{};
    std::array<double, kFolds> yy{};
    for (int f = 0; f < kFolds; ++f) {
      G[f].resize(kBlock, Q);
      Z[f].resize(kBlock, S);
      R[f].resize(kBlock, nb);
      W[f].resize(kBlock, P);
    }
    auto flush = [&](int f) {
      const int c = count[f];
      if (!c) return;
      out[f].m.noalias() += G[f].topRows(c).transpose() * Z[f].topRows(c);
      out[f].r.noalias() += R[f].topRows(c).transpose() * W[f].topRows(c);
      out[f].n += c;
      out[f].yy += yy[f];
      yy[f] = 0.0;
      count[f] = 0;
    };
    std::vector<double> w(P);
    for (int y = t.y0; y < t.y1; ++y)
      for (int x = 0; x < fs.width; ++x) {
        const int i = y * fs.width + x;
        const double ox = tg.orientationX[i], oy = tg.orientationY[i];
        const double md = std::clamp(ox * ox + oy * oy, 0.0, 1.0);
        const double al = tg.alpha.empty() ? 1.0 : double(tg.alpha[i]);
        const float* b = fs.basis(i);
        double minb = 1e300;
        bool any = false;
        for (int j = 0; j < nb; ++j)
          if (act[j]) {
            minb = std::min(minb, double(b[2 * j]) * b[2 * j] + double(b[2 * j + 1]) * b[2 * j + 1]);
            any = true;
          }
        if (!any || !(md * al * minb > 0.5)) continue;
        const int f = spatialFold(x, y, blockSize);
        const int row = count[f];
        w[0] = 1.0;
        const float* v = fs.pixel(i);
        for (int k = 0; k < d; ++k) w[k + 1] = v[k];
        double* g = G[f].row(row).data();
        for (int j = 0, q = 0; j < nb; ++j)
          for (int jj = j; jj < nb; ++jj, ++q)
            g[q] = double(b[2 * j]) * b[2 * jj] + double(b[2 * j + 1]) * b[2 * jj + 1];
        double* z = Z[f].row(row).data();
        for (int k = 0, s = 0; k < P; ++k)
          for (int kk = k; kk < P; ++kk, ++s) z[s] = w[k] * w[kk];
        double* rr = R[f].row(row).data();
        for (int j = 0; j < nb; ++j) rr[j] = b[2 * j] * ox + b[2 * j + 1] * oy;
        double* ww = W[f].row(row).data();
        for (int k = 0; k < P; ++k) ww[k] = w[k];
        yy[f] += ox * ox + oy * oy;
        if (++count[f] == kBlock) flush(f);
      }
    for (int f = 0; f < kFolds; ++f) flush(f);
  });
  FoldedOrientationSums result;
  for (int f = 0; f < kFolds; ++f) result.folds[f] = OrientationSums(nb, P);
  for (const auto& p : partial)
    for (int f = 0; f < kFolds; ++f) result.folds[f] += p[f];
  return result;
}

Eigen::VectorXd solveMinimumNorm(const Eigen::MatrixXd& ata, const Eigen::VectorXd& aty, double relThreshold,
                                 int* rank) {
  const int n = int(aty.size());
  if (n == 0) {
    if (rank) *rank = 0;
    return Eigen::VectorXd();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (ata + ata.transpose()));
  const Eigen::VectorXd& e = eig.eigenvalues();
  const double emax = std::max(e.maxCoeff(), 0.0);
  Eigen::VectorXd c = eig.eigenvectors().transpose() * aty;
  int rk = 0;
  for (int i = 0; i < n; ++i) {
    if (emax > 0.0 && e[i] > relThreshold * emax) {
      c[i] /= e[i];
      ++rk;
    } else {
      c[i] = 0.0;
    }
  }
  if (rank) *rank = rk;
  return eig.eigenvectors() * c;
}

void OrientationModel::predict(const float* x, const float* b, float* out) const {
  const int nb = int(theta.rows()), P = int(theta.cols());
  double dx = 0.0, dy = 0.0;
  for (int j = 0; j < nb; ++j) {
    double a = theta(j, 0);
    for (int k = 1; k < P; ++k) a += theta(j, k) * double(x[k - 1]);
    dx += a * b[2 * j];
    dy += a * b[2 * j + 1];
  }
  const double len = std::sqrt(dx * dx + dy * dy) + 1e-16;
  out[0] = float(dx / len);
  out[1] = float(dy / len);
  if (!std::isfinite(out[0]) || !std::isfinite(out[1])) out[0] = out[1] = 0.0f;
}

OrientationModel fitOrientationModel(const OrientationSums& sums, const std::vector<int>& cols,
                                     const std::vector<std::string>& featureNames,
                                     const std::vector<std::string>& basisNames) {
  if (sums.n <= 0.0)
    throw InputError(
        "orientation model: no training pixels (Ω is empty: no "
        "annotated direction inside the alpha mask where every "
        "non-zero basis is defined)");
  PLUME_CHECK_OP(int(basisNames.size()), ==, sums.nb);
  std::vector<int> w = {0};
  for (int c : cols) w.push_back(c + 1);
  Eigen::MatrixXd ata;
  Eigen::VectorXd aty;
  sums.assemble(w, ata, aty);
  OrientationModel m;
  m.features = featureNames;
  m.bases = basisNames;
  const Eigen::VectorXd th = solveMinimumNorm(ata, aty, 1e-12, &m.rank);
  const int s = int(w.size());
  m.theta.resize(sums.nb, s);
  for (int j = 0; j < sums.nb; ++j)
    for (int a = 0; a < s; ++a) m.theta(j, a) = th[j * s + a];
  m.trainingPixels = sums.n;
  return m;
}

}  // namespace plume::learn
