#pragma once
/// Plume's own deterministic buoyant smoke/fire solver (builtin:rising-smoke, builtin:fire,
/// builtin:hybrid). MAC grid, semi-Lagrangian or MacCormack advection, pressure projection
/// (PCG or multigrid), buoyancy from temperature, vorticity confinement, optional fuel/flame
/// combustion and a solid sphere obstacle. Bit-identical between runs and thread counts.
/// Simulations are cached on disk (fs::cacheDir()) keyed by a hash of the options.
#include <memory>
#include <optional>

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
  int resolution = 64;        ///< cells along each axis of the cubic domain
  int frames = 120;           ///< frames simulated (frame 1 … frames)
  double fps = 24.0;
  bool fire = false;          ///< fuel + flame + temperature in Kelvin
  Advection advection = Advection::MacCormack;
  PressureSolver pressure = PressureSolver::Pcg;
  double vorticity = 0.3;     ///< vorticity confinement strength ε (dimensionless)
  double buoyancy = 1.0;      ///< buoyancy per unit temperature rise
  int substeps = 2;           ///< solver steps per frame
  std::optional<SphereObstacle> obstacle;
  /// World placement: domain = [-1,1]×[-1,1]×[0,2] (Blender axes, z up), scaled by domainSize/2.
  double domainSize = 2.0;
};

/// Statistics of the last projection of a frame (for tests and benchmarks).
struct SolverStats {
  double maxDivergenceTimesDx = 0.0;  ///< max |∇·u|·Δx after projection
  double maxSpeed = 0.0;              ///< max |u|
  int pressureIterations = 0;
  double secondsPerFrame = 0.0;
};

/// A volume source backed by the solver; frames come from the disk cache (simulated on first use).
std::shared_ptr<const VolumeSource> makeSmokeSource(const SmokeOptions& options, const RunContext& ctx);

}  // namespace plume::scene::builtin
