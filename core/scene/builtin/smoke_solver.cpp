/// The builtin smoke/fire source: runs the solver (solver_fluid.h), maps its state to Plume's
/// channels, and keeps every frame in a disk cache keyed by the options and kSolverVersion.
///
/// Cache protocol: frames live in fs::cacheDir()/sim/<16 hex digits>/frame_NNNN.bin, each
/// written atomically (temp file + rename). A process that needs a missing frame takes an
/// exclusive flock() on "lock" in that folder, looks again (another process may have finished
/// meanwhile) and otherwise simulates all frames, writing each as it is produced. A corrupt
/// file is reported and re-simulated.
#include "scene/builtin/smoke_solver.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>

#include <fmt/format.h>
#include <tbb/task_arena.h>

#include "scene/builtin/solver_cache.h"
#include "scene/builtin/solver_fluid.h"
#include "util/error.h"
#include "util/fs.h"
#include "util/hash.h"
#include "util/log.h"

namespace plume::scene::builtin {
namespace {

/// Bump whenever the solver's results change, so old cache entries are never reused.
constexpr std::uint64_t kSolverVersion = 3;

std::atomic<std::int64_t> gSimulations{0};

const char* advectionName(Advection a) {
  return a == Advection::MacCormack ? "maccormack" : "semi-lagrangian";
}
const char* pressureName(PressureSolver p) {
  return p == PressureSolver::Pcg ? "pcg" : "multigrid";
}

/// Holds an exclusive flock() on a file for its lifetime.
class FileLock {
 public:
  explicit FileLock(const std::filesystem::path& path) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw InputError("cannot open the smoke cache lock file", {.file = path.string()});
    while (::flock(fd_, LOCK_EX) != 0) {
      if (errno != EINTR) {
        ::close(fd_);
        throw InputError("cannot lock the smoke cache", {.file = path.string()});
      }
    }
  }
  ~FileLock() {
    ::flock(fd_, LOCK_UN);
    ::close(fd_);
  }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_ = -1;
};

GridInfo describeGrid(const std::string& name, const DenseGrid& g, const char* gridClass) {
  return describeDenseGrid(name, name, g, gridClass, "plume solver cache");
}

GridInfo describeVelocity(const VectorGrid& v) {
  return describeVectorGrid(channel::kVelocity, channel::kVelocity, v, "unknown", "plume solver cache");
}

class SmokeSource final : public VolumeSource {
 public:
  explicit SmokeSource(const SmokeOptions& options)
      : options_(options), dir_(fs::cacheDir() / "sim" / fmt::format("{:016x}", smokeCacheKey(options))) {
    makeInitialState(options);  // validates the options up front
  }

  std::string describe() const override {
    return fmt::format("builtin {} solver ({}³, {} frames at {} fps, {}, {})", options_.fire ? "fire" : "smoke",
                       options_.resolution, options_.frames, options_.fps, advectionName(options_.advection),
                       pressureName(options_.pressure));
  }

  VolumeFrame load(int frame, const RunContext& ctx) const override {
    if (frame < 1 || frame > options_.frames)
      throw InputError(fmt::format("{}: frame outside 1…{}", describe(), options_.frames), {.frame = frame});
    const std::filesystem::path path = framePath(frame);
    if (auto cached = tryRead(path)) return std::move(*cached);
    std::lock_guard<std::mutex> guard(mutex_);
    if (auto cached = tryRead(path)) return std::move(*cached);
    std::error_code ec;
    std::filesystem::create_directories(dir_, ec);
    if (ec)
      throw InputError(fmt::format("cannot create the smoke cache folder: {}", ec.message()), {.file = dir_.string()});
    {
      FileLock lock(dir_ / "lock");
      if (auto cached = tryRead(path)) return std::move(*cached);
      fs::writeTextAtomically(dir_ / "options.txt", describeOptions(options_) + "\n");
      gSimulations.fetch_add(1);
      simulateSmoke(options_, ctx, [&](int f, const SmokeState& state, const SolverStats&) {
        writeFrameFile(framePath(f), makeVolumeFrame(state, f));
      });
    }
    if (auto cached = tryRead(path)) return std::move(*cached);
    throw InternalError(fmt::format("{}: frame missing from the cache after simulating", describe()),
                        {.file = path.string(), .frame = frame});
  }

  std::vector<GridInfo> inspect(int frame, const RunContext& ctx) const override {
    const VolumeFrame f = load(frame, ctx);
    std::vector<GridInfo> infos;
    for (const std::string& name : channels()) {
      if (name == channel::kVelocity) {
        if (f.velocity) infos.push_back(describeVelocity(*f.velocity));
      } else if (const DenseGrid* g = f.find(name)) {
        infos.push_back(describeGrid(name, *g, "fog volume"));
      }
    }
    return infos;
  }

  std::vector<std::string> channels() const override {
    std::vector<std::string> c = {channel::kDensity, channel::kTemperature};
    if (options_.fire) {
      c.push_back(channel::kFlame);
      c.push_back(channel::kFuel);
    }
    c.push_back(channel::kVelocity);
    return c;
  }

 private:
  std::filesystem::path framePath(int frame) const { return dir_ / fmt::format("frame_{:04d}.bin", frame); }

  /// The cached frame, or nullopt when missing or unreadable (reported, then re-simulated).
  std::optional<VolumeFrame> tryRead(const std::filesystem::path& path) const {
    try {
      return readFrameFile(path);
    } catch (const InputError& e) {
      log::warn("{}; simulating again", e.what());
      return std::nullopt;
    }
  }

  SmokeOptions options_;
  std::filesystem::path dir_;
  mutable std::mutex mutex_;
};

}  // namespace

std::string describeOptions(const SmokeOptions& o) {
  std::string text = fmt::format(
      "resolution={} frames={} fps={:.17g} fire={} advection={} pressure={} vorticity={:.17g} buoyancy={:.17g} "
      "substeps={} domainSize={:.17g} pcgMultigridPreconditioner={} divergenceTarget={:.17g} perturbation={:.17g}",
      o.resolution, o.frames, o.fps, o.fire, advectionName(o.advection), pressureName(o.pressure), o.vorticity,
      o.buoyancy, o.substeps, o.domainSize, o.pcgMultigridPreconditioner, o.divergenceTarget, o.perturbation);
  if (o.obstacle)
    text += fmt::format(" obstacle=({:.17g},{:.17g},{:.17g}) radius={:.17g}", o.obstacle->center.x,
                        o.obstacle->center.y, o.obstacle->center.z, o.obstacle->radius);
  return text;
}

std::uint64_t smokeCacheKey(const SmokeOptions& options) {
  const std::string text = describeOptions(options);
  return hashValues({kSolverVersion, hashBytes(text.data(), text.size())});
}

std::int64_t smokeSimulationCount() {
  return gSimulations.load();
}

namespace {

void runSimulation(const SmokeOptions& options, const RunContext& ctx, const SmokeFrameCallback& onFrame) {
  SmokeSimulator sim(options);
  const double dt = 1.0 / (options.fps * options.substeps);
  for (int frame = 1; frame <= options.frames; ++frame) {
    const auto start = std::chrono::steady_clock::now();
    SolverStats stats;
    stats.frame = frame;
    for (int sub = 0; sub < options.substeps; ++sub) {
      const ProjectionStats p = sim.step(ctx, dt);
      stats.pressureIterations += p.iterations;
      stats.maxDivergenceTimesDx = p.maxDivergenceTimesDx;
      stats.maxSpeed = p.maxSpeed;
    }
    stats.secondsPerFrame = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (onFrame) onFrame(frame, sim.state(), stats);
    ctx.report(double(frame) / options.frames, options.fire ? "fire simulation" : "smoke simulation");
  }
}

}  // namespace

void simulateSmoke(const SmokeOptions& options, const RunContext& ctx, const SmokeFrameCallback& onFrame) {
  if (ctx.threads <= 1) {
    runSimulation(options, ctx, onFrame);
    return;
  }
  // One arena of ctx.threads workers for the whole run: the solver's thousands of short loops
  // then run on the caller's arena (threads = 0 inside) instead of each building its own.
  RunContext inner = ctx;
  inner.threads = 0;
  tbb::task_arena arena(ctx.threads);
  arena.execute([&] { runSimulation(options, inner, onFrame); });
}

VolumeFrame makeVolumeFrame(const SmokeState& s, int frame) {
  const bool fire = s.options.fire;
  const glm::ivec3 dims(s.n);
  glm::dmat4 m(1.0);
  m[0][0] = m[1][1] = m[2][2] = s.dx;
  m[3] = glm::dvec4(s.lo + 0.5 * s.dx, 1.0);
  VolumeFrame out;
  out.frame = frame;
  // Values below kFloor are written as exactly the background, so inspect() bounds stay tight.
  constexpr double kFloor = 1e-6;
  auto scalar = [&](const Field3& f, double scale, double offset, float background) {
    DenseGrid g(dims, m, background);
    for (std::size_t c = 0; c < f.v.size(); ++c)
      g.data()[c] = f.v[c] > kFloor ? float(offset + scale * f.v[c]) : background;
    return g;
  };
  out.scalars.emplace(channel::kDensity, scalar(s.density, 1.0, 0.0, 0.0f));
  const double kelvinScale = kelvinFromHeat(1.0, fire) - kAmbientKelvin;
  out.scalars.emplace(channel::kTemperature, scalar(s.heat, kelvinScale, kAmbientKelvin, float(kAmbientKelvin)));
  if (fire) {
    out.scalars.emplace(channel::kFlame, scalar(s.flame, 1.0, 0.0, 0.0f));
    out.scalars.emplace(channel::kFuel, scalar(s.fuel, 1.0, 0.0, 0.0f));
  }
  VectorGrid v{DenseGrid(dims, m), DenseGrid(dims, m), DenseGrid(dims, m)};
  for (int k = 0; k < s.n; ++k)
    for (int j = 0; j < s.n; ++j)
      for (int i = 0; i < s.n; ++i) {
        if (s.isSolid(i, j, k)) continue;
        v.x.at(i, j, k) = float(0.5 * (s.u.at(i, j, k) + s.u.at(i + 1, j, k)));
        v.y.at(i, j, k) = float(0.5 * (s.v.at(i, j, k) + s.v.at(i, j + 1, k)));
        v.z.at(i, j, k) = float(0.5 * (s.w.at(i, j, k) + s.w.at(i, j, k + 1)));
      }
  out.velocity = std::move(v);
  return out;
}

std::shared_ptr<const VolumeSource> makeSmokeSource(const SmokeOptions& options,
                                                    [[maybe_unused]] const RunContext& ctx) {
  return std::make_shared<SmokeSource>(options);
}

}  // namespace plume::scene::builtin
