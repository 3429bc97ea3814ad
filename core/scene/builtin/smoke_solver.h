#pragma once
/// Plume's own deterministic buoyant smoke/fire solver (builtin:rising-smoke, builtin:fire,
/// builtin:hybrid). MAC grid, semi-Lagrangian or MacCormack advection, pressure projection
/// (PCG or multigrid), buoyancy from temperature, vorticity confinement, optional fuel/flame
/// combustion and a solid sphere obstacle. Bit-identical between runs and thread counts.
/// Simulations are cached on disk (fs::cacheDir()) keyed by a hash of the options.
///
/// Domain: N³ cubic cells over [-s,s]×[-s,s]×[0,2s], s = domainSize/2 (Blender axes, z up,
/// gravity −z). Solid free-slip walls on the four sides and the bottom; the top is open
/// (pressure 0), so smoke leaves there and the continuous source keeps the plume alive.
/// A soft spherical source near the bottom injects density and heat (fire: fuel and some heat;
/// burning fuel releases heat, flame and smoke). Output channels: "density" (0…~1),
/// "temperature" in Kelvin (smoke: 300 K ambient + 300 K per unit of the solver's
/// dimensionless heat, ≈ 600–700 K at the source; fire: 300 K + 1600 K per unit, flames
/// 1500–1900 K), "flame" (0…1) and "fuel" (0…1) for fire, and cell-centred "velocity" in
/// world units per second. Grids map cell centre (i,j,k) to lo + Δx·(i+½, j+½, k+½).
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <glm/glm.hpp>

#include "scene/volume.h"
#include "util/run_context.h"

namespace plume::scene::builtin {

enum class Advection { SemiLagrangian, MacCormack };
enum class PressureSolver { Pcg, Multigrid };

struct SphereObstacle {
  glm::dvec3 center{0.0};  ///< world units
  double radius = 0.0;
};

struct SmokeOptions {
  int resolution = 64;  ///< cells along each axis of the cubic domain
  int frames = 120;     ///< frames simulated (frame 1 … frames)
  double fps = 24.0;
  bool fire = false;  ///< fuel + flame + temperature in Kelvin
  Advection advection = Advection::MacCormack;
  PressureSolver pressure = PressureSolver::Pcg;
  double vorticity = 0.3;  ///< vorticity confinement strength ε (dimensionless)
  double buoyancy = 1.0;   ///< buoyancy per unit temperature rise
  int substeps = 2;        ///< solver steps per frame
  std::optional<SphereObstacle> obstacle;
  /// World placement: domain = [-1,1]×[-1,1]×[0,2] (Blender axes, z up), scaled by domainSize/2.
  double domainSize = 2.0;
  /// Preconditioner of PressureSolver::Pcg: one multigrid V-cycle (true) or Jacobi (false).
  bool pcgMultigridPreconditioner = true;
  /// Target of every projection: max|∇·u|·Δx ≤ divergenceTarget · max|u| (dimensionless).
  /// The solver iterates until this holds (up to the iteration limit); 1e-5 leaves a 10×
  /// margin below the 1e-4 incompressibility requirement.
  double divergenceTarget = 1e-5;
  /// Relative amplitude of the hash-based source perturbation (0 = perfectly symmetric plume).
  double perturbation = 1.0;
};

/// Stable text of every option (used for the cache key and for logs).
std::string describeOptions(const SmokeOptions& options);
/// Hash of all options and the solver version: names the cache folder fs::cacheDir()/sim/<hex>.
std::uint64_t smokeCacheKey(const SmokeOptions& options);

/// Statistics of the last projection of a frame (for tests and benchmarks).
struct SolverStats {
  double maxDivergenceTimesDx = 0.0;  ///< max |∇·u|·Δx after projection
  double maxSpeed = 0.0;              ///< max |u| as the largest |face velocity component|
  int pressureIterations = 0;         ///< CG iterations or V-cycles, summed over the frame's substeps
  double secondsPerFrame = 0.0;
  int frame = 0;
  /// max|∇·u|·Δx / max|u| of the frame's last projection (0 when the field is at rest).
  double relativeDivergence() const { return maxSpeed > 0.0 ? maxDivergenceTimesDx / maxSpeed : 0.0; }
};

struct SmokeState;  // solver_fluid.h

/// Called after every simulated frame with the solver state at the end of that frame.
using SmokeFrameCallback = std::function<void(int frame, const SmokeState& state, const SolverStats& stats)>;

/// Simulates frames 1 … options.frames without touching the disk cache. Reports progress
/// through ctx.report, polls ctx.cancel between steps (throws Cancelled). Throws InputError on
/// invalid options.
void simulateSmoke(const SmokeOptions& options, const RunContext& ctx, const SmokeFrameCallback& onFrame);

/// Converts a solver state into Plume's canonical channels (density, temperature in Kelvin,
/// flame and fuel for fire, cell-centred velocity in world units per second).
VolumeFrame makeVolumeFrame(const SmokeState& state, int frame);

/// Number of simulations (simulateSmoke runs on behalf of a smoke source) started by this
/// process: lets tests see that a cached frame was read, not re-simulated.
std::int64_t smokeSimulationCount();

/// A volume source backed by the solver; frames come from the disk cache (simulated on first use).
/// The first load() of a missing frame simulates and stores every frame (one process at a time
/// per cache entry, under a lock file); later loads read the cache. Throws InputError on
/// invalid options or a frame outside 1 … options.frames.
std::shared_ptr<const VolumeSource> makeSmokeSource(const SmokeOptions& options, const RunContext& ctx);

}  // namespace plume::scene::builtin
