#pragma once
/// What the app's end-to-end tests share: a project made by plume-cli in a temporary folder, and
/// `plume --replay` run under Xvfb (skipped with status 77 when xvfb-run is missing, except under
/// CI=true).
#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/wait.h>

#include <fmt/format.h>

#include "support/test_support.h"

namespace plume::test {

inline bool haveXvfb() { return std::system("command -v xvfb-run >/dev/null 2>&1") == 0; }

inline void skipWithoutXvfb() {
  if (haveXvfb()) return;
  const char* ci = std::getenv("CI");
  if (ci && std::string(ci) == "true") FAIL("xvfb-run is missing (apt-get install xvfb xauth)");
  MESSAGE("skipped: xvfb-run is missing (apt-get install xvfb xauth)");
  std::exit(77);
}

/// A small project made by the CLI, its exemplar made from the render.
inline void makeProject(const std::filesystem::path& proj) {
  const std::string quoted = fmt::format("'{}'", proj.string());
  auto made = test::runCli("new 'builtin:rising-smoke?res=32&frames=24' " + quoted + " --width 128 -q");
  REQUIRE_MESSAGE(made.exitCode == 0, made.err);
  made = test::runCli("exemplar-from-render " + quoted + " -q");
  REQUIRE_MESSAGE(made.exitCode == 0, made.err);
}

inline std::string readText(const std::filesystem::path& file) {
  std::ifstream in(file);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

/// Runs `plume --replay replay.json` in `dir` under Xvfb; returns its exit status. The X
/// authority file lives in `dir`: xvfb-run's own temporary folder can fail to be removed when
/// several run at once, which it reports as exit status 5. With `killAfterSeconds`, the app is
/// sent SIGKILL that long after it starts (the status is then 137).
inline int replayStatus(const std::filesystem::path& dir, double killAfterSeconds = 0.0) {
  const std::string kill = killAfterSeconds > 0.0 ? fmt::format("timeout -s KILL {:.2f} ", killAfterSeconds) : "";
  // Under the sanitizers, Mesa's DRI driver stays loaded to the end: libglvnd unloads it at exit,
  // before LeakSanitizer looks, and what the driver's globals held then shows as leaked from an
  // "<unknown module>" (tests/sanitize/lsan.supp).
  const char* dri = "/usr/lib/x86_64-linux-gnu/dri/swrast_dri.so";
  const std::string preload =
      test::sanitized() && std::filesystem::exists(dri) ? fmt::format("env LD_PRELOAD={} ", dri) : "";
  const std::string cmd = fmt::format(
      "cd '{0}' && touch Xauthority && XDG_CONFIG_HOME='{1}' timeout 450 xvfb-run -a -f '{0}/Xauthority' "
      "-s '-screen 0 1600x1000x24' {3}{4}'{2}' --replay replay.json --size 1400x900 --report report.json >out.txt "
      "2>err.txt",
      dir.string(), (dir / "config").string(), PLUME_APP_PATH, kill, preload);
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// Runs `plume --replay replay.json` in `dir` under Xvfb; fails with its stderr unless it succeeds.
inline void runReplay(const std::filesystem::path& dir) {
  const int status = replayStatus(dir);
  REQUIRE_MESSAGE(status == 0, readText(dir / "err.txt"));
  MESSAGE("replay report: " << readText(dir / "report.json"));
}

}  // namespace plume::test
