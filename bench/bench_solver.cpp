/// Benchmark of the builtin smoke solver (bypasses the disk cache: calls simulateSmoke).
///
/// Default: seconds per frame of builtin:rising-smoke at 32³ and 64³ for PCG and multigrid,
/// semi-Lagrangian and MacCormack advection, 1 and 2 threads, with the final frame's relative
/// divergence max|∇·u|·Δx / max|u| and the mean pressure iterations per substep. Wall seconds
/// come from SolverStats; CPU seconds (all threads of the process) show the work itself when
/// the machine is shared.
/// `bench_solver look [N] [smoke|fire] [frames]` prints per-frame plume statistics instead
/// (density centroid height, top of the plume, maxima), used to tune the look.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>

#include "scene/builtin/smoke_solver.h"
#include "scene/builtin/solver_fluid.h"

using namespace plume;
using namespace plume::scene::builtin;

namespace {

double processCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

void look(int n, bool fire, int frames) {
  SmokeOptions o;
  o.resolution = n;
  o.fire = fire;
  o.frames = frames;
  RunContext ctx;
  std::printf("frame  centroid_z  top_z(d>0.05)  max_density  max_K  max_flame  max_speed  rel_div  iters  s/frame\n");
  simulateSmoke(o, ctx, [&](int f, const SmokeState& s, const SolverStats& st) {
    double mass = 0.0, mz = 0.0, top = 0.0, maxd = 0.0, maxh = 0.0, maxf = 0.0;
    for (int k = 0; k < s.n; ++k)
      for (int j = 0; j < s.n; ++j)
        for (int i = 0; i < s.n; ++i) {
          const double d = s.density.at(i, j, k);
          const double z = s.toWorld(glm::dvec3(i, j, k)).z;
          mass += d;
          mz += d * z;
          if (d > 0.05) top = std::max(top, z);
          maxd = std::max(maxd, d);
          maxh = std::max(maxh, s.heat.at(i, j, k));
          maxf = std::max(maxf, s.flame.at(i, j, k));
        }
    if (f % 5 == 0 || f == 1)
      std::printf("%5d  %10.3f  %13.3f  %11.3f  %5.0f  %9.3f  %9.3f  %7.1e  %5d  %7.3f\n", f,
                  mass > 0 ? mz / mass : 0.0, top, maxd, kelvinFromHeat(maxh, fire), maxf, st.maxSpeed,
                  st.relativeDivergence(), st.pressureIterations, st.secondsPerFrame);
  });
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "look") {
    look(argc > 2 ? std::atoi(argv[2]) : 64, argc > 3 && std::string(argv[3]) == "fire",
         argc > 4 ? std::atoi(argv[4]) : 120);
    return 0;
  }
  const int frames = argc > 1 ? std::atoi(argv[1]) : 12;
  std::printf("builtin:rising-smoke, %d frames, substeps 2, seconds per frame (mean over the frames)\n", frames);
  std::printf("%4s  %-9s  %-15s  %7s  %9s  %12s  %12s  %10s\n", "N", "pressure", "advection", "threads", "s/frame",
              "cpu s/frame", "iters/step", "rel_div");
  for (int n : {32, 64})
    for (PressureSolver p : {PressureSolver::Pcg, PressureSolver::Multigrid})
      for (Advection a : {Advection::SemiLagrangian, Advection::MacCormack})
        for (int threads : {1, 2}) {
          SmokeOptions o;
          o.resolution = n;
          o.frames = frames;
          o.pressure = p;
          o.advection = a;
          RunContext ctx;
          ctx.threads = threads;
          double seconds = 0.0, iterations = 0.0, rel = 0.0;
          const double cpu0 = processCpuSeconds();
          simulateSmoke(o, ctx, [&](int, const SmokeState&, const SolverStats& st) {
            seconds += st.secondsPerFrame;
            iterations += st.pressureIterations;
            rel = st.relativeDivergence();
          });
          const double cpu = processCpuSeconds() - cpu0;
          std::printf("%4d  %-9s  %-15s  %7d  %9.4f  %12.4f  %12.1f  %10.2e\n", n,
                      p == PressureSolver::Pcg ? "pcg" : "multigrid",
                      a == Advection::MacCormack ? "maccormack" : "semi-lagrangian", threads, seconds / frames,
                      cpu / frames, iterations / (frames * o.substeps), rel);
          std::fflush(stdout);
        }
  return 0;
}
