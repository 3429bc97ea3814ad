#include <doctest/doctest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "scene/builtin/smoke_solver.h"
#include "scene/builtin/solver_cache.h"
#include "scene/builtin/solver_fluid.h"
#include "scene/builtin/solver_grid.h"
#include "scene/builtin/solver_pressure.h"
#include "support/test_support.h"
#include "util/hash.h"

using namespace plume;
using namespace plume::scene;
using namespace plume::scene::builtin;

namespace {

SmokeOptions smallOptions(int n, int frames) {
  SmokeOptions o;
  o.resolution = n;
  o.frames = frames;
  return o;
}

/// Runs a simulation and returns the state after the last frame; checks every frame's divergence.
SmokeState runAndCheck(const SmokeOptions& o, const RunContext& ctx, double* worstRelative = nullptr) {
  SmokeState last;
  double worst = 0.0;
  simulateSmoke(o, ctx, [&](int, const SmokeState& s, const SolverStats& st) {
    worst = std::max(worst, st.relativeDivergence());
    last = s;
  });
  if (worstRelative) *worstRelative = worst;
  return last;
}

bool sameBits(const Field3& a, const Field3& b) {
  return a.v.size() == b.v.size() && std::memcmp(a.v.data(), b.v.data(), a.v.size() * sizeof(double)) == 0;
}

double centroidZ(const SmokeState& s) {
  double mass = 0.0, mz = 0.0;
  for (int k = 0; k < s.n; ++k)
    for (int j = 0; j < s.n; ++j)
      for (int i = 0; i < s.n; ++i) {
        mass += s.density.at(i, j, k);
        mz += s.density.at(i, j, k) * s.toWorld(glm::dvec3(i, j, k)).z;
      }
  return mass > 0.0 ? mz / mass : 0.0;
}

/// Sets PLUME_CACHE_DIR to a fresh folder for the lifetime of the object.
class ScopedCache {
 public:
  ScopedCache() : dir_("plume-solver-cache") { ::setenv("PLUME_CACHE_DIR", dir_.path().c_str(), 1); }
  ~ScopedCache() {
    if (previous_.empty())
      ::unsetenv("PLUME_CACHE_DIR");
    else
      ::setenv("PLUME_CACHE_DIR", previous_.c_str(), 1);
  }
  const std::filesystem::path& path() const { return dir_.path(); }

 private:
  std::string previous_ = std::getenv("PLUME_CACHE_DIR") ? std::getenv("PLUME_CACHE_DIR") : "";
  test::TempDir dir_;
};

}  // namespace

TEST_CASE("poisson solvers reach tight residuals on a lattice with an obstacle") {
  const glm::ivec3 n(32);
  std::vector<std::uint8_t> solid(std::size_t(n.x) * n.y * n.z, 0);
  for (int k = 0; k < n.z; ++k)
    for (int j = 0; j < n.y; ++j)
      for (int i = 0; i < n.x; ++i)
        if (glm::length(glm::dvec3(i, j, k) - glm::dvec3(15.5, 13.0, 17.0)) < 6.0)
          solid[(std::size_t(k) * n.y + j) * n.x + i] = 1;
  PoissonSystem system(n, solid);
  CHECK(system.levelCount() >= 3);
  Field3 b(n);
  Rng rng(7);
  for (std::size_t c = 0; c < b.v.size(); ++c) b.v[c] = system.finest().fluid[c] ? rng.uniform(-1.0, 1.0) : 0.0;
  RunContext ctx;
  PoissonSettings settings;
  settings.tolerance = 1e-9;
  settings.maxIterations = 300;
  for (int which = 0; which < 3; ++which) {
    Field3 x(n);
    const PoissonResult r = which == 0   ? system.solvePcg(ctx, b, x, settings, Preconditioner::Multigrid)
                            : which == 1 ? system.solvePcg(ctx, b, x, settings, Preconditioner::Jacobi)
                                         : system.solveMultigrid(ctx, b, x, settings);
    MESSAGE("solver " << which << ": " << r.iterations << " iterations");
    CHECK(r.converged);
    CHECK(r.residualMax <= 1e-9);
    Field3 ax(n);
    system.apply(ctx, x, ax);
    double worst = 0.0;
    for (std::size_t c = 0; c < b.v.size(); ++c) worst = std::max(worst, std::abs(ax.v[c] - b.v[c]));
    CHECK(worst <= 1e-9);
    if (which == 0) CHECK(r.iterations < 30);
    if (which == 2) CHECK(r.iterations < 40);
  }
}

TEST_CASE("projection leaves the field incompressible for PCG and multigrid") {
  for (PressureSolver p : {PressureSolver::Pcg, PressureSolver::Multigrid}) {
    SmokeOptions o = smallOptions(24, 10);
    o.pressure = p;
    RunContext ctx;
    double worst = 1.0;
    const SmokeState s = runAndCheck(o, ctx, &worst);
    CAPTURE(int(p));
    CHECK(worst <= 1e-4);
    CHECK(worst > 0.0);
    const double maxSpeed = std::max({maxAbs(ctx, s.u), maxAbs(ctx, s.v), maxAbs(ctx, s.w)});
    CHECK(maxSpeed > 0.1);
    CHECK(maxDivergenceTimesDx(ctx, s) / maxSpeed <= 1e-4);
  }
  SmokeOptions jacobi = smallOptions(16, 4);
  jacobi.pcgMultigridPreconditioner = false;
  double worst = 1.0;
  runAndCheck(jacobi, RunContext{}, &worst);
  CHECK(worst <= 1e-4);
}

TEST_CASE("results are bit-identical between runs and thread counts") {
  // 32³ = kParallelCells: the fine-level loops and reductions really run in parallel.
  SmokeOptions o = smallOptions(32, 4);
  o.advection = Advection::MacCormack;
  RunContext one, two, all;
  one.threads = 1;
  two.threads = 2;
  all.threads = 0;
  const SmokeState a = runAndCheck(o, one);
  const SmokeState b = runAndCheck(o, two);
  const SmokeState c = runAndCheck(o, all);
  const SmokeState d = runAndCheck(o, two);
  REQUIRE(std::int64_t(o.resolution) * o.resolution * o.resolution >= kParallelCells);
  CHECK(sameBits(a.density, b.density));
  CHECK(sameBits(a.density, c.density));
  CHECK(sameBits(b.density, d.density));
  CHECK(sameBits(a.heat, b.heat));
  CHECK(sameBits(a.w, b.w));
  CHECK(sameBits(a.u, c.u));

  SmokeOptions m = smallOptions(32, 3);
  m.pressure = PressureSolver::Multigrid;
  m.fire = true;
  CHECK(sameBits(runAndCheck(m, one).flame, runAndCheck(m, two).flame));
}

TEST_CASE("the perturbation breaks the plume's mirror symmetry") {
  SmokeOptions o = smallOptions(24, 12);
  const SmokeState s = runAndCheck(o, RunContext{});
  double asym = 0.0, total = 0.0;
  for (int k = 0; k < s.n; ++k)
    for (int j = 0; j < s.n; ++j)
      for (int i = 0; i < s.n; ++i) {
        asym += std::abs(s.density.at(i, j, k) - s.density.at(s.n - 1 - i, j, k));
        total += s.density.at(i, j, k);
      }
  CHECK(total > 0.0);
  CHECK(asym / total > 0.01);
}

TEST_CASE("advection keeps a constant field constant") {
  SmokeState s = makeInitialState(smallOptions(16, 1));
  // A swirling, non-uniform velocity field (world units per second).
  for (int k = 0; k < s.n; ++k)
    for (int j = 0; j < s.n; ++j)
      for (int i = 0; i <= s.n; ++i) s.u.at(i, j, k) = 0.8 * std::sin(0.4 * j + 0.3 * k);
  for (int k = 0; k < s.n; ++k)
    for (int j = 0; j <= s.n; ++j)
      for (int i = 0; i < s.n; ++i) s.v.at(i, j, k) = -0.6 * std::cos(0.5 * i);
  for (int k = 0; k <= s.n; ++k)
    for (int j = 0; j < s.n; ++j)
      for (int i = 0; i < s.n; ++i) s.w.at(i, j, k) = 1.1 + 0.3 * std::sin(0.2 * i * j);
  Field3 constant(s.density.n, 0.7), out;
  RunContext ctx;
  for (Advection a : {Advection::SemiLagrangian, Advection::MacCormack}) {
    advectField(ctx, s, constant, out, glm::dvec3(0.0), 0.05, a);
    double worst = 0.0;
    for (double v : out.v) worst = std::max(worst, std::abs(v - 0.7));
    CHECK(worst < 1e-12);
  }
  Field3 faces(s.u.n, -0.25);
  advectField(ctx, s, faces, out, glm::dvec3(0.5, 0.0, 0.0), 0.05, Advection::SemiLagrangian);
  double worst = 0.0;
  for (double v : out.v) worst = std::max(worst, std::abs(v + 0.25));
  CHECK(worst < 1e-12);
}

TEST_CASE("smoke flows around a solid sphere") {
  SmokeOptions o = smallOptions(24, 20);
  o.obstacle = SphereObstacle{glm::dvec3(0.05, 0.0, 0.8), 0.3};
  RunContext ctx;
  double worst = 1.0;
  const SmokeState s = runAndCheck(o, ctx, &worst);
  CHECK(worst <= 1e-4);
  int solidCells = 0;
  double insideDensity = 0.0, nearDensity = 0.0, faceFlow = 0.0, maxFace = 0.0;
  for (int k = 0; k < s.n; ++k)
    for (int j = 0; j < s.n; ++j)
      for (int i = 0; i < s.n; ++i) {
        if (s.isSolid(i, j, k)) {
          ++solidCells;
          insideDensity = std::max(insideDensity, std::abs(s.density.at(i, j, k)));
          faceFlow =
              std::max({faceFlow, std::abs(s.u.at(i, j, k)), std::abs(s.u.at(i + 1, j, k)), std::abs(s.v.at(i, j, k)),
                        std::abs(s.v.at(i, j + 1, k)), std::abs(s.w.at(i, j, k)), std::abs(s.w.at(i, j, k + 1))});
        } else {
          const double r = glm::length(s.toWorld(glm::dvec3(i, j, k)) - o.obstacle->center);
          if (r < o.obstacle->radius + 2.0 * s.dx) nearDensity = std::max(nearDensity, s.density.at(i, j, k));
        }
        maxFace = std::max(maxFace, std::abs(s.w.at(i, j, k)));
      }
  CHECK(solidCells > 50);
  CHECK(insideDensity == 0.0);
  CHECK(faceFlow == 0.0);  // normal velocity through the sphere's faces
  CHECK(maxFace > 0.1);
  CHECK(nearDensity > 0.05);  // the plume reached the sphere
  const VolumeFrame f = makeVolumeFrame(s, 20);
  for (int k = 0; k < s.n; ++k)
    for (int j = 0; j < s.n; ++j)
      for (int i = 0; i < s.n; ++i)
        if (s.isSolid(i, j, k)) CHECK(f.velocity->at(i, j, k) == glm::dvec3(0.0));
}

TEST_CASE("fire reports Kelvin temperatures, flame and fuel") {
  SmokeOptions o = smallOptions(24, 15);
  o.fire = true;
  const SmokeState s = runAndCheck(o, RunContext{});
  const VolumeFrame f = makeVolumeFrame(s, 15);
  REQUIRE(f.find(channel::kTemperature));
  REQUIRE(f.find(channel::kFlame));
  REQUIRE(f.find(channel::kFuel));
  REQUIRE(f.find(channel::kDensity));
  const ValueRange t = f.find(channel::kTemperature)->range();
  const ValueRange fl = f.find(channel::kFlame)->range();
  CHECK(t.min >= 290.0);
  CHECK(t.max > 1500.0);
  CHECK(t.max < 2100.0);
  CHECK(fl.min >= 0.0);
  CHECK(fl.max <= 1.0001);
  CHECK(fl.max > 0.5);
  CHECK(f.find(channel::kFuel)->range().max > 0.1);
  CHECK(f.find(channel::kDensity)->range().max > 0.05);  // smoke produced by burning
}

TEST_CASE("buoyancy lifts the density centroid over time") {
  SmokeOptions o = smallOptions(24, 24);
  std::vector<double> z;
  simulateSmoke(o, RunContext{}, [&](int, const SmokeState& s, const SolverStats&) { z.push_back(centroidZ(s)); });
  REQUIRE(z.size() == 24);
  CHECK(z[4] > 0.0);
  CHECK(z[11] > z[4] + 0.05);
  CHECK(z[23] > z[11] + 0.05);
}

TEST_CASE("volume frames map cell centres to the world box") {
  SmokeOptions o = smallOptions(16, 1);
  o.domainSize = 4.0;
  SmokeState s = makeInitialState(o);
  const VolumeFrame f = makeVolumeFrame(s, 1);
  const DenseGrid& d = *f.find(channel::kDensity);
  CHECK(d.dims() == glm::ivec3(16));
  const glm::dvec4 c0 = d.indexToWorld() * glm::dvec4(0, 0, 0, 1);
  CHECK(c0.x == doctest::Approx(-2.0 + 0.125));
  CHECK(c0.z == doctest::Approx(0.125));
  CHECK(d.voxelSize().x == doctest::Approx(0.25));
  CHECK(d.worldBounds().hi.z == doctest::Approx(4.0));
  CHECK(f.find(channel::kTemperature)->range().min == doctest::Approx(300.0));
}

TEST_CASE("the smoke source caches frames on disk") {
  ScopedCache cache;
  SmokeOptions o = smallOptions(16, 3);
  RunContext ctx;
  auto source = makeSmokeSource(o, ctx);
  const std::int64_t before = smokeSimulationCount();
  const VolumeFrame f2 = source->load(2, ctx);
  CHECK(smokeSimulationCount() == before + 1);
  const VolumeFrame f3 = source->load(3, ctx);
  auto again = makeSmokeSource(o, ctx);
  const VolumeFrame g2 = again->load(2, ctx);
  CHECK(smokeSimulationCount() == before + 1);  // served from the cache
  REQUIRE(g2.find(channel::kDensity));
  CHECK(g2.find(channel::kDensity)->data() == f2.find(channel::kDensity)->data());
  CHECK(g2.velocity->z.data() == f2.velocity->z.data());
  CHECK(g2.find(channel::kDensity)->indexToWorld() == f2.find(channel::kDensity)->indexToWorld());
  CHECK(f3.frame == 3);

  // Identical to an uncached simulation.
  std::vector<float> direct;
  simulateSmoke(o, ctx, [&](int f, const SmokeState& s, const SolverStats&) {
    if (f == 2) direct = makeVolumeFrame(s, f).find(channel::kDensity)->data();
  });
  CHECK(direct == f2.find(channel::kDensity)->data());

  const std::vector<std::string> names = source->channels();
  CHECK(names == std::vector<std::string>{"density", "temperature", "velocity"});
  const std::vector<GridInfo> infos = source->inspect(2, ctx);
  REQUIRE(infos.size() == 3);
  CHECK(infos[0].name == "density");
  CHECK(infos[0].storage == "plume solver cache");
  CHECK(infos[0].activeVoxels > 0);
  CHECK(infos[0].max > 0.5);
  CHECK(infos[0].max <= 1.0);
  CHECK(infos[0].indexMin.x <= infos[0].indexMax.x);
  CHECK(!infos[0].worldBounds.empty());
  CHECK(infos[1].min >= 300.0);
  CHECK(infos[2].type == "vec3");
  CHECK(infos[2].maxVec.z > 0.0);
  CHECK(smokeSimulationCount() == before + 1);

  CHECK_THROWS_AS(source->load(0, ctx), InputError);
  CHECK_THROWS_AS(source->load(4, ctx), InputError);
}

TEST_CASE("a corrupt cache file is re-simulated; bad options are input errors") {
  ScopedCache cache;
  SmokeOptions o = smallOptions(12, 2);
  RunContext ctx;
  const VolumeFrame good = makeSmokeSource(o, ctx)->load(1, ctx);
  const std::filesystem::path file = cache.path() / "sim" / fmt::format("{:016x}", smokeCacheKey(o)) / "frame_0001.bin";
  REQUIRE(std::filesystem::exists(file));
  std::filesystem::resize_file(file, std::filesystem::file_size(file) / 2);
  CHECK_THROWS_AS(readFrameFile(file), InputError);
  const std::int64_t before = smokeSimulationCount();
  const VolumeFrame again = makeSmokeSource(o, ctx)->load(1, ctx);
  CHECK(smokeSimulationCount() == before + 1);
  CHECK(again.find(channel::kDensity)->data() == good.find(channel::kDensity)->data());

  SmokeOptions bad = o;
  bad.resolution = 2;
  CHECK_THROWS_AS(makeSmokeSource(bad, ctx), InputError);
  bad = o;
  bad.fps = 0.0;
  CHECK_THROWS_AS(makeSmokeSource(bad, ctx), InputError);
  CHECK(smokeCacheKey(o) != smokeCacheKey(bad));
}

TEST_CASE("concurrent loads of one cache entry simulate once and agree") {
  ScopedCache cache;
  SmokeOptions o = smallOptions(12, 3);
  RunContext ctx;
  // Two sources hold separate lock-file descriptors, so they contend exactly like two processes.
  auto a = makeSmokeSource(o, ctx);
  auto b = makeSmokeSource(o, ctx);
  const std::int64_t before = smokeSimulationCount();
  VolumeFrame fa, fb, fc;
  std::thread t1([&] { fa = a->load(3, ctx); });
  std::thread t2([&] { fb = b->load(3, ctx); });
  std::thread t3([&] { fc = a->load(1, ctx); });
  t1.join();
  t2.join();
  t3.join();
  CHECK(smokeSimulationCount() == before + 1);
  CHECK(fa.find(channel::kDensity)->data() == fb.find(channel::kDensity)->data());
  CHECK(fc.frame == 1);
  int binFiles = 0, otherFiles = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(cache.path())) {
    if (!e.is_regular_file()) continue;
    const std::string name = e.path().filename().string();
    if (e.path().extension() == ".bin")
      ++binFiles;
    else if (name != "lock" && name != "options.txt")
      ++otherFiles;
  }
  CHECK(binFiles == 3);
  CHECK(otherFiles == 0);  // no temporaries left behind
}
