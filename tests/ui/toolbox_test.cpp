// The artist's toolbox beyond the colour brush and strokes (issue 14), without a window: the mask
// and region brushes, the eraser of every layer, the comb, select / move / delete and the
// selection's width, region labels and swatches — each one undo step that reverts exactly — and
// the project keeping labels and swatches, with label ids the same in every exemplar.
#include <doctest/doctest.h>

#include <cmath>

#include "project/project.h"
#include "project/train.h"
#include "support/test_support.h"
#include "ui/commands.h"
#include "ui/document.h"
#include "ui/editing_support.h"
#include "ui/layer_watch.h"
#include "ui/palette.h"
#include "ui/tools.h"

namespace plume {
namespace {

using ui::Document;
using ui::LayerKind;

constexpr double kScale = 95.0;  // annotationScale of the 96×64 exemplars

/// Drags `tool` from a to b in `steps` moves.
void dragTool(ui::Tool& tool, ui::ToolContext& ctx, glm::vec2 a, glm::vec2 b, int steps = 10, bool shift = false) {
  tool.press(ctx, {.pos = a, .shift = shift});
  for (int i = 1; i <= steps; ++i) tool.drag(ctx, {.pos = a + (b - a) * (float(i) / float(steps)), .shift = shift});
  tool.release(ctx, {.pos = b, .shift = shift});
}

/// Undo then redo must give back exactly the project after the edit, and undo the one before.
void checkUndoRedo(Document& doc, const project::Project& before) {
  const project::Project after = doc.project();
  REQUIRE(doc.undo());
  CHECK(test::sameProject(doc.project(), before));
  REQUIRE(doc.redo());
  CHECK(test::sameProject(doc.project(), after));
}

double chordAngle(const learn::StrokeAnnotation& s) {
  const glm::dvec2 d = s.points.back() - s.points.front();
  return std::atan2(d.y, d.x);
}

TEST_CASE("the mask brush paints medium in; erasing a mask that is not there starts from all medium") {
  Document doc("/tmp/none", test::handMadeProject());
  ui::BrushSettings brush{.size = 10.0f, .hardness = 1.0f, .opacity = 1.0f};
  ui::ToolBox tools;
  ui::ToolContext ctx{.document = doc, .frame = 30, .brush = brush};
  const project::Project before = doc.project();
  dragTool(tools.mask, ctx, {20, 20}, {40, 20});
  const Image& m = doc.project().exemplar(30)->mask;
  REQUIRE(m.channels == 1);
  CHECK(m.at(30, 20, 0) == 1.0f);
  CHECK(m.at(30, 50, 0) == 0.0f);  // only what is painted counts as medium
  checkUndoRedo(doc, before);
  doc.undo();
  CHECK(doc.project().exemplar(30)->mask.empty());

  tools.choose(ui::ToolKind::Mask);
  CHECK(tools.eraseTarget == ui::EraseTarget::Mask);
  dragTool(tools.tool(ui::ToolKind::Eraser), ctx, {20, 20}, {40, 20});
  const Image& e = doc.project().exemplar(30)->mask;
  CHECK(e.at(30, 20, 0) == 0.0f);
  CHECK(e.at(30, 50, 0) == 1.0f);  // everything not erased stays medium
  CHECK(doc.history().undoSteps() == 1);
  checkUndoRedo(doc, before);
  doc.undo();
  CHECK(doc.project().exemplar(30)->mask.empty());  // undo leaves no layer behind
}

TEST_CASE("the region brush paints the label's exact colour with a hard edge; Alt picks the label") {
  {  // without a label there is nothing to paint with
    Document none("/tmp/none", test::handMadeProject());
    ui::BrushSettings brush{.size = 12.0f};
    ui::ToolBox tools;
    ui::ToolContext ctx{.document = none, .frame = 10, .brush = brush};
    dragTool(tools.region, ctx, {30, 30}, {60, 30});
    CHECK(none.project().exemplar(10)->regions.empty());
    CHECK(none.history().undoSteps() == 0);
  }
  project::Project p = test::handMadeProject();
  p.labels = {{"core", {1.0f, 0.0f, 0.0f}}, {"wisps", {0.0f, 0.0f, 1.0f}}};
  Document doc("/tmp/none", p);
  ui::BrushSettings brush{.size = 12.0f, .hardness = 0.0f, .opacity = 0.6f, .labelColor = {0.0f, 0.0f, 1.0f}};
  ui::ToolBox tools;
  int label = 0;
  ui::ToolContext ctx{.document = doc, .frame = 10, .brush = brush, .currentLabel = &label};
  dragTool(tools.region, ctx, {30, 30}, {60, 30});
  const Image& g = doc.project().exemplar(10)->regions;
  REQUIRE(g.channels == 4);
  int labelled = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 96; ++x) {
      const float* px = &g.pixels[(std::size_t(y) * 96 + x) * 4];
      const bool blue = px[0] == 0.0f && px[1] == 0.0f && px[2] == 1.0f && px[3] == 1.0f;
      const bool none = px[0] == 0.0f && px[1] == 0.0f && px[2] == 0.0f && px[3] == 0.0f;
      CHECK((blue || none));  // no blended colour: it would be a label of its own
      labelled += blue;
    }
  CHECK(labelled > 300);
  CHECK(*ui::labelAt(doc.project(), 10, {45, 30}) == 1);
  CHECK_FALSE(ui::labelAt(doc.project(), 10, {45, 60}).has_value());
  tools.region.press(ctx, {.pos = {45, 30}, .alt = true});
  tools.region.release(ctx, {.pos = {45, 30}, .alt = true});
  CHECK(label == 1);
  CHECK(doc.history().undoSteps() == 1);  // the pick is no edit

  tools.choose(ui::ToolKind::Region);
  dragTool(tools.tool(ui::ToolKind::Eraser), ctx, {45, 20}, {45, 40}, 4);
  CHECK_FALSE(ui::labelAt(doc.project(), 10, {45, 30}).has_value());
  CHECK(doc.history().undoSteps() == 2);
}

TEST_CASE("the eraser erases the layer of the tool chosen last, or the strokes it passes over") {
  Document doc("/tmp/none", test::handMadeProject());
  ui::BrushSettings brush{.size = 6.0f, .hardness = 1.0f, .opacity = 1.0f};
  ui::ToolBox tools;
  ui::ToolContext ctx{.document = doc, .frame = 10, .brush = brush};
  tools.choose(ui::ToolKind::Brush);
  CHECK(&tools.tool(ui::ToolKind::Eraser) == &tools.eraseColor);
  tools.choose(ui::ToolKind::Comb);
  CHECK(&tools.tool(ui::ToolKind::Eraser) == &tools.eraseStrokes);
  const project::Project before = doc.project();
  // Stroke 0 runs from (9.5, 9.5) to (28.5, 19); a drag across it deletes it and only it.
  dragTool(tools.tool(ui::ToolKind::Eraser), ctx, {19, 2}, {19, 25});
  const auto& strokes = doc.project().exemplar(10)->strokes;
  REQUIRE(strokes.size() == 1);
  CHECK(strokes[0].points.size() == 3);
  CHECK(doc.history().undoSteps() == 1);
  CHECK(doc.history().undoTop()->label() == "erase 1 stroke");
  checkUndoRedo(doc, before);
  // A drag that touches nothing records nothing.
  dragTool(tools.tool(ui::ToolKind::Eraser), ctx, {90, 60}, {94, 60});
  CHECK(doc.history().undoSteps() == 1);
  CHECK_FALSE(doc.liveEdit());
}

TEST_CASE("the comb turns the strokes under the drag towards its direction, falling off to nothing at the radius") {
  project::Project p = test::handMadeProject();
  // Three horizontal strokes on frame 30: two under the comb's path, one far from it.
  p.exemplars[1].strokes = {{.points = {{40 / kScale, 20 / kScale}, {50 / kScale, 20 / kScale}}, .width = 0.02},
                            {.points = {{40 / kScale, 30 / kScale}, {50 / kScale, 30 / kScale}}, .width = 0.02},
                            {.points = {{80 / kScale, 55 / kScale}, {90 / kScale, 55 / kScale}}, .width = 0.02}};
  Document doc("/tmp/none", p);
  ui::BrushSettings brush{.size = 30.0f, .opacity = 1.0f};
  ui::ToolBox tools;
  ui::ToolContext ctx{.document = doc, .frame = 30, .brush = brush};
  // Down the middle of the two strokes, repeatedly: they turn towards +y (pi/2, y down).
  for (int pass = 0; pass < 6; ++pass) dragTool(tools.comb, ctx, {45, 5}, {45, 45}, 20);
  const auto& s = doc.project().exemplar(30)->strokes;
  CHECK(chordAngle(s[0]) == doctest::Approx(M_PI / 2).epsilon(0.05));
  CHECK(chordAngle(s[1]) == doctest::Approx(M_PI / 2).epsilon(0.05));
  CHECK(s[2].points == p.exemplars[1].strokes[2].points);  // out of reach: untouched
  // Rigid rotation about the centre: length and centre are kept.
  CHECK(glm::length(s[0].points.back() - s[0].points.front()) * kScale == doctest::Approx(10.0));
  CHECK(0.5 * (s[0].points.front().x + s[0].points.back().x) * kScale == doctest::Approx(45.0));
  CHECK(doc.history().undoSteps() == 6);  // one step per drag
  CHECK(doc.history().undoTop()->label() == "comb strokes");
  for (int i = 0; i < 6; ++i) doc.undo();
  CHECK(test::sameProject(doc.project(), p));

  // One short drag turns a stroke only part of the way, by less at the edge of the reach.
  const auto near = ui::combStrokes(p.exemplars[1].strokes, kScale, {45, 20}, {45, 30}, 15.0f, 1.0f);
  const auto edge = ui::combStrokes(p.exemplars[1].strokes, kScale, {58, 20}, {58, 30}, 15.0f, 1.0f);
  CHECK(chordAngle(near[1]) > 0.1);
  CHECK(chordAngle(near[1]) < M_PI / 2 - 0.1);
  CHECK(std::abs(chordAngle(edge[1])) < std::abs(chordAngle(near[1])));
  CHECK(ui::combStrokes(p.exemplars[1].strokes, kScale, {45, 20}, {45, 30}, 15.0f, 0.0f)[1].points ==
        p.exemplars[1].strokes[1].points);  // strength 0
}

TEST_CASE("select: click, Shift toggles, a box selects, a drag moves the selection; width and delete act on it") {
  Document doc("/tmp/none", test::handMadeProject());
  ui::BrushSettings brush{.size = 4.0f};
  ui::ToolBox tools;
  std::vector<int> sel;
  ui::ToolContext ctx{.document = doc, .frame = 10, .brush = brush, .selection = &sel};
  const project::Project before = doc.project();
  const auto click = [&](glm::vec2 q, bool shift = false) { dragTool(tools.select, ctx, q, q, 1, shift); };
  click({19, 14.25f});  // on stroke 0
  CHECK(sel == std::vector<int>{0});
  click({57, 33.25f}, true);  // Shift adds stroke 1
  CHECK(sel == std::vector<int>{0, 1});
  click({19, 14.25f}, true);  // Shift removes stroke 0
  CHECK(sel == std::vector<int>{1});
  click({90, 5});  // empty canvas clears
  CHECK(sel.empty());
  dragTool(tools.select, ctx, {0, 0}, {30, 25});  // a box around stroke 0 only
  CHECK(sel == std::vector<int>{0});
  dragTool(tools.select, ctx, {50, 25}, {95, 60}, 10, true);  // Shift: add stroke 1's box
  CHECK(sel == std::vector<int>{0, 1});
  CHECK(doc.history().undoSteps() == 0);  // selecting is no edit

  // Drag stroke 0 (selected) by (10, 5): both selected strokes move.
  dragTool(tools.select, ctx, {19, 14.25f}, {29, 19.25f});
  const auto& strokes = doc.project().exemplar(10)->strokes;
  CHECK(strokes[0].points[0].x * kScale == doctest::Approx(0.1 * kScale + 10.0));
  CHECK(strokes[1].points[2].y * kScale == doctest::Approx(0.4 * kScale + 5.0));
  CHECK(doc.history().undoTop()->label() == "move 2 strokes");
  checkUndoRedo(doc, before);

  const project::Project moved = doc.project();
  CHECK(ui::selectionWidth(*doc.project().exemplar(10), sel) == doctest::Approx(0.035 * kScale));
  CHECK(ui::setSelectionWidth(doc, 10, sel, 7.0f));
  CHECK(strokes[0].width * kScale == doctest::Approx(7.0));
  CHECK(strokes[1].width * kScale == doctest::Approx(7.0));
  CHECK_FALSE(ui::setSelectionWidth(doc, 10, sel, 7.0f));  // no change, no step
  checkUndoRedo(doc, moved);

  const project::Project widened = doc.project();
  CHECK(ui::deleteStrokes(doc, 10, &sel));
  CHECK(strokes.empty());
  CHECK(sel.empty());
  CHECK(doc.history().undoTop()->label() == "delete 2 strokes");
  checkUndoRedo(doc, widened);
}

TEST_CASE("region labels and swatches: every edit one step that reverts exactly; a colour change repaints") {
  project::Project p = test::handMadeProject();
  p.labels = {{"core", {1.0f, 0.0f, 0.0f}}};
  p.exemplars[0].regions = Image(96, 64, 4, 0.0f);
  for (int x = 0; x < 10; ++x) {
    float* px = &p.exemplars[0].regions.at(x, 5, 0);
    px[0] = 1.0f, px[3] = 1.0f;
  }
  SUBCASE("add, rename") {
    auto add = ui::addLabel(p, {"wisps", ui::nextLabelColor(p)});
    REQUIRE(add);
    test::checkApplyRevert(p, *add);
    CHECK_FALSE(ui::addLabel(p, {"again", {1.0f, 0.0f, 0.0f}}));  // the colour is core's
    auto rename = ui::renameLabel(p, 0, "dense core");
    REQUIRE(rename);
    test::checkApplyRevert(p, *rename);
    CHECK_FALSE(ui::renameLabel(p, 0, "core"));
  }
  SUBCASE("recolour repaints the label's pixels in the region layers") {
    auto c = ui::recolorLabel(p, 0, {0.0f, 1.0f, 0.0f});
    REQUIRE(c);
    test::checkApplyRevert(p, *c);
    project::Project q = p;
    c->apply(q);
    CHECK(q.exemplars[0].regions.at(3, 5, 1) == 1.0f);
    CHECK(q.exemplars[0].regions.at(3, 5, 0) == 0.0f);
    CHECK(q.labels[0].color == glm::vec3(0.0f, 1.0f, 0.0f));
  }
  SUBCASE("remove clears the label's pixels") {
    auto r = ui::removeLabel(p, 0);
    REQUIRE(r);
    test::checkApplyRevert(p, *r);
    project::Project q = p;
    r->apply(q);
    CHECK(q.labels.empty());
    CHECK(q.exemplars[0].regions.at(3, 5, 3) == 0.0f);
  }
  SUBCASE("swatches") {
    auto a = ui::addSwatch(p, {0.2f, 0.4f, 0.6f});
    REQUIRE(a);
    test::checkApplyRevert(p, *a);
    project::Project q = p;
    a->apply(q);
    CHECK_FALSE(ui::addSwatch(q, {0.2f, 0.4f, 0.6f}));  // already there
    auto r = ui::removeSwatch(q, 0);
    REQUIRE(r);
    test::checkApplyRevert(q, *r);
  }
  SUBCASE("new label colours are distinct") {
    project::Project q = p;
    for (int i = 0; i < 24; ++i) {
      auto a = ui::addLabel(q, {fmt::format("l{}", i), ui::nextLabelColor(q)});
      REQUIRE(a);
      a->apply(q);
    }
    CHECK(q.labels.size() == 25);
  }
}

TEST_CASE("labels and swatches are saved with the project; label ids are the same in every exemplar") {
  const test::TempDir tmp("toolbox_project");
  project::Project p = test::handMadeProject();
  p.labels = {{"core", {1.0f, 0.0f, 0.0f}}, {"wisps", {0.0f, 0.0f, 1.0f}}};
  p.swatches = {{0.2f, 0.4f, 0.6f}};
  // Frame 10 paints only "wisps", frame 30 "core" then an unnamed green, imported from elsewhere.
  for (auto* e : {&p.exemplars[0], &p.exemplars[1]}) e->regions = Image(96, 64, 4, 0.0f);
  auto paint = [](Image& g, int x, glm::vec3 c) {
    for (int k = 0; k < 3; ++k) g.at(x, 0, k) = c[k];
    g.at(x, 0, 3) = 1.0f;
  };
  paint(p.exemplars[0].regions, 0, {0.0f, 0.0f, 1.0f});
  paint(p.exemplars[1].regions, 0, {1.0f, 0.0f, 0.0f});
  paint(p.exemplars[1].regions, 1, {0.0f, 1.0f, 0.0f});
  project::saveProject(tmp.path(), p);
  const project::Project q = project::loadProject(tmp.path());
  CHECK(q.labels == p.labels);
  CHECK(q.swatches == p.swatches);
  const auto ids = project::regionLabelIds(q);
  const auto a = project::regionLabels(q.exemplars[0].regions, ids);
  const auto b = project::regionLabels(q.exemplars[1].regions, ids);
  CHECK(a[0] == 2);  // wisps, whichever exemplar
  CHECK(b[0] == 1);  // core
  CHECK(b[1] == 3);  // the unnamed colour after the named ones
  CHECK(a[5] == 0);  // unlabelled
  // Two labels of one colour cannot be told apart in a layer: refused when read.
  json::Json m = json::parseFile(project::manifestPath(tmp.path()), json::kProjectFile);
  m["labels"][1]["color"] = {1.0, 0.0, 0.0};
  test::writeFile(project::manifestPath(tmp.path()), m.dump());
  CHECK_THROWS_WITH_AS(project::loadProject(tmp.path()), doctest::Contains("same colour"), InputError);
}

TEST_CASE("a group applies in order and reverts in reverse, reporting each layer it changed") {
  const project::Project p = test::handMadeProject();
  Image after = p.exemplars[0].color;
  after.at(1, 1, 0) = 0.5f;
  std::vector<std::unique_ptr<ui::Command>> steps;
  steps.push_back(
      ui::LayerPatch::fromImages(10, LayerKind::Color, p.exemplars[0].color, after, {1, 1, 2, 2}, false, "a"));
  steps.push_back(
      std::make_unique<ui::StrokeListEdit>(10, p.exemplars[0].strokes, std::vector<learn::StrokeAnnotation>{}, "b"));
  ui::CommandGroup g(std::move(steps), "both");
  test::checkApplyRevert(p, g);
  const auto changes = g.changes();
  REQUIRE(changes.size() == 2);
  CHECK(changes[0].layer == LayerKind::Color);
  CHECK(changes[1].strokes);
}

}  // namespace
}  // namespace plume

namespace plume {
namespace {

TEST_CASE("a linked layer file is reported once it changed and settled, not while missing") {
  using Clock = ui::LayerWatcher::Clock;
  const test::TempDir tmp("layer_watch");
  const std::filesystem::path file = tmp.path() / "colour.png";
  test::writeFile(file, "first");
  ui::LayerWatcher w;
  w.link(10, LayerKind::Color, file);
  Clock::time_point t = Clock::now();
  CHECK(w.poll(t).empty());  // unchanged
  test::writeFile(file, "second, longer");
  CHECK(w.poll(t).empty());  // changed: waits for it to settle
  CHECK(w.poll(t + std::chrono::milliseconds(100)).empty());
  const auto changed = w.poll(t + std::chrono::milliseconds(700));
  REQUIRE(changed.size() == 1);
  CHECK(changed[0].frame == 10);
  CHECK(changed[0].file == file);
  CHECK(w.poll(t + std::chrono::seconds(2)).empty());  // reported once
  std::filesystem::remove(file);
  CHECK(w.poll(t + std::chrono::seconds(3)).empty());  // missing: nothing to read
  test::writeFile(file, "third");
  CHECK(w.poll(t + std::chrono::seconds(4)).empty());
  CHECK(w.poll(t + std::chrono::seconds(5)).size() == 1);  // back, settled
  w.link(10, LayerKind::Color, tmp.path() / "other.png");  // relinking replaces
  CHECK(w.links().size() == 1);
  w.unlink(10);
  CHECK(w.links().empty());
}

}  // namespace
}  // namespace plume
