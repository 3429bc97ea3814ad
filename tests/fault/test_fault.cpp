// Process-level fault tests (issue 18, label fault): real plume-cli processes are killed with
// SIGKILL at random moments of train, exemplar-from-render, import-exemplars and render. After
// every kill the project reopens complete — its manifest and style the ones from before the
// command or the ones an uninterrupted run writes, never a mix, every data file it names
// readable — and a rerun finishes with outputs identical to an uninterrupted run's (images
// compared by their pixels: EXR headers carry a date), no temporary left behind. SIGINT at a
// random moment stops each command within 1 s with exit 130 and a message.
//
// PLUME_FAULT_KILLS: kills per command (default 3, 1 in the sanitizer build); scripts/fault-test.sh
// runs 50 per command. The 1 s bound is scaled by test::slowdown() in the sanitizer build.
// PLUME_FAULT_SEED: the random moments' seed (default 18).
#include <doctest/doctest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "features/feature_io.h"
#include "learn/annotation.h"
#include "project/project.h"
#include "support/test_support.h"
#include "util/fs.h"
#include "util/image.h"

extern char** environ;

namespace plume {
namespace {

namespace sfs = std::filesystem;
using Clock = std::chrono::steady_clock;

int envInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}

/// A plume-cli process started with `args`, its stdout and stderr in `log`.
pid_t startCli(const std::vector<std::string>& args, const sfs::path& log) {
  std::vector<std::string> all{PLUME_CLI_PATH};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = 0;
  const int err = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  REQUIRE_MESSAGE(err == 0, "cannot start " << PLUME_CLI_PATH);
  return pid;
}

/// How a process ended.
struct Ended {
  int status = 0;
  double seconds = 0.0;  ///< from the start (or the signal) to the end
  bool exited(int code) const { return WIFEXITED(status) && WEXITSTATUS(status) == code; }
};

/// Waits for `pid`; kills it after `limit` seconds (a hang is a failure of the caller's check).
Ended waitFor(pid_t pid, Clock::time_point from, double limit = 300.0) {
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::duration<double>(Clock::now() - from).count() > limit) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return {status, std::chrono::duration<double>(Clock::now() - from).count()};
}

/// Runs plume-cli to its end; fails with its output unless it exits 0. Returns its seconds.
double runToEnd(const std::vector<std::string>& args, const sfs::path& log) {
  const auto start = Clock::now();
  const Ended e = waitFor(startCli(args, log), start);
  REQUIRE_MESSAGE(e.exited(0), fs::readText(log));
  return e.seconds;
}

/// Starts plume-cli and sends it `sig` after `after` seconds (unless it ended before). Returns
/// how it ended, seconds counted from the signal; `signalled` tells whether it was sent.
Ended interrupt(const std::vector<std::string>& args, const sfs::path& log, double after, int sig, bool* signalled) {
  const pid_t pid = startCli(args, log);
  const auto start = Clock::now();
  int status = 0;
  while (std::chrono::duration<double>(Clock::now() - start).count() < after) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      *signalled = false;
      return {status, 0.0};
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  *signalled = true;
  const auto sent = Clock::now();
  ::kill(pid, sig);
  return waitFor(pid, sent, 60.0);
}

std::uint64_t fnv(std::string_view bytes, std::uint64_t h = 1469598103934665603ull) {
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  return h;
}

/// What a file holds: an image's size and pixels, any other file's bytes.
std::uint64_t contentHash(const sfs::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".exr") {
    const Image im = readImage(file);
    const std::string dims = fmt::format("{}x{}x{}", im.width, im.height, im.channels);
    return fnv({reinterpret_cast<const char*>(im.pixels.data()), im.pixels.size() * sizeof(float)}, fnv(dims));
  }
  return fnv(fs::readText(file));
}

/// Files whose content is timings (feature and render reports) are left out: they differ run to run.
bool timings(const sfs::path& rel) {
  const std::string name = rel.filename().string();
  return (rel.parent_path().filename() == "features" && rel.extension() == ".json") || name == "render.json" ||
         name == "run.json";
}

/// Every file under `dir` (hidden ones too: a temporary left behind shows) → its content hash.
std::map<std::string, std::uint64_t> fingerprint(const sfs::path& dir) {
  std::map<std::string, std::uint64_t> out;
  if (!sfs::exists(dir)) return out;
  for (const auto& entry : sfs::recursive_directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const sfs::path rel = sfs::relative(entry.path(), dir);
    out[rel.string()] = timings(rel) ? 0 : contentHash(entry.path());
  }
  return out;
}

std::string textOr(const sfs::path& file, const std::string& absent) {
  return sfs::exists(file) ? fs::readText(file) : absent;
}

/// One command under test: the project it starts from, its arguments, and its uninterrupted run.
struct Command {
  std::string name;
  sfs::path before;  ///< the project before the command (copied for every run)
  std::function<std::vector<std::string>(const sfs::path& project, const sfs::path& out)> args;
  sfs::path after, afterOut;  ///< the project and output folder after an uninterrupted run
  double seconds = 0.0;       ///< how long that took
};

/// The project in `dir` (and the render in `out`) after a kill: the project loads; its manifest
/// and style are as before the command or as after an uninterrupted run; every cached feature
/// frame and rendered image there is readable.
void checkComplete(const sfs::path& dir, const sfs::path& out, const sfs::path& before, const sfs::path& after) {
  CHECK_NOTHROW((void)project::loadProject(dir));
  const std::string manifest = fs::readText(project::manifestPath(dir));
  CHECK((manifest == fs::readText(project::manifestPath(before)) ||
         manifest == fs::readText(project::manifestPath(after))));
  const std::string style = textOr(dir / "style.json", "absent");
  CHECK((style == textOr(before / "style.json", "absent") || style == textOr(after / "style.json", "absent")));
  for (const sfs::path& folder : {dir / "features", out / "frames", out / "attributes"}) {
    if (!sfs::exists(folder)) continue;
    for (const auto& entry : sfs::directory_iterator(folder)) {
      const std::string name = entry.path().filename().string();
      if (name.front() == '.') continue;  // a temporary: swept by the next run
      CAPTURE(entry.path());
      if (entry.path().extension() == ".exr" || entry.path().extension() == ".png")
        CHECK_NOTHROW((void)readImage(entry.path()));
      if (entry.path().extension() == ".json") CHECK_NOTHROW((void)json::parseFile(entry.path(), json::kFeatureMetadata));
    }
  }
}

/// The shot the commands work on.
struct Shot {
  int res = 32;               ///< the builtin rising smoke's resolution
  int frames = 12;
  int width = 128;            ///< exemplar (feature) width
  int canvas = 128;           ///< render canvas width
  bool releaseEveryFrame = false;  ///< the release exemplar copied to every frame of the shot
  bool render = true;              ///< render is among the commands
  std::string scene() const { return fmt::format("builtin:rising-smoke?res={}&frames={}", res, frames); }
};

/// The fixture: a project as `new` leaves it, then after exemplar-from-render and after train,
/// and a folder of the released code's exemplar files made from the exemplar.
struct Fixture {
  Shot shot;
  test::TempDir tmp{"plume-fault"};
  sfs::path made = tmp / "new", fromRender = tmp / "from-render", trained = tmp / "trained", release = tmp / "release";

  explicit Fixture(Shot s) : shot(std::move(s)) {
    runToEnd({"new", shot.scene(), made.string(), "--width", std::to_string(shot.width), "-q"}, tmp / "log.txt");
    sfs::copy(made, fromRender, sfs::copy_options::recursive);
    runToEnd({"exemplar-from-render", fromRender.string(), "-q"}, tmp / "log.txt");
    sfs::copy(fromRender, trained, sfs::copy_options::recursive);
    runToEnd({"train", trained.string(), "-q"}, tmp / "log.txt");
    writeRelease();
    addCommands();
  }

  /// annotation_NNN.json, exemplar_NNN.png and alpha_NNN.png of each exemplar made from the
  /// render (or of the first, for every frame of the shot).
  void writeRelease() {
    const project::Project p = project::loadProject(fromRender);
    sfs::create_directories(release);
    std::vector<std::pair<int, const learn::ExemplarAnnotation*>> files;
    for (const auto& e : p.exemplars) files.push_back({e.frame, &e});
    if (shot.releaseEveryFrame) {
      files.clear();
      for (int frame = 1; frame <= shot.frames; ++frame) files.push_back({frame, &p.exemplars.front()});
    }
    for (const auto& [frame, exemplar] : files) {
      const learn::ExemplarAnnotation& e = *exemplar;
      learn::writeReleaseAnnotations(release / fmt::format("annotation_{:03d}.json", frame), e.strokes);
      writeImage(release / fmt::format("exemplar_{:03d}.png", frame), e.color);
      Image alpha(e.width, e.height, 4);
      for (int y = 0; y < e.height; ++y)
        for (int x = 0; x < e.width; ++x) {
          for (int c = 0; c < 3; ++c) alpha.at(x, y, c) = e.color.at(x, y, c);
          alpha.at(x, y, 3) = e.mask.empty() ? 1.0f : e.mask.at(x, y, 0);
        }
      writeImage(release / fmt::format("alpha_{:03d}.png", frame), alpha);
    }
  }

  std::vector<Command> commands;

  /// The commands, each run once to its end from its starting project: the reference.
  void addCommands() {
    commands = {
        {"exemplar-from-render", made, [](const sfs::path& p, const sfs::path&) {
           return std::vector<std::string>{"exemplar-from-render", p.string(), "-q"};
         }},
        {"import-exemplars", made, [r = release](const sfs::path& p, const sfs::path&) {
           return std::vector<std::string>{"import-exemplars", p.string(), r.string(), "-q"};
         }},
        {"train", fromRender, [](const sfs::path& p, const sfs::path&) {
           return std::vector<std::string>{"train", p.string(), "-q"};
         }},
        {"render", trained, [canvas = std::to_string(shot.canvas)](const sfs::path& p, const sfs::path& out) {
           return std::vector<std::string>{"render", p.string(), "--out", out.string(), "--canvas", canvas, "-q"};
         }},
    };
    if (!shot.render) commands.pop_back();
    for (Command& c : commands) {
      c.after = tmp / ("ref-" + c.name);
      c.afterOut = tmp / ("ref-out-" + c.name);
      sfs::copy(c.before, c.after, sfs::copy_options::recursive);
      c.seconds = runToEnd(c.args(c.after, c.afterOut), tmp / "ref.log");
    }
  }
};

/// The kill tests' shot: small, so that many kills fit in a test.
Fixture& smallShot() {
  static Fixture f(Shot{});
  return f;
}

/// The interrupt tests' shot for the project commands: each works for seconds (the exemplar at
/// 512 pixels, the release's exemplar on every frame). Render is interrupted on the small shot.
Fixture& largerShot() {
  static Fixture f(Shot{.res = 48, .width = 512, .releaseEveryFrame = true, .render = false});
  return f;
}

/// A fresh copy of `from` at `dir` (and no `out`).
void reset(const sfs::path& from, const sfs::path& dir, const sfs::path& out) {
  sfs::remove_all(dir);
  sfs::remove_all(out);
  sfs::copy(from, dir, sfs::copy_options::recursive);
}

}  // namespace

TEST_CASE("SIGKILL at random moments: the project reopens complete, a rerun ends as an uninterrupted run") {
  Fixture& f = smallShot();
  const int kills = std::max(1, envInt("PLUME_FAULT_KILLS", test::sanitized() ? 1 : 3));
  std::mt19937 rng(unsigned(envInt("PLUME_FAULT_SEED", 18)));
  int total = 0, midway = 0;
  for (const Command& c : f.commands) {
    CAPTURE(c.name);
    // The uninterrupted run's time bounds the kill moments; its outputs are the reference.
    const auto refProject = fingerprint(c.after);
    const auto refRender = fingerprint(c.afterOut);
    std::uniform_real_distribution<double> when(0.0, 0.9 * c.seconds);  // most land before the end
    const sfs::path dir = f.tmp / "run", out = f.tmp / "run-out";
    for (int k = 0; k < kills; ++k) {
      const double at = when(rng);
      CAPTURE(k);
      CAPTURE(at);
      reset(c.before, dir, out);
      bool signalled = false;
      const Ended e = interrupt(c.args(dir, out), f.tmp / "run.log", at, SIGKILL, &signalled);
      if (signalled && WIFSIGNALED(e.status))
        ++midway;
      else  // it ended first (or in the instant before the kill)
        CHECK(e.exited(0));
      checkComplete(dir, out, c.before, c.after);
      runToEnd(c.args(dir, out), f.tmp / "rerun.log");
      CHECK(fingerprint(dir) == refProject);
      CHECK(fingerprint(out) == refRender);
      ++total;
    }
  }
  MESSAGE(total << " kills (" << midway << " while the command ran), every project complete after it");
}

TEST_CASE("SIGINT at a random moment stops each command within a second, with a message and exit 130") {
  // A process spends its first ~0.4 s loading its 270 shared libraries (OpenImageIO's and
  // OpenVDB's dependencies; measured with perf: symbol relocation); a SIGINT then ends it at once,
  // by the default action, before Plume's handler exists. The moments are drawn after that.
  std::mt19937 rng(unsigned(envInt("PLUME_FAULT_SEED", 18)) + 1);
  std::vector<std::pair<Fixture*, Command>> commands;
  if (test::sanitized()) {  // 5–10× slower: the small shot's commands are long enough
    for (const Command& c : smallShot().commands) commands.push_back({&smallShot(), c});
  } else {
    for (const Command& c : largerShot().commands) commands.push_back({&largerShot(), c});
    commands.push_back({&smallShot(), smallShot().commands.back()});
  }
  for (const auto& [fixture, command] : commands) {
    const Fixture& f = *fixture;
    const Command& c = command;
    CAPTURE(c.name);
    const double startup = test::sanitized() ? 1.2 : 0.6;  // measured: 0.4 s, 0.7 s sanitized
    if (c.seconds < startup / 0.9 + 0.3) {
      MESSAGE(c.name << " takes " << c.seconds << " s in all: nothing to interrupt");
      continue;
    }
    const sfs::path dir = f.tmp / "int", out = f.tmp / "int-out";
    std::uniform_real_distribution<double> when(startup, 0.9 * c.seconds);
    int handled = 0;
    double slowest = 0.0;
    for (int attempt = 0; attempt < 3; ++attempt) {
      reset(c.before, dir, out);
      const double at = when(rng);
      CAPTURE(at);
      bool signalled = false;
      const Ended e = interrupt(c.args(dir, out), f.tmp / "int.log", at, SIGINT, &signalled);
      if (!signalled) continue;  // it finished first
      const std::string log = fs::readText(f.tmp / "int.log");
      CAPTURE(log);
      CHECK(e.seconds < 1.0 * test::slowdown());
      slowest = std::max(slowest, e.seconds);
      checkComplete(dir, out, c.before, c.after);
      if (WIFSIGNALED(e.status) && WTERMSIG(e.status) == SIGINT) continue;  // before the handler
      if (e.exited(0)) {  // the signal came after the commit point: the work is whole
        CHECK(fingerprint(dir) == fingerprint(c.after));
        continue;
      }
      CHECK(e.exited(130));
      CHECK(log.find("interrupted (SIGINT)") != std::string::npos);
      ++handled;
    }
    CHECK(handled > 0);
    MESSAGE(c.name << " (" << c.seconds << " s): " << handled << " of 3 SIGINTs handled, the slowest stop "
                   << slowest << " s after the signal");
  }
}

}  // namespace plume
