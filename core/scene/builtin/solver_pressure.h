#pragma once
/// Pressure Poisson solvers of the builtin smoke solver: multigrid-preconditioned conjugate
/// gradients (or Jacobi-preconditioned) and a standalone geometric multigrid.
///
/// The system is A φ = b on the fluid cells of a cell-centred lattice, where A is the 7-point
/// Laplacian stencil without the 1/Δx² factor: diagonal = number of non-solid faces of the
/// cell, −1 for every fluid neighbour. Solid cells and the domain's side and bottom walls are
/// Neumann (no term); the open top (beyond k = nz−1) is Dirichlet φ = 0. With φ = Δt·p/(ρ·Δx)
/// and b = −(sum of outward face velocities), subtracting the face differences of φ makes the
/// field discretely divergence-free, and the residual b − Aφ equals the remaining divergence
/// times Δx (world units per second).
///
/// Multigrid: cell-centred coarsening by 2 (a coarse cell is fluid when any child is), the
/// stencil rediscretised on every level, restriction = 0.43 × sum of children residuals (the
/// Δx² scaling ½ of the rediscretised operator, damped), piecewise-constant prolongation, red-black
/// Gauss-Seidel smoothing (red then black before, black then red after: a symmetric V-cycle,
/// so it is a valid CG preconditioner). All loops are parallel over z-slices and write
/// disjoint cells; every reduction is deterministic (solver_grid.h).
#include <cstdint>
#include <vector>

#include "scene/builtin/solver_grid.h"

namespace plume::scene::builtin {

/// One level of the Poisson hierarchy.
struct PoissonLevel {
  glm::ivec3 n{0};
  std::vector<std::uint8_t> fluid;  ///< 1 where the cell is an unknown
  std::vector<std::uint8_t> diag;   ///< number of non-solid faces (Dirichlet top included)
  std::vector<std::uint8_t> nbr;    ///< bit d set when neighbour d (−x,+x,−y,+y,−z,+z) is fluid
  std::int64_t size() const { return std::int64_t(n.x) * n.y * n.z; }
};

enum class Preconditioner { Jacobi, Multigrid };

/// Settings of one pressure solve.
struct PoissonSettings {
  double tolerance = 0.0;  ///< stop when max |b − Aφ| ≤ tolerance (same units as b)
  int maxIterations = 400;
  int preSmooth = 2;        ///< red-black sweeps before coarsening
  int postSmooth = 2;       ///< red-black sweeps after prolongation
  int coarsestSweeps = 30;  ///< red-black sweeps on the coarsest level (each direction)
};

/// Result of one pressure solve.
struct PoissonResult {
  int iterations = 0;        ///< CG iterations or V-cycles
  double residualMax = 0.0;  ///< max |b − Aφ| at exit
  bool converged = false;
};

/// The Poisson operator on a lattice with solid flags, and its multigrid hierarchy.
class PoissonSystem {
 public:
  /// `solid` has one byte per cell (1 = solid obstacle cell).
  PoissonSystem(glm::ivec3 dims, const std::vector<std::uint8_t>& solid);

  const PoissonLevel& finest() const { return levels_.front(); }
  int levelCount() const { return int(levels_.size()); }

  /// y = A x on the finest level (0 on non-fluid cells).
  void apply(const RunContext& ctx, const Field3& x, Field3& y) const;
  /// Solves with conjugate gradients from the initial guess in `x`.
  PoissonResult solvePcg(const RunContext& ctx, const Field3& b, Field3& x, const PoissonSettings& s,
                         Preconditioner preconditioner = Preconditioner::Multigrid) const;
  /// Solves with multigrid V-cycles from the initial guess in `x`.
  PoissonResult solveMultigrid(const RunContext& ctx, const Field3& b, Field3& x, const PoissonSettings& s) const;

 private:
  struct Scratch;
  /// Per-level work vectors of the V-cycle (level 0 uses the caller's x and b).
  Scratch makeScratch() const;
  void applyLevel(const RunContext& ctx, int level, const std::vector<double>& x, std::vector<double>& y) const;
  void residualLevel(const RunContext& ctx, int level, const std::vector<double>& x, const std::vector<double>& b,
                     std::vector<double>& r) const;
  void smooth(const RunContext& ctx, int level, std::vector<double>& x, const std::vector<double>& b, int color) const;
  void vcycle(const RunContext& ctx, int level, std::vector<double>& x, const std::vector<double>& b, Scratch& scratch,
              const PoissonSettings& s) const;
  double residualMax(const RunContext& ctx, const Field3& b, const Field3& x, Field3& r) const;

  std::vector<PoissonLevel> levels_;
};

}  // namespace plume::scene::builtin
