#include "scene/builtin/solver_pressure.h"

#include <algorithm>
#include <cmath>

#include "util/error.h"

namespace plume::scene::builtin {
namespace {

/// Restriction weight: ½ is the exact Δx² scaling of the rediscretised coarse operator; with
/// piecewise-constant prolongation that over-corrects smooth modes near walls and obstacles,
/// and a 0.86× damped correction measured fastest (random right-hand side, 32³ with a sphere:
/// 24 V-cycles to 1e-9 against 151 undamped).
constexpr double kRestrictScale = 0.43;

constexpr int kDx[6] = {-1, 1, 0, 0, 0, 0};
constexpr int kDy[6] = {0, 0, -1, 1, 0, 0};
constexpr int kDz[6] = {0, 0, 0, 0, -1, 1};

/// Fills diag and nbr of a level from its fluid flags (top beyond nz−1 is Dirichlet).
void buildStencil(PoissonLevel& level) {
  const glm::ivec3 n = level.n;
  level.diag.assign(std::size_t(level.size()), 0);
  level.nbr.assign(std::size_t(level.size()), 0);
  for (int k = 0; k < n.z; ++k)
    for (int j = 0; j < n.y; ++j)
      for (int i = 0; i < n.x; ++i) {
        const std::size_t c = (std::size_t(k) * n.y + j) * n.x + i;
        if (!level.fluid[c]) continue;
        int diag = 0;
        std::uint8_t bits = 0;
        for (int d = 0; d < 6; ++d) {
          const int a = i + kDx[d], b = j + kDy[d], e = k + kDz[d];
          if (e >= n.z) {
            ++diag;
            continue;
          }
          if (a < 0 || b < 0 || e < 0 || a >= n.x || b >= n.y) continue;
          if (level.fluid[(std::size_t(e) * n.y + b) * n.x + a]) {
            ++diag;
            bits |= std::uint8_t(1u << d);
          }
        }
        level.diag[c] = std::uint8_t(diag);
        level.nbr[c] = bits;
        if (diag == 0) level.fluid[c] = 0;
      }
}

/// Sum of the fluid neighbours' values of cell c (stride-based neighbour offsets).
inline double neighbourSum(const PoissonLevel& L, const std::vector<double>& x, std::size_t c) {
  const std::uint8_t m = L.nbr[c];
  const std::size_t sx = 1, sy = std::size_t(L.n.x), sz = std::size_t(L.n.x) * L.n.y;
  double s = 0.0;
  if (m & 1u) s += x[c - sx];
  if (m & 2u) s += x[c + sx];
  if (m & 4u) s += x[c - sy];
  if (m & 8u) s += x[c + sy];
  if (m & 16u) s += x[c - sz];
  if (m & 32u) s += x[c + sz];
  return s;
}

}  // namespace

struct PoissonSystem::Scratch {
  std::vector<std::vector<double>> x, b, r;
};

PoissonSystem::PoissonSystem(glm::ivec3 dims, const std::vector<std::uint8_t>& solid) {
  PLUME_CHECK_OP(std::int64_t(solid.size()), ==, std::int64_t(dims.x) * dims.y * dims.z);
  PoissonLevel fine;
  fine.n = dims;
  fine.fluid.resize(solid.size());
  for (std::size_t c = 0; c < solid.size(); ++c) fine.fluid[c] = solid[c] ? 0 : 1;
  buildStencil(fine);
  levels_.push_back(std::move(fine));
  while (std::min({levels_.back().n.x, levels_.back().n.y, levels_.back().n.z}) > 4) {
    const PoissonLevel& f = levels_.back();
    PoissonLevel c;
    c.n = (f.n + 1) / 2;
    c.fluid.assign(std::size_t(c.size()), 0);
    for (int k = 0; k < f.n.z; ++k)
      for (int j = 0; j < f.n.y; ++j)
        for (int i = 0; i < f.n.x; ++i)
          if (f.fluid[(std::size_t(k) * f.n.y + j) * f.n.x + i])
            c.fluid[(std::size_t(k / 2) * c.n.y + j / 2) * c.n.x + i / 2] = 1;
    buildStencil(c);
    levels_.push_back(std::move(c));
  }
}

void PoissonSystem::applyLevel(const RunContext& ctx, int level, const std::vector<double>& x,
                               std::vector<double>& y) const {
  const PoissonLevel& L = levels_[std::size_t(level)];
  const std::size_t slice = std::size_t(L.n.x) * L.n.y;
  forSlices(ctx, L.n.z, std::int64_t(L.n.x) * L.n.y, [&](std::int64_t k) {
    for (std::size_t c = std::size_t(k) * slice, e = c + slice; c < e; ++c)
      y[c] = L.fluid[c] ? double(L.diag[c]) * x[c] - neighbourSum(L, x, c) : 0.0;
  });
}

void PoissonSystem::residualLevel(const RunContext& ctx, int level, const std::vector<double>& x,
                                  const std::vector<double>& b, std::vector<double>& r) const {
  const PoissonLevel& L = levels_[std::size_t(level)];
  const std::size_t slice = std::size_t(L.n.x) * L.n.y;
  forSlices(ctx, L.n.z, std::int64_t(L.n.x) * L.n.y, [&](std::int64_t k) {
    for (std::size_t c = std::size_t(k) * slice, e = c + slice; c < e; ++c)
      r[c] = L.fluid[c] ? b[c] - (double(L.diag[c]) * x[c] - neighbourSum(L, x, c)) : 0.0;
  });
}

void PoissonSystem::apply(const RunContext& ctx, const Field3& x, Field3& y) const {
  applyLevel(ctx, 0, x.v, y.v);
}

void PoissonSystem::smooth(const RunContext& ctx, int level, std::vector<double>& x, const std::vector<double>& b,
                           int color) const {
  const PoissonLevel& L = levels_[std::size_t(level)];
  forSlices(ctx, L.n.z, std::int64_t(L.n.x) * L.n.y, [&](std::int64_t k) {
    for (int j = 0; j < L.n.y; ++j) {
      const std::size_t row = (std::size_t(k) * L.n.y + j) * L.n.x;
      for (int i = int((color + j + k) & 1); i < L.n.x; i += 2) {
        const std::size_t c = row + std::size_t(i);
        if (L.fluid[c]) x[c] = (b[c] + neighbourSum(L, x, c)) / double(L.diag[c]);
      }
    }
  });
}

void PoissonSystem::vcycle(const RunContext& ctx, int level, std::vector<double>& x, const std::vector<double>& b,
                           Scratch& s, const PoissonSettings& set) const {
  const std::size_t l = std::size_t(level);
  if (l + 1 == levels_.size()) {
    for (int it = 0; it < set.coarsestSweeps; ++it) {
      smooth(ctx, level, x, b, 0);
      smooth(ctx, level, x, b, 1);
    }
    for (int it = 0; it < set.coarsestSweeps; ++it) {
      smooth(ctx, level, x, b, 1);
      smooth(ctx, level, x, b, 0);
    }
    return;
  }
  for (int it = 0; it < set.preSmooth; ++it) {
    smooth(ctx, level, x, b, 0);
    smooth(ctx, level, x, b, 1);
  }
  std::vector<double>& r = s.r[l];
  residualLevel(ctx, level, x, b, r);
  const PoissonLevel& F = levels_[l];
  const PoissonLevel& C = levels_[l + 1];
  std::vector<double>& bc = s.b[l + 1];
  std::vector<double>& xc = s.x[l + 1];
  forSlices(ctx, C.n.z, std::int64_t(C.n.x) * C.n.y, [&](std::int64_t K) {
    for (int J = 0; J < C.n.y; ++J)
      for (int I = 0; I < C.n.x; ++I) {
        const std::size_t cc = (std::size_t(K) * C.n.y + J) * C.n.x + I;
        xc[cc] = 0.0;
        if (!C.fluid[cc]) {
          bc[cc] = 0.0;
          continue;
        }
        double sum = 0.0;
        for (int dk = 0; dk < 2; ++dk)
          for (int dj = 0; dj < 2; ++dj)
            for (int di = 0; di < 2; ++di) {
              const int i = 2 * I + di, j = 2 * J + dj, k = 2 * int(K) + dk;
              if (i < F.n.x && j < F.n.y && k < F.n.z) sum += r[(std::size_t(k) * F.n.y + j) * F.n.x + i];
            }
        bc[cc] = kRestrictScale * sum;
      }
  });
  vcycle(ctx, level + 1, xc, bc, s, set);
  forSlices(ctx, F.n.z, std::int64_t(F.n.x) * F.n.y, [&](std::int64_t k) {
    for (int j = 0; j < F.n.y; ++j)
      for (int i = 0; i < F.n.x; ++i) {
        const std::size_t c = (std::size_t(k) * F.n.y + j) * F.n.x + i;
        if (F.fluid[c]) x[c] += xc[(std::size_t(k / 2) * C.n.y + j / 2) * C.n.x + i / 2];
      }
  });
  for (int it = 0; it < set.postSmooth; ++it) {
    smooth(ctx, level, x, b, 1);
    smooth(ctx, level, x, b, 0);
  }
}

double PoissonSystem::residualMax(const RunContext& ctx, const Field3& b, const Field3& x, Field3& r) const {
  residualLevel(ctx, 0, x.v, b.v, r.v);
  return maxAbs(ctx, r);
}

PoissonSystem::Scratch PoissonSystem::makeScratch() const {
  Scratch s;
  s.x.resize(levels_.size());
  s.b.resize(levels_.size());
  s.r.resize(levels_.size());
  for (std::size_t l = 0; l < levels_.size(); ++l) {
    const std::size_t n = std::size_t(levels_[l].size());
    s.r[l].assign(n, 0.0);
    if (l > 0) {
      s.x[l].assign(n, 0.0);
      s.b[l].assign(n, 0.0);
    }
  }
  return s;
}

PoissonResult PoissonSystem::solveMultigrid(const RunContext& ctx, const Field3& b, Field3& x,
                                            const PoissonSettings& set) const {
  Scratch s = makeScratch();
  Field3 r(b.n);
  PoissonResult result;
  result.residualMax = residualMax(ctx, b, x, r);
  while (result.residualMax > set.tolerance && result.iterations < set.maxIterations) {
    vcycle(ctx, 0, x.v, b.v, s, set);
    ++result.iterations;
    result.residualMax = residualMax(ctx, b, x, r);
  }
  result.converged = result.residualMax <= set.tolerance;
  return result;
}

PoissonResult PoissonSystem::solvePcg(const RunContext& ctx, const Field3& b, Field3& x, const PoissonSettings& set,
                                      Preconditioner pre) const {
  const PoissonLevel& L = levels_.front();
  const std::int64_t count = L.size();
  Scratch s;
  if (pre == Preconditioner::Multigrid) {
    s = makeScratch();
  }
  Field3 r(b.n), z(b.n), p(b.n), q(b.n);
  auto precondition = [&] {
    if (pre == Preconditioner::Jacobi) {
      forCells(ctx, count, [&](std::int64_t c) {
        const std::size_t u = std::size_t(c);
        z.v[u] = L.fluid[u] ? r.v[u] / double(L.diag[u]) : 0.0;
      });
    } else {
      z.fill(0.0);
      vcycle(ctx, 0, z.v, r.v, s, set);
    }
  };
  auto dot = [&](const Field3& a, const Field3& c) {
    return deterministicSum(ctx, count, [&](std::int64_t i) { return a.v[std::size_t(i)] * c.v[std::size_t(i)]; });
  };

  PoissonResult result;
  result.residualMax = residualMax(ctx, b, x, r);
  // Restarts from the true residual guard against drift of the recursively updated one.
  for (int restart = 0; restart < 4 && result.residualMax > set.tolerance; ++restart) {
    precondition();
    p.v = z.v;
    double rz = dot(r, z);
    double rmax = result.residualMax;
    while (rmax > set.tolerance && result.iterations < set.maxIterations) {
      applyLevel(ctx, 0, p.v, q.v);
      const double pq = dot(p, q);
      if (!(pq > 0.0)) break;
      const double alpha = rz / pq;
      forCells(ctx, count, [&](std::int64_t c) {
        const std::size_t u = std::size_t(c);
        x.v[u] += alpha * p.v[u];
        r.v[u] -= alpha * q.v[u];
      });
      ++result.iterations;
      rmax = maxAbs(ctx, r);
      if (rmax <= set.tolerance) break;
      precondition();
      const double rzNew = dot(r, z);
      const double beta = rzNew / rz;
      rz = rzNew;
      forCells(ctx, count, [&](std::int64_t c) {
        const std::size_t u = std::size_t(c);
        p.v[u] = z.v[u] + beta * p.v[u];
      });
    }
    result.residualMax = residualMax(ctx, b, x, r);
    if (result.iterations >= set.maxIterations) break;
  }
  result.converged = result.residualMax <= set.tolerance;
  return result;
}

}  // namespace plume::scene::builtin
