// Every tool of the toolbox in one replay under Xvfb (issue 14): select-all and delete, three
// strokes, the comb, select + width + move, the stroke eraser, the mask eraser, the region brush
// with two named labels, the colour eraser, the eyedropper and a swatch — saved, then "start from
// the render" (asked first, cancelled, then confirmed) saved as a second project. The saved
// projects hold exactly what each tool should have done.
#include <doctest/doctest.h>

#include <cmath>

#include <fmt/format.h>

#include "app_test_support.h"
#include "project/project.h"
#include "support/test_support.h"

namespace plume {
namespace {

double chordAngle(const learn::StrokeAnnotation& s) {
  const glm::dvec2 d = s.points.back() - s.points.front();
  return std::atan2(d.y, d.x);
}

std::string toolReplay(const std::filesystem::path& proj, const std::filesystem::path& proj2, int frame, int w, int h) {
  // Positions as fractions of the exemplar.
  auto at = [&](double fx, double fy) { return fmt::format("[{}, {}]", fx * (w - 1), fy * (h - 1)); };
  return fmt::format(
      R"([{{"do": "open", "path": "{0}"}}, {{"do": "wait_idle", "timeout": 240}}, {{"do": "frame", "frame": {1}}},
  {{"do": "preview", "name": "off"}}, {{"do": "frames", "count": 3}},
  {{"do": "tool", "name": "select"}}, {{"do": "drag", "from": [1, 1], "to": [{2}, {3}], "steps": 5}},
  {{"do": "key", "key": "delete"}},
  {{"do": "tool", "name": "stroke"}}, {{"do": "brush", "size": 4, "hardness": 1, "opacity": 1}},
  {{"do": "drag", "from": {4}, "to": {5}, "steps": 10}},
  {{"do": "drag", "from": {6}, "to": {7}, "steps": 10}},
  {{"do": "drag", "from": {8}, "to": {9}, "steps": 10}},
  {{"do": "tool", "name": "comb"}}, {{"do": "brush", "size": 30, "opacity": 1}},
  {{"do": "drag", "from": {10}, "to": {11}, "steps": 12}}, {{"do": "drag", "from": {10}, "to": {11}, "steps": 12}},
  {{"do": "drag", "from": {10}, "to": {11}, "steps": 12}},
  {{"do": "tool", "name": "select"}}, {{"do": "click", "at": {12}}}, {{"do": "selection_width", "width": 9}},
  {{"do": "drag", "from": {12}, "to": {13}, "steps": 8}},
  {{"do": "tool", "name": "eraser"}}, {{"do": "erase", "name": "strokes"}}, {{"do": "brush", "size": 6}},
  {{"do": "drag", "from": {14}, "to": {15}, "steps": 8}},
  {{"do": "tool", "name": "mask"}}, {{"do": "tool", "name": "eraser"}}, {{"do": "brush", "size": 8, "hardness": 1, "opacity": 1}},
  {{"do": "drag", "from": {16}, "to": {17}, "steps": 8}},
  {{"do": "tool", "name": "region"}}, {{"do": "brush", "size": 10}}, {{"do": "frames", "count": 2}},
  {{"do": "drag", "from": {18}, "to": {19}, "steps": 8}},
  {{"do": "label", "action": "add", "name": "wisps"}}, {{"do": "drag", "from": {20}, "to": {21}, "steps": 8}},
  {{"do": "label", "action": "rename", "index": 0, "name": "core"}},
  {{"do": "tool", "name": "brush"}}, {{"do": "tool", "name": "eraser"}},
  {{"do": "drag", "from": {22}, "to": {23}, "steps": 8}},
  {{"do": "tool", "name": "eyedropper"}}, {{"do": "click", "at": {24}}}, {{"do": "swatch", "action": "add"}},
  {{"do": "frames", "count": 3}}, {{"do": "screenshot", "path": "tools.png"}},
  {{"do": "save"}}, {{"do": "wait_idle"}},
  {{"do": "from_render"}}, {{"do": "frames", "count": 3}}, {{"do": "screenshot", "path": "from_render_prompt.png"}},
  {{"do": "key", "key": "escape"}}, {{"do": "frames", "count": 2}},
  {{"do": "from_render", "confirmed": true}}, {{"do": "frames", "count": 2}},
  {{"do": "save_as", "path": "{25}"}}, {{"do": "wait_idle"}}, {{"do": "quit"}}])",
      proj.string(), frame, w - 2, h - 2, at(0.15, 0.30), at(0.45, 0.30),  // stroke A, horizontal
      at(0.55, 0.55), at(0.85, 0.55),                                      // stroke B
      at(0.15, 0.80), at(0.45, 0.80),                                      // stroke C
      at(0.30, 0.18), at(0.30, 0.42),                                      // the comb, down across A
      at(0.70, 0.55), at(0.70, 0.65),                                      // select B, move it down by 0.10
      at(0.30, 0.72), at(0.30, 0.88),                                      // the stroke eraser across C
      at(0.50, 0.62), at(0.50, 0.72),                                      // the mask eraser, inside the medium
      at(0.10, 0.50), at(0.20, 0.50),                                      // region "core"
      at(0.80, 0.20), at(0.90, 0.20),                                      // region "wisps"
      at(0.60, 0.10), at(0.60, 0.20),                                      // the colour eraser
      at(0.90, 0.90),                                                      // the eyedropper
      proj2.string());
}

TEST_CASE("every tool in a replay: each does what it should, start from the render asks and replaces") {
  test::skipWithoutXvfb();
  const test::TempDir tmp("plume-app-tools");
  const std::filesystem::path proj = tmp / "proj", proj2 = tmp / "proj2";
  test::makeProject(proj);
  const project::Project before = project::loadProject(proj);
  const learn::ExemplarAnnotation& e0 = before.exemplars.front();
  const int w = e0.width, h = e0.height;
  REQUIRE(!e0.mask.empty());
  REQUIRE(e0.strokes.size() > 3);
  test::writeFile(tmp / "replay.json", toolReplay(proj, proj2, e0.frame, w, h));
  test::runReplay(tmp.path());

  const project::Project p = project::loadProject(proj);
  const learn::ExemplarAnnotation& e = *p.exemplar(e0.frame);
  const double s = double(std::max(w, h) - 1);
  // Strokes: all deleted, three drawn, C erased; A combed towards vertical, B 9 px wide and moved.
  REQUIRE(e.strokes.size() == 2);
  const auto& a = e.strokes[0];
  const auto& b = e.strokes[1];
  CHECK(std::abs(chordAngle(a)) > 0.3);
  CHECK(b.width * s == doctest::Approx(9.0).epsilon(1e-3));
  CHECK(b.points.front().y * s == doctest::Approx(0.65 * (h - 1)).epsilon(0.02));
  CHECK(a.width * s == doctest::Approx(4.0).epsilon(1e-3));
  // The mask erased along its drag, kept elsewhere.
  const auto px = [&](double fx, double fy) {
    return glm::ivec2(int(std::lround(fx * (w - 1))), int(std::lround(fy * (h - 1))));
  };
  const glm::ivec2 m = px(0.50, 0.67), kept = px(0.70, 0.67);
  CHECK(e0.mask.at(m.x, m.y, 0) > 0.5f);
  CHECK(e.mask.at(m.x, m.y, 0) == 0.0f);
  CHECK(e.mask.at(kept.x, kept.y, 0) == e0.mask.at(kept.x, kept.y, 0));
  // Two named labels, painted with their exact colours.
  REQUIRE(p.labels.size() == 2);
  CHECK(p.labels[0].name == "core");
  CHECK(p.labels[1].name == "wisps");
  REQUIRE(!e.regions.empty());
  const auto labelAt = [&](glm::ivec2 q) {
    return project::labelColor({e.regions.at(q.x, q.y, 0), e.regions.at(q.x, q.y, 1), e.regions.at(q.x, q.y, 2)});
  };
  CHECK(labelAt(px(0.15, 0.50)) == project::labelColor(p.labels[0].color));
  CHECK(labelAt(px(0.85, 0.20)) == project::labelColor(p.labels[1].color));
  CHECK(e.regions.at(px(0.5, 0.9).x, px(0.5, 0.9).y, 3) == 0.0f);  // unlabelled elsewhere
  // The colour eraser cleared alpha along its drag; the eyedropper's colour became a swatch.
  const glm::ivec2 c = px(0.60, 0.15), d = px(0.90, 0.90);
  CHECK(e.color.at(c.x, c.y, 3) == 0.0f);
  REQUIRE(p.swatches.size() == 1);
  CHECK(project::labelColor(p.swatches[0]) ==
        project::labelColor({e.color.at(d.x, d.y, 0), e.color.at(d.x, d.y, 1), e.color.at(d.x, d.y, 2)}));

  // Start from the render, confirmed: colour, mask and strokes as the CLI made them; the labels stay.
  const project::Project q = project::loadProject(proj2);
  const learn::ExemplarAnnotation& f = *q.exemplar(e0.frame);
  CHECK(f.strokes.size() == e0.strokes.size());
  CHECK(f.mask.pixels == e0.mask.pixels);
  double worst = 0.0;
  for (std::size_t i = 0; i < f.color.pixels.size(); ++i)
    worst = std::max(worst, double(std::abs(f.color.pixels[i] - e0.color.pixels[i])));
  CHECK(worst <= 0.5 / 255.0 + 1e-6);
  CHECK(q.labels.size() == 2);
  CHECK(f.regions.pixels == e.regions.pixels);
}

}  // namespace
}  // namespace plume
