#pragma once
/// Synthetic inputs for the GMM and exemplar-selection tests: samples of known mixtures and
/// feature sequences with distinct regimes, built in code with a seeded counter-based RNG.
#include <cmath>
#include <cstdint>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "learn/exemplar_selection.h"
#include "util/hash.h"

namespace plume::test {

/// Standard normal by Box–Muller.
inline double gaussian(Rng& rng) {
  double u1 = std::max(rng.uniform(), 1e-300), u2 = rng.uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

struct TrueComponent {
  double weight;
  Eigen::VectorXd mean;
  Eigen::MatrixXd cov;
};

/// n samples of Σ w_k 𝒩(μ_k, Σ_k); components drawn by weight.
inline learn::SampleMatrix sampleMixture(const std::vector<TrueComponent>& comps, int n, std::uint64_t seed) {
  const int d = int(comps.front().mean.size());
  learn::SampleMatrix x(n, d);
  Rng rng(seed);
  std::vector<Eigen::MatrixXd> chol;
  for (const auto& c : comps) chol.push_back(Eigen::LLT<Eigen::MatrixXd>(c.cov).matrixL());
  for (int i = 0; i < n; ++i) {
    double u = rng.uniform(), acc = 0.0;
    std::size_t k = 0;
    for (; k + 1 < comps.size(); ++k) {
      acc += comps[k].weight;
      if (u < acc) break;
    }
    Eigen::VectorXd z(d);
    for (int j = 0; j < d; ++j) z[j] = gaussian(rng);
    Eigen::VectorXd v = comps[k].mean + chol[k] * z;
    for (int j = 0; j < d; ++j) x(i, j) = float(v[j]);
  }
  return x;
}

/// A sequence of `regimes` × `framesPerRegime` frames (numbered 1, 2, …) of d-dimensional
/// samples. Regime r is a two-cluster mixture around its own centre (regime centres 12 units
/// apart); within a regime the clusters drift by `drift` units from the regime's first to its
/// last frame, so neighbouring frames of a regime are alike and far frames less so.
inline learn::SelectionData regimeSequence(int regimes, int framesPerRegime, int samplesPerFrame, int d, double drift,
                                           std::uint64_t seed = 7) {
  learn::SelectionData data;
  for (int j = 0; j < d; ++j) data.features.push_back(fmt::format("f{}", j));
  int frame = 1;
  for (int r = 0; r < regimes; ++r) {
    for (int t = 0; t < framesPerRegime; ++t, ++frame) {
      double s = framesPerRegime > 1 ? double(t) / (framesPerRegime - 1) - 0.5 : 0.0;
      Eigen::VectorXd c0 = Eigen::VectorXd::Zero(d), c1 = Eigen::VectorXd::Zero(d);
      c0[r % d] = 12.0 * (r + 1);
      c1 = c0;
      c1[(r + 1) % d] += 3.0;
      c0[(r + 2) % d] += drift * s;
      c1[(r + 2) % d] -= drift * s;
      Eigen::MatrixXd cov0 = Eigen::MatrixXd::Identity(d, d) * 0.5, cov1 = Eigen::MatrixXd::Identity(d, d);
      cov1(0, 1) = cov1(1, 0) = 0.4;
      learn::SelectionFrame f;
      f.frame = frame;
      f.samples =
          sampleMixture({{0.6, c0, cov0}, {0.4, c1, cov1}}, samplesPerFrame, hashValues({seed, std::uint64_t(frame)}));
      data.frames.push_back(std::move(f));
    }
  }
  return data;
}

/// Regime (0-based) of a frame of regimeSequence.
inline int regimeOf(int frame, int framesPerRegime) {
  return (frame - 1) / framesPerRegime;
}

}  // namespace plume::test
