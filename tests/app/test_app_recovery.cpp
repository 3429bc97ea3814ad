// Save, autosave and recovery under SIGKILL: a replay draws strokes on the exemplar of a small
// project (autosave every second, a save after the 8th and 16th stroke) and is killed at a random
// moment, PLUME_KILL_ROUNDS times (default 5; scripts/fault-test.sh runs 50). Every time the
// project opens in its last saved state, and the recovery copy, when there is one, is a whole
// project holding the strokes drawn up to its autosave, in order; a second replay restores it,
// saves and quits, and the project then holds them, the copy gone.
#include <doctest/doctest.h>

#include <cstdlib>
#include <random>

#include <fmt/format.h>

#include "app_test_support.h"
#include "project/project.h"

namespace plume {
namespace {

constexpr int kSaveEvery = 8;  ///< the drawing replay saves after every 8th stroke (not the last)

/// A replay drawing `drags` strokes on frame `frame`, a third of a second apart, saving after
/// every kSaveEvery-th, then waiting.
std::string drawingReplay(const std::filesystem::path& proj, int frame, int drags) {
  std::string steps = fmt::format(
      R"([{{"do": "open", "path": "{}"}}, {{"do": "wait_idle", "timeout": 240}}, {{"do": "frame", "frame": {}}},
  {{"do": "tool", "name": "stroke"}}, {{"do": "brush", "size": 6}})",
      proj.string(), frame);
  for (int i = 0; i < drags; ++i) {
    steps += fmt::format(R"(, {{"do": "drag", "from": [{}, 40], "to": [{}, {}], "steps": 10}}, {{"do": "frames", "count": 10}})",
                         16 + i * 3, 50 + i * 2, 24 + i * 2);
    if ((i + 1) % kSaveEvery == 0 && i + 1 < drags) steps += R"(, {"do": "save"})";
  }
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
  const int rounds = roundsEnv ? std::max(1, std::atoi(roundsEnv)) : test::sanitized() ? 2 : 5;
  std::mt19937 rng(20261222);
  // From before the first autosave to after the last stroke; a sanitized app runs ~3.5× slower.
  const double scale = test::sanitized() ? 3.5 : 1.0;
  std::uniform_real_distribution<double> when(2.0 * scale, 12.0 * scale);
  int recovered = 0;
  std::size_t saves = 0;
  int round = 0;
  // At least `rounds` kills, more (up to 3×) until one has left a recovery copy to restore.
  for (; round < rounds || (recovered == 0 && round < 3 * rounds); ++round) {
    std::filesystem::remove_all(proj);
    std::filesystem::copy(pristine, proj, std::filesystem::copy_options::recursive);
    const double killAt = when(rng);
    CAPTURE(round);
    CAPTURE(killAt);
    test::writeFile(tmp / "run" / "replay.json", drawingReplay(proj, frame, 24));
    const int status = test::replayStatus(tmp / "run", killAt);
    REQUIRE_MESSAGE(status == 137, "the replay ended before the kill: " << test::readText(tmp / "run" / "err.txt"));
    // The project is as last saved: never half-written, none of the unsaved strokes in it.
    const project::Project after = project::loadProject(proj);
    const std::size_t saved = strokesOf(after, frame);
    CHECK((saved - before) % kSaveEvery == 0);
    CHECK(saved <= before + 24);
    saves += (saved - before) / kSaveEvery;
    const std::filesystem::path copy = proj / ".recovery";  // docs/formats.md
    if (!std::filesystem::exists(project::manifestPath(copy))) continue;  // killed before the first autosave
    // The copy is a whole project: the strokes drawn up to its autosave, after the saved ones.
    const project::Project autosaved = project::loadProject(copy);
    const std::size_t n = strokesOf(autosaved, frame);
    CHECK(n > saved);
    CHECK(n <= before + 24);
    for (std::size_t i = 0; i < saved; ++i)
      CHECK(autosaved.exemplar(frame)->strokes[i].points == after.exemplar(frame)->strokes[i].points);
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
  MESSAGE(round << " kills, " << recovered << " with a recovery copy restored, " << saves
                 << " saves before them found whole");
  CHECK(recovered > 0);
}

}  // namespace plume
