#pragma once
/// State and time step of the builtin buoyant smoke/fire solver (MAC grid).
///
/// Domain: N³ cubic cells spanning the world box [-s,s]×[-s,s]×[0,2s], s = domainSize/2,
/// Δx = domainSize/N; the centre of cell (i,j,k) is lo + Δx·(i+½, j+½, k+½). Blender axes,
/// z up, gravity −z. Boundaries: solid free-slip walls on the four sides and the bottom, open
/// top (pressure 0 above the last layer, so smoke leaves and fresh air enters there); the
/// optional sphere obstacle makes every cell whose centre lies inside it solid (free-slip:
/// only the normal face velocities are forced to 0).
///
/// Units: velocities in world units per second; density, fuel and flame dimensionless (0…~1);
/// `heat` is the dimensionless temperature rise θ, mapped to Kelvin by kelvinFromHeat().
///
/// Step (Fedkiw et al. 2001 with MacCormack advection of Selle et al. 2008): source injection
/// with a hash-based perturbation, advection (semi-Lagrangian with RK2 back-tracing, or
/// MacCormack clamped to the extrema of the semi-Lagrangian stencil), combustion (fire),
/// cooling, buoyancy, vorticity confinement, pressure projection.
#include <cstdint>
#include <vector>

#include "scene/builtin/smoke_solver.h"
#include "scene/builtin/solver_grid.h"
#include "scene/builtin/solver_pressure.h"

namespace plume::scene::builtin {

/// Ambient temperature (Kelvin).
inline constexpr double kAmbientKelvin = 300.0;

/// Kelvin = 300 + 300·θ for smoke (θ ≈ 1 at the source → ~600 K) and 300 + 1600·θ for fire
/// (θ ≤ 1, flame cores 1500–1900 K).
inline double kelvinFromHeat(double heat, bool fire) {
  return kAmbientKelvin + (fire ? 1600.0 : 300.0) * heat;
}

/// Everything the solver evolves.
struct SmokeState {
  SmokeOptions options;
  int n = 0;                          ///< cells per axis
  double dx = 0.0;                    ///< cell edge, world units
  glm::dvec3 lo{0.0};                 ///< world position of the domain's lower corner
  Field3 u, v, w;                     ///< MAC face velocities, (n+1)×n×n, n×(n+1)×n, n×n×(n+1)
  Field3 density, heat, fuel, flame;  ///< cell-centred, n³
  Field3 phi;                         ///< last pressure (Δt·p/(ρΔx)), the next solve's initial guess
  std::vector<std::uint8_t> solid;    ///< n³, 1 = obstacle cell
  std::int64_t step = 0;              ///< steps taken
  double time = 0.0;                  ///< seconds simulated

  bool isSolid(int i, int j, int k) const { return solid[density.index(i, j, k)] != 0; }
  /// Cell-index position (cell centre (i,j,k) at (i,j,k)) of a world point.
  glm::dvec3 toIndex(const glm::dvec3& world) const { return (world - lo) / dx - 0.5; }
  glm::dvec3 toWorld(const glm::dvec3& index) const { return lo + (index + 0.5) * dx; }
};

/// Result of one projection.
struct ProjectionStats {
  double maxDivergenceTimesDx = 0.0;  ///< max over fluid cells of |sum of outward face velocities|
  double maxSpeed = 0.0;              ///< max |face velocity component|
  int iterations = 0;
  bool converged = true;
};

/// The initial (empty, at rest) state for the options. Throws InputError on invalid options.
SmokeState makeInitialState(const SmokeOptions& options);

/// Velocity (world units per second) interpolated at a cell-index position.
glm::dvec3 sampleVelocity(const SmokeState& s, const glm::dvec3& p);

/// Advects one field whose element a sits at cell-index position a − offset (offset = (½,0,0)
/// for u faces, 0 for cell centres) through the state's face velocities over dt seconds.
void advectField(const RunContext& ctx, const SmokeState& s, const Field3& src, Field3& dst, const glm::dvec3& offset,
                 double dt, Advection scheme);

/// Back-traced positions (array coordinates of the departure points) of every element of an
/// array, for advecting several fields located at the same points with one trace.
struct Traces {
  glm::ivec3 n{0};
  glm::dvec3 offset{0.0};
  std::vector<glm::dvec3> back;     ///< departure point over −dt
  std::vector<glm::dvec3> forward;  ///< arrival point over +dt (MacCormack only)
};

/// Traces of an array of dims n whose elements sit at cell-index positions a − offset.
Traces traceField(const RunContext& ctx, const SmokeState& s, glm::ivec3 n, const glm::dvec3& offset, double dt,
                  Advection scheme);

/// advectField with precomputed traces (same dims and offset as src).
void advectTraced(const RunContext& ctx, const Traces& traces, const Field3& src, Field3& dst, Advection scheme);

/// Max over fluid cells of |sum of outward face velocities| (= |∇·u|·Δx, world units/s).
double maxDivergenceTimesDx(const RunContext& ctx, const SmokeState& s);

/// Sets wall and obstacle face velocities to 0 (no flow through solids).
void enforceSolidFaces(const RunContext& ctx, SmokeState& s);

/// Advances the state by single time steps.
class SmokeSimulator {
 public:
  explicit SmokeSimulator(const SmokeOptions& options);
  SmokeState& state() { return state_; }
  const SmokeState& state() const { return state_; }
  /// One step of dt seconds; returns the projection's statistics.
  ProjectionStats step(const RunContext& ctx, double dt);
  /// Makes the face velocities divergence-free (PCG or multigrid per the options).
  ProjectionStats project(const RunContext& ctx);

 private:
  void injectSource(const RunContext& ctx);
  void advect(const RunContext& ctx, double dt);
  void react(const RunContext& ctx, double dt);
  void addForces(const RunContext& ctx, double dt);

  SmokeState state_;
  PoissonSystem poisson_;
};

}  // namespace plume::scene::builtin
