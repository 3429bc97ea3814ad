// Autosave and recovery under SIGKILL: a replay draws strokes on the exemplar of a small project
// (autosave every second) and is killed at a random moment, PLUME_KILL_ROUNDS times (default 5;
// scripts/kill-test.sh runs 50). Every time the project opens in its saved state, and the
// recovery copy, when there is one, is a whole project holding the strokes drawn up to its
// autosave, in order; a second replay restores it, saves and quits, and the project then holds
// them, the copy gone.
#include <doctest/doctest.h>

#include <cstdlib>
#include <random>

#include <fmt/format.h>

#include "app_test_support.h"
#include "project/project.h"

namespace plume {
namespace {

/// A replay drawing `drags` strokes on frame `frame`, a third of a second apart, then waiting.
std::string drawingReplay(const std::filesystem::path& proj, int frame, int drags) {
  std::string steps = fmt::format(
      R"([{{"do": "open", "path": "{}"}}, {{"do": "wait_idle", "timeout": 240}}, {{"do": "frame", "frame": {}}},
  {{"do": "tool", "name": "stroke"}}, {{"do": "brush", "size": 6}})",
      proj.string(), frame);
  for (int i = 0; i < drags; ++i)
    steps += fmt::format(R"(, {{"do": "drag", "from": [{}, 40], "to": [{}, {}], "steps": 10}}, {{"do": "frames", "count": 10}})",
                         16 + i * 3, 50 + i * 2, 24 + i * 2);
  return steps + R"(, {"do": "frames", "count": 6000}, {"do": "quit"}])";
}

std::size_t strokesOf(const project::Project& p, int frame) { return p.exemplar(frame)->strokes.size(); }

}  // namespace

TEST_CASE("a killed app leaves the project whole and its autosaved strokes restorable") {
  test::skipWithoutXvfb();
  const test::TempDir tmp("plume-app-kill");
  const std::filesystem::path pristine = tmp / "pristine", proj = tmp / "run" / "proj";
  test::makeProject(pristine);
  const project::Project made = project::loadProject(pristine);
  const int frame = made.exemplars.front().frame;
  const std::size_t before = strokesOf(made, frame);
  test::writeFile(tmp / "run" / "config" / "plume" / "app.json", R"({"autosave_seconds": 1})");
  const char* roundsEnv = std::getenv("PLUME_KILL_ROUNDS");
  const int rounds = roundsEnv ? std::max(1, std::atoi(roundsEnv)) : 5;
  std::mt19937 rng(20261222);
  std::uniform_real_distribution<double> when(2.0, 10.0);  // from before the first autosave on
  int recovered = 0;
  for (int round = 0; round < rounds; ++round) {
    std::filesystem::remove_all(proj);
    std::filesystem::copy(pristine, proj, std::filesystem::copy_options::recursive);
    const double killAt = when(rng);
    CAPTURE(round);
    CAPTURE(killAt);
    test::writeFile(tmp / "run" / "replay.json", drawingReplay(proj, frame, 24));
    const int status = test::replayStatus(tmp / "run", killAt);
    REQUIRE_MESSAGE(status == 137, "the replay ended before the kill: " << test::readText(tmp / "run" / "err.txt"));
    // The project is as saved: never half-written, none of the unsaved strokes in it.
    const project::Project after = project::loadProject(proj);
    CHECK(strokesOf(after, frame) == before);
    const std::filesystem::path copy = proj / ".recovery";  // docs/formats.md
    if (!std::filesystem::exists(project::manifestPath(copy))) continue;  // killed before the first autosave
    // The copy is a whole project: the strokes drawn up to its autosave, after the saved ones.
    const project::Project saved = project::loadProject(copy);
    const std::size_t n = strokesOf(saved, frame);
    CHECK(n > before);
    CHECK(n <= before + 24);
    for (std::size_t i = 0; i < before; ++i)
      CHECK(saved.exemplar(frame)->strokes[i].points == made.exemplar(frame)->strokes[i].points);
    // Restored, saved: the project holds them, and the copy is gone.
    test::writeFile(tmp / "run" / "replay.json",
                    fmt::format(R"([{{"do": "open", "path": "{}"}}, {{"do": "wait_idle", "timeout": 240}},
      {{"do": "recovery", "action": "restore"}}, {{"do": "save"}}, {{"do": "wait_idle"}}, {{"do": "quit"}}])",
                                proj.string()));
    test::runReplay(tmp / "run");
    CHECK(strokesOf(project::loadProject(proj), frame) == n);
    CHECK_FALSE(std::filesystem::exists(copy));
    ++recovered;
  }
  MESSAGE(rounds << " kills, " << recovered << " with a recovery copy restored");
  CHECK(recovered > 0);
}

}  // namespace plume
