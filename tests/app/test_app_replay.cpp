// The app end to end under Xvfb: a project made by plume-cli in a temporary folder is opened by
// `plume --replay`, which paints a colour dab and three strokes on the exemplar, undoes one
// stroke, saves and quits. The saved project then carries the dab's colour where it was dragged
// and nothing else changed, two new strokes that follow the drags within 0.5 px, and
// `plume-cli train` trains on it. Skipped (77) when xvfb-run is missing, except under CI=true.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>

#include <sys/wait.h>

#include <fmt/format.h>
#include <glm/geometric.hpp>

#include "project/project.h"
#include "util/image.h"
#include "util/json_reader.h"
#include "support/test_support.h"
#include "app_test_support.h"

namespace plume {
namespace {

using test::makeProject;
using test::readText;
using test::replayStatus;
using test::runReplay;
using test::skipWithoutXvfb;

/// Distance from p to the segment ab.
double segmentDistance(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
  const glm::dvec2 d = b - a;
  const double t = std::clamp(glm::dot(p - a, d) / glm::dot(d, d), 0.0, 1.0);
  return glm::length(p - (a + t * d));
}

struct Drag {
  glm::dvec2 from, to;
};

std::string replayText(const std::filesystem::path& project, int frame, glm::dvec2 dab, const std::vector<Drag>& drags) {
  std::string steps = fmt::format(
      R"([{{"do": "open", "path": "{}"}}, {{"do": "wait_idle", "timeout": 240}}, {{"do": "frame", "frame": {}}},
  {{"do": "frames", "count": 3}}, {{"do": "tool", "name": "brush"}},
  {{"do": "brush", "size": 9, "hardness": 1, "opacity": 1, "color": [1, 0, 1]}},
  {{"do": "click", "at": [{}, {}]}}, {{"do": "tool", "name": "stroke"}})",
      project.string(), frame, dab.x, dab.y);
  for (const Drag& d : drags)
    steps += fmt::format(R"(, {{"do": "drag", "from": [{}, {}], "to": [{}, {}], "steps": 15}})", d.from.x, d.from.y,
                         d.to.x, d.to.y);
  steps += R"(, {"do": "key", "key": "ctrl+z"}, {"do": "save"}, {"do": "wait_idle"}, {"do": "quit"}])";
  return steps;
}

TEST_CASE("a replay paints, draws strokes, undoes, saves; the saved project trains") {
  skipWithoutXvfb();
  const test::TempDir tmp("plume-app-replay");
  const std::filesystem::path proj = tmp / "proj";
  const std::string quoted = fmt::format("'{}'", proj.string());
  makeProject(proj);
  const project::Project before = project::loadProject(proj);
  REQUIRE(!before.exemplars.empty());
  const learn::ExemplarAnnotation& e0 = before.exemplars.front();
  const double s = double(std::max(e0.width, e0.height) - 1);

  const glm::dvec2 dab(30.0, 28.0);
  const std::vector<Drag> drags = {{{20.0, 90.0}, {100.0, 70.0}}, {{15.0, 110.0}, {110.0, 112.5}},
                                   {{100.0, 20.0}, {60.0, 40.0}}};
  test::writeFile(tmp / "replay.json", replayText(proj, e0.frame, dab, drags));
  runReplay(tmp.path());

  const project::Project after = project::loadProject(proj);
  const learn::ExemplarAnnotation* e = after.exemplar(e0.frame);
  REQUIRE(e);
  // The dab: the brush colour under the click, the layer unchanged away from it.
  REQUIRE(e->color.width == e0.width);
  for (int k = 0; k < 3; ++k)
    CHECK(e->color.at(int(dab.x), int(dab.y), k) == doctest::Approx(k == 1 ? 0.0f : 1.0f).epsilon(0.004));
  int changedFar = 0, far = 0;
  for (int y = 0; y < e0.height; ++y)
    for (int x = 0; x < e0.width; ++x) {
      if (glm::length(glm::dvec2(x, y) - dab) < 4.5 + 2.0) continue;
      ++far;
      for (int k = 0; k < e0.color.channels; ++k)
        if (std::abs(e->color.at(x, y, k) - e0.color.at(x, y, std::min(k, e0.color.channels - 1))) > 0.5f / 255.0f)
          ++changedFar;
    }
  CHECK(far > 10000);
  CHECK(changedFar == 0);
  // Two strokes more (the third was undone), following their drags.
  REQUIRE(e->strokes.size() == e0.strokes.size() + 2);
  for (int i = 0; i < 2; ++i) {
    const auto& st = e->strokes[e0.strokes.size() + std::size_t(i)];
    REQUIRE(st.points.size() >= 2);
    CHECK(glm::length(st.points.front() * s - drags[i].from) <= 0.5);
    CHECK(glm::length(st.points.back() * s - drags[i].to) <= 0.5);
    for (const glm::dvec2& p : st.points) CHECK(segmentDistance(p * s, drags[i].from, drags[i].to) <= 0.5);
    CHECK(st.width * s == doctest::Approx(9.0).epsilon(1e-6));
  }
  const auto trained = test::runCli("train " + quoted + " -q");
  CHECK_MESSAGE(trained.exitCode == 0, trained.err);
  CHECK(std::filesystem::exists(proj / "style.json"));
}

TEST_CASE("a project the app opened and saved unchanged trains to the same style as the CLI's") {
  skipWithoutXvfb();
  const test::TempDir tmp("plume-app-same-style");
  makeProject(tmp / "cli");
  std::filesystem::copy(tmp / "cli", tmp / "app", std::filesystem::copy_options::recursive);
  test::writeFile(tmp / "replay.json", fmt::format(R"([{{"do": "open", "path": "{}"}}, {{"do": "wait_idle"}},
    {{"do": "save"}}, {{"do": "wait_idle"}}, {{"do": "quit"}}])",
                                                   (tmp / "app").string()));
  runReplay(tmp.path());
  for (const char* p : {"cli", "app"}) {
    const auto r = test::runCli(fmt::format("train '{}' -q", (tmp / p).string()));
    REQUIRE_MESSAGE(r.exitCode == 0, r.err);
  }
  CHECK(readText(tmp / "cli" / "style.json") == readText(tmp / "app" / "style.json"));
}

TEST_CASE("the live loop: strokes retrain and repaint the preview, another frame previews, A | B, pencil, export = render") {
  skipWithoutXvfb();
  const test::TempDir tmp("plume-app-loop");
  const std::filesystem::path proj = tmp / "proj";
  makeProject(proj);
  const project::Project before = project::loadProject(proj);
  const int frame = before.exemplars.front().frame;
  test::writeFile(tmp / "replay.json",
                  fmt::format(R"([{{"do": "open", "path": "{0}"}}, {{"do": "frame", "frame": {1}}},
    {{"do": "wait_idle", "timeout": 240}}, {{"do": "tool", "name": "stroke"}}, {{"do": "brush", "size": 6}},
    {{"do": "drag", "from": [20, 40], "to": [60, 30]}}, {{"do": "drag", "from": [30, 100], "to": [90, 80]}},
    {{"do": "drag", "from": [50, 20], "to": [70, 60]}}, {{"do": "wait_idle", "timeout": 120}},
    {{"do": "frame", "frame": 3}}, {{"do": "wait_idle", "timeout": 240}},
    {{"do": "snapshot", "action": "keep"}}, {{"do": "wait_idle", "timeout": 120}},
    {{"do": "set", "key": "paint.style", "value": "pencil"}}, {{"do": "wait_idle", "timeout": 120}},
    {{"do": "export", "path": "{2}", "first": 1, "last": 6, "canvas": 128, "exr": false, "gif": false}},
    {{"do": "wait_idle", "timeout": 240}}, {{"do": "preview", "name": "painted"}},
    {{"do": "wait_sequence", "count": 6, "timeout": 400}}, {{"do": "scrub", "first": 1, "last": 6}},
    {{"do": "quit"}}])",
                              proj.string(), frame, (tmp / "app_out").string()));
  runReplay(tmp.path());
  const json::Json report = json::Json::parse(readText(tmp / "report.json"));
  // The exemplar was previewed before the strokes and again after them, with other pixels; frame 3
  // (no exemplar) was previewed too.
  std::vector<std::string> exemplarPreviews;
  bool frame3 = false;
  for (const json::Json& p : report["app"]["previews"]) {
    if (p["frame"] == frame) exemplarPreviews.push_back(p["checksum"].get<std::string>());
    if (p["frame"] == 3) frame3 = true;
  }
  REQUIRE(exemplarPreviews.size() >= 2);
  CHECK(exemplarPreviews.front() != exemplarPreviews.back());
  CHECK(frame3);
  CHECK(report["app"]["retrain_seconds"].size() >= 2);
  // A | B: the oil style kept as A painted frame 3 as its preview did before pencil; pencil (B)
  // painted it otherwise.
  std::vector<std::string> frame3Previews;
  for (const json::Json& p : report["app"]["previews"])
    if (p["frame"] == 3) frame3Previews.push_back(p["checksum"].get<std::string>());
  REQUIRE(frame3Previews.size() >= 2);
  REQUIRE(report["app"]["snapshot_previews"].size() >= 1);
  CHECK(report["app"]["snapshot_previews"][0]["frame"] == 3);
  CHECK(report["app"]["snapshot_previews"][0]["checksum"] == frame3Previews.front());
  CHECK(frame3Previews.back() != frame3Previews.front());
  // The painted timeline filled the shot, and scrubbing it showed every frame.
  CHECK(report["app"]["sequence_frames_per_second"].get<double>() > 0.0);
  CHECK(report["ui_thread_during_scrub"]["frames"].get<int>() >= 6);
  // The saved project asks for pencil; plume-cli render of it gives the app's exported frames.
  const project::Project after = project::loadProject(proj);
  CHECK(after.style["paint"]["style"] == "pencil");
  CHECK(after.exemplar(frame)->strokes.size() == before.exemplars.front().strokes.size() + 3);
  const auto r = test::runCli(fmt::format("render '{}' --frames 1:6 --out '{}' --canvas 128 --no-exr --no-gif -q",
                                          proj.string(), (tmp / "cli_out").string()));
  REQUIRE_MESSAGE(r.exitCode == 0, r.err);
  for (int f = 1; f <= 6; ++f) {
    const std::string name = fmt::format("frames/frame_{:04d}.png", f);
    REQUIRE(std::filesystem::exists(tmp / "app_out" / name));
    CHECK_MESSAGE(readText(tmp / "app_out" / name) == readText(tmp / "cli_out" / name), name);
  }
}

TEST_CASE("an export that fails shows its error, keeps the work, and the app goes on") {
  skipWithoutXvfb();
  const test::TempDir tmp("plume-app-export-fails");
  const std::filesystem::path proj = tmp / "proj";
  makeProject(proj);
  const project::Project before = project::loadProject(proj);
  // A folder that cannot be made: the render fails at once.
  test::writeFile(tmp / "replay.json",
                  fmt::format(R"([{{"do": "open", "path": "{}"}}, {{"do": "wait_idle", "timeout": 240}},
    {{"do": "tool", "name": "stroke"}}, {{"do": "drag", "from": [20, 40], "to": [60, 30]}}, {{"do": "wait_idle"}},
    {{"do": "export", "path": "/proc/plume-cannot-write-here", "first": 1, "last": 2, "canvas": 64}},
    {{"do": "wait_idle", "timeout": 240}}, {{"do": "frames", "count": 3}}, {{"do": "key", "key": "escape"}},
    {{"do": "tool", "name": "stroke"}}, {{"do": "drag", "from": [30, 100], "to": [90, 80]}}, {{"do": "save"}}, {{"do": "wait_idle"}}, {{"do": "quit"}}])",
                              proj.string()));
  // The replay ends with 3: the app showed an error (the export's) and went on.
  CHECK(replayStatus(tmp.path()) == 3);
  const std::string err = readText(tmp / "err.txt");
  CHECK(err.find("export failed") != std::string::npos);
  // Both strokes are in the saved project: the one before the export (saved by it) and the one
  // drawn after the failure.
  const project::Project after = project::loadProject(proj);
  CHECK(after.exemplars.front().strokes.size() == before.exemplars.front().strokes.size() + 2);
  CHECK(std::filesystem::exists(proj / "style.json"));
  CHECK_FALSE(std::filesystem::exists("/proc/plume-cannot-write-here"));
}

}  // namespace
}  // namespace plume

namespace plume {
namespace {

TEST_CASE("a layer painted elsewhere imports (undoable), exports as PNG, and the project trains with it") {
  skipWithoutXvfb();
  const test::TempDir tmp("plume-app-layers");
  const std::filesystem::path proj = tmp / "proj";
  makeProject(proj);
  const project::Project before = project::loadProject(proj);
  const learn::ExemplarAnnotation& e = before.exemplars.front();
  // "Painted in Krita": an opaque orange left half over the medium, the right half left empty.
  Image painted(e.width, e.height, 4, 0.0f);
  for (int y = 0; y < e.height; ++y)
    for (int x = 0; x < e.width / 2; ++x) {
      const float rgba[4] = {0.9f, 0.5f, 0.2f, 1.0f};
      for (int c = 0; c < 4; ++c) painted.at(x, y, c) = rgba[c];
    }
  writeImage(tmp / "krita.png", painted);
  test::writeFile(tmp / "replay.json",
                  fmt::format(R"([{{"do": "open", "path": "{0}"}}, {{"do": "wait_idle", "timeout": 240}},
    {{"do": "frame", "frame": {1}}}, {{"do": "import_layer", "path": "{2}", "layer": "colour"}}, {{"do": "frames", "count": 3}},
    {{"do": "export_layer", "path": "{3}", "layer": "colour"}}, {{"do": "export_layer", "path": "{4}", "layer": "mask"}},
    {{"do": "save"}}, {{"do": "wait_idle"}}, {{"do": "quit"}}])",
                              proj.string(), e.frame, (tmp / "krita.png").string(), (tmp / "colour_out.png").string(),
                              (tmp / "mask_out.png").string()));
  runReplay(tmp.path());
  const project::Project after = project::loadProject(proj);
  const Image& colour = after.exemplar(e.frame)->color;
  REQUIRE(colour.width == e.width);
  double worst = 0.0;
  for (std::size_t i = 0; i < colour.pixels.size(); ++i)
    worst = std::max(worst, double(std::abs(colour.pixels[i] - painted.pixels[i])));
  CHECK(worst <= 0.5 / 255.0 + 1e-6);  // 8-bit quantisation
  // The exported layers are what the project holds.
  const Image out = readImage(tmp / "colour_out.png");
  REQUIRE(out.pixels.size() == colour.pixels.size());
  for (std::size_t i = 0; i < out.pixels.size(); i += 97) CHECK(out.pixels[i] == doctest::Approx(colour.pixels[i]).epsilon(1e-6));
  CHECK(readImage(tmp / "mask_out.png").width == e.width);
  const auto trained = test::runCli(fmt::format("train '{}' -q", proj.string()));
  CHECK_MESSAGE(trained.exitCode == 0, trained.err);

  // "Painted again in Krita": the exported file changes on disk; the app reloads it into the layer.
  Image repainted = painted;
  for (int y = 0; y < e.height; ++y)
    for (int x = e.width / 2; x < e.width; ++x) {
      const float rgba[4] = {0.1f, 0.3f, 0.8f, 1.0f};
      for (int c = 0; c < 4; ++c) repainted.at(x, y, c) = rgba[c];
    }
  writeImage(tmp / "krita2.png", repainted);
  std::filesystem::remove(tmp / "colour_out.png");
  test::writeFile(tmp / "replay.json",
                  fmt::format(R"([{{"do": "open", "path": "{0}"}}, {{"do": "wait_idle", "timeout": 240}},
    {{"do": "frame", "frame": {1}}}, {{"do": "export_layer", "path": "{2}", "layer": "colour"}}, {{"do": "frames", "count": 3}},
    {{"do": "copy_file", "source": "{3}", "path": "{2}"}}, {{"do": "idle", "seconds": 5}},
    {{"do": "save"}}, {{"do": "wait_idle"}}, {{"do": "quit"}}])",
                              proj.string(), e.frame, (tmp / "colour_out.png").string(), (tmp / "krita2.png").string()));
  runReplay(tmp.path());
  const Image reloaded = project::loadProject(proj).exemplar(e.frame)->color;
  REQUIRE(reloaded.pixels.size() == repainted.pixels.size());
  double off = 0.0;
  for (std::size_t i = 0; i < reloaded.pixels.size(); ++i)
    off = std::max(off, double(std::abs(reloaded.pixels[i] - repainted.pixels[i])));
  CHECK(off <= 0.5 / 255.0 + 1e-6);
  const Image colourNow = reloaded;

  // A picture of another size is refused, naming it; nothing changes; an existing file is never overwritten.
  writeImage(tmp / "small.png", Image(e.width / 2, e.height / 2, 4, 1.0f));
  test::writeFile(tmp / "replay.json",
                  fmt::format(R"([{{"do": "open", "path": "{0}"}}, {{"do": "wait_idle", "timeout": 240}},
    {{"do": "frame", "frame": {1}}}, {{"do": "import_layer", "path": "{2}"}}, {{"do": "frames", "count": 3}},
    {{"do": "key", "key": "escape"}}, {{"do": "export_layer", "path": "{3}", "layer": "mask"}}, {{"do": "frames", "count": 3}}, {{"do": "quit"}}])",
                              proj.string(), e.frame, (tmp / "small.png").string(), (tmp / "krita.png").string()));
  CHECK(replayStatus(tmp.path()) == 3);
  const std::string err = readText(tmp / "err.txt");
  CHECK(err.find("small.png") != std::string::npos);
  CHECK(project::loadProject(proj).exemplar(e.frame)->color.pixels == colourNow.pixels);
  const Image untouched = readImage(tmp / "krita.png");  // the mask was not written over it
  CHECK(untouched.channels == 4);
  CHECK(untouched.at(0, 0, 0) == doctest::Approx(230.0 / 255.0));
}

}  // namespace
}  // namespace plume
