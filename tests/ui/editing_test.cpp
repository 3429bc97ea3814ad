// The editing model without a window: every command applies and reverts exactly, the undo
// budget drops the oldest steps, tools fed synthetic pointer events make the commands an artist
// expects, and what the app edits survives a save → load round trip.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>

#include "project/project.h"
#include "support/test_support.h"
#include "ui/editing_support.h"
#include "ui/brush.h"
#include "ui/commands.h"
#include "ui/document.h"
#include "ui/tools.h"

namespace plume {
namespace {

using ui::Document;
using ui::LayerKind;
using test::checkApplyRevert;
using test::handMadeProject;
using test::sameImage;
using test::sameProject;
using test::sameStrokes;

TEST_CASE("every command applies and reverts exactly") {
  const project::Project p = handMadeProject();
  SUBCASE("layer patch on an existing layer") {
    Image after = p.exemplars[0].color;
    for (int y = 5; y < 20; ++y)
      for (int x = 7; x < 30; ++x) after.at(x, y, 0) = 0.0f;
    auto patch = ui::LayerPatch::fromImages(10, LayerKind::Color, p.exemplars[0].color, after, {7, 5, 30, 20}, false,
                                            "paint");
    checkApplyRevert(p, *patch);
    CHECK(patch->bytes() >= std::size_t(23 * 15 * 4 * 2) * sizeof(float));
  }
  SUBCASE("layer patch that creates a layer: revert leaves it empty") {
    const Image before(96, 64, 4, 0.0f);
    Image after = before;
    after.at(40, 40, 3) = 1.0f;
    auto patch = ui::LayerPatch::fromImages(30, LayerKind::Color, before, after, {40, 40, 41, 41}, true, "paint");
    project::Project q = p;
    patch->apply(q);
    CHECK(q.exemplar(30)->color.at(40, 40, 3) == 1.0f);
    patch->revert(q);
    CHECK(q.exemplar(30)->color.empty());
    checkApplyRevert(p, *patch);
  }
  SUBCASE("stroke insert, erase and replace") {
    auto insert = ui::StrokeEdit::insert(10, 1, {.points = {{0.2, 0.2}, {0.25, 0.3}}, .width = 0.03});
    checkApplyRevert(p, *insert);
    auto erase = ui::StrokeEdit::erase(p, 10, 0);
    checkApplyRevert(p, *erase);
    ui::StrokeEdit replace(10, 1, p.exemplars[0].strokes[1], learn::StrokeAnnotation{{{0.0, 0.0}, {1.0, 1.0}}, 0.1});
    checkApplyRevert(p, replace);
    CHECK(insert->label() == "add stroke");
    CHECK(erase->label() == "delete stroke");
  }
  SUBCASE("exemplar add and remove") {
    learn::ExemplarAnnotation e;
    e.frame = 20;
    e.width = 96;
    e.height = 64;
    ui::ExemplarEdit add(e, true);
    project::Project q = p;
    add.apply(q);
    REQUIRE(q.exemplars.size() == 3);
    CHECK(q.exemplars[1].frame == 20);  // kept in frame order
    add.revert(q);
    CHECK(sameProject(p, q));
    auto remove = ui::ExemplarEdit::remove(p, 10);
    checkApplyRevert(p, *remove);
    CHECK(remove->bytes() > p.exemplars[0].color.pixels.size() * sizeof(float));
  }
  SUBCASE("commands on a frame that is no exemplar are internal errors, not crashes") {
    project::Project q = p;
    auto insert = ui::StrokeEdit::insert(11, 0, {.points = {{0.2, 0.2}, {0.25, 0.3}}, .width = 0.03});
    CHECK_THROWS_AS(insert->apply(q), InternalError);
    CHECK_THROWS_AS(ui::StrokeEdit::erase(q, 30, 0), InternalError);
  }
}

TEST_CASE("the document undoes and redoes every edit and knows when it is modified") {
  Document doc("/tmp/none", handMadeProject());
  const project::Project original = doc.project();
  CHECK_FALSE(doc.modified());
  doc.execute(ui::StrokeEdit::insert(10, 2, {.points = {{0.2, 0.2}, {0.25, 0.3}}, .width = 0.03}));
  doc.execute(ui::ExemplarEdit::remove(doc.project(), 30));
  CHECK(doc.modified());
  const project::Project edited = doc.project();
  const auto snap = doc.snapshot();
  CHECK(doc.snapshot() == snap);  // shared until the next edit
  CHECK(doc.undo());
  CHECK(doc.undo());
  CHECK_FALSE(doc.undo());
  CHECK(sameProject(doc.project(), original));
  CHECK_FALSE(doc.modified());
  CHECK(sameProject(*snap, edited));  // the snapshot did not follow the undo
  CHECK(doc.redo());
  CHECK(doc.redo());
  CHECK_FALSE(doc.redo());
  CHECK(sameProject(doc.project(), edited));
  doc.markSaved(doc.history().stateId());
  CHECK_FALSE(doc.modified());
  doc.undo();
  CHECK(doc.modified());
  // A new edit after an undo clears the redo side.
  doc.execute(ui::StrokeEdit::erase(doc.project(), 10, 0));
  CHECK(doc.history().redoSteps() == 0);
  CHECK_FALSE(doc.redo());
  const auto changes = doc.takeChanges();
  CHECK(changes.size() == 8);
  CHECK(doc.takeChanges().empty());
}

TEST_CASE("the undo budget drops the oldest steps and says how many") {
  Document doc("/tmp/none", handMadeProject(), 0);
  doc.setUndoBudget(3 * (sizeof(ui::StrokeEdit) + 2 * sizeof(glm::dvec2) + sizeof(learn::StrokeAnnotation)));
  for (int i = 0; i < 10; ++i)
    doc.execute(ui::StrokeEdit::insert(10, 0, {.points = {{0.1 * i, 0.2}, {0.1 * i, 0.3}}, .width = 0.03}));
  CHECK(doc.history().undoSteps() == 3);
  CHECK(doc.history().droppedSteps() == 7);
  CHECK(doc.history().bytes() <= doc.history().budget());
  int undone = 0;
  while (doc.undo()) ++undone;
  CHECK(undone == 3);
  CHECK(doc.project().exemplar(10)->strokes.size() == 2 + 7);
  // One step larger than the whole budget is still kept (the newest always is).
  doc.setUndoBudget(1);
  doc.execute(ui::StrokeEdit::insert(10, 0, {.points = {{0.1, 0.2}, {0.1, 0.3}}, .width = 0.03}));
  CHECK(doc.history().undoSteps() == 1);
  CHECK(doc.undo());
}

TEST_CASE("brush coverage: full inside the hard core, zero outside the radius, never above the opacity") {
  ui::BrushSettings b{.size = 20.0f, .hardness = 0.5f, .opacity = 0.8f};
  CHECK(ui::brushCoverage(b, 0.0f) == doctest::Approx(0.8f));
  CHECK(ui::brushCoverage(b, 5.0f) == doctest::Approx(0.8f));
  CHECK(ui::brushCoverage(b, 7.5f) == doctest::Approx(0.4f));
  CHECK(ui::brushCoverage(b, 10.5f) == 0.0f);
  for (float d = 0.0f; d < 12.0f; d += 0.25f) {
    CHECK(ui::brushCoverage(b, d) <= 0.8f + 1e-6f);
    CHECK(ui::brushCoverage(b, d) >= ui::brushCoverage(b, d + 0.25f));
  }
}

TEST_CASE("a brush drag paints the colour along its path, touches nothing else and undoes exactly") {
  Document doc("/tmp/none", handMadeProject());
  const project::Project original = doc.project();
  ui::BrushSettings brush{.size = 10.0f, .hardness = 1.0f, .opacity = 1.0f, .color = {1.0f, 0.0f, 1.0f}};
  ui::ToolBox tools;
  ui::ToolContext ctx{.document = doc, .frame = 10, .brush = brush};
  tools.brush.press(ctx, {.pos = {20, 20}});
  for (int x = 21; x <= 60; ++x) tools.brush.drag(ctx, {.pos = {float(x), 20}});
  // Crossing the path again does not darken it (coverage is the maximum within a drag).
  tools.brush.drag(ctx, {.pos = {40, 30}});
  tools.brush.drag(ctx, {.pos = {40, 10}});
  tools.brush.release(ctx, {.pos = {40, 10}});
  const Image& c = doc.project().exemplar(10)->color;
  for (int x = 20; x <= 60; x += 5) {
    CHECK(c.at(x, 20, 0) == doctest::Approx(1.0f));
    CHECK(c.at(x, 20, 1) == doctest::Approx(0.0f));
    CHECK(c.at(x, 20, 2) == doctest::Approx(1.0f));
  }
  // Far from the path the layer is untouched, byte for byte.
  const Image& o = original.exemplar(10)->color;
  for (int y : {0, 40, 63})
    for (int x : {0, 5, 80, 95}) CHECK(c.at(x, y, 0) == o.at(x, y, 0));
  REQUIRE(doc.history().undoSteps() == 1);
  CHECK(doc.history().undoTop()->label() == "paint colour");
  // The patch holds only the dirty rectangle: the path's bounding box grown by the radius.
  const auto* patch = dynamic_cast<const ui::LayerPatch*>(doc.history().undoTop());
  REQUIRE(patch);
  CHECK(patch->rect().x0 >= 14);
  CHECK(patch->rect().x1 <= 67);
  CHECK(patch->rect().y0 >= 4);
  CHECK(patch->rect().y1 <= 37);
  const auto changes = doc.takeChanges();
  CHECK(changes.size() > 10);  // live dab rectangles, then the patch
  CHECK(doc.undo());
  CHECK(sameProject(doc.project(), original));
  CHECK(doc.redo());
  CHECK(doc.project().exemplar(10)->color.at(40, 20, 1) == doctest::Approx(0.0f));
}

TEST_CASE("painting a layer that does not exist yet creates it, and undo removes it again") {
  Document doc("/tmp/none", handMadeProject());
  ui::BrushSettings brush{.size = 6.0f, .hardness = 0.5f, .opacity = 0.5f, .color = {0.2f, 0.4f, 0.6f}};
  ui::ToolBox tools;
  ui::ToolContext ctx{.document = doc, .frame = 30, .brush = brush};
  tools.brush.press(ctx, {.pos = {50, 30}});
  tools.brush.release(ctx, {.pos = {50, 30}});
  const Image& c = doc.project().exemplar(30)->color;
  REQUIRE(c.channels == 4);
  CHECK(c.at(50, 30, 3) == doctest::Approx(0.5f));  // the brush's opacity over a transparent layer
  CHECK(c.at(50, 30, 0) == doctest::Approx(0.2f));  // straight alpha: the colour itself
  CHECK(c.at(10, 10, 3) == 0.0f);
  doc.undo();
  CHECK(doc.project().exemplar(30)->color.empty());
  // A drag entirely outside the layer records nothing and leaves no layer behind.
  tools.brush.press(ctx, {.pos = {-100, -100}});
  tools.brush.release(ctx, {.pos = {-90, -100}});
  CHECK(doc.project().exemplar(30)->color.empty());
  CHECK(doc.history().undoSteps() == 0);
  CHECK_FALSE(doc.modified());
}

TEST_CASE("the eraser lowers alpha only; Alt picks the colour instead of painting") {
  Document doc("/tmp/none", handMadeProject());
  ui::BrushSettings brush{.size = 8.0f, .hardness = 1.0f, .opacity = 1.0f};
  ui::ToolBox tools;
  ui::ToolContext ctx{.document = doc, .frame = 10, .brush = brush};
  tools.eraseColor.press(ctx, {.pos = {30, 30}});
  tools.eraseColor.release(ctx, {.pos = {30, 30}});
  const Image& c = doc.project().exemplar(10)->color;
  CHECK(c.at(30, 30, 3) == 0.0f);
  CHECK(c.at(30, 30, 0) == doctest::Approx(30.0f / 95.0f));
  tools.brush.press(ctx, {.pos = {60, 10}, .alt = true});
  tools.brush.release(ctx, {.pos = {60, 10}, .alt = true});
  CHECK(brush.color.x == doctest::Approx(60.0f / 95.0f));
  CHECK(brush.color.y == doctest::Approx(10.0f / 63.0f));
  CHECK(doc.history().undoSteps() == 1);  // the pick made no edit
  // Where the layer is transparent the eyedropper falls back to the intensity view.
  Image view(96, 64, 3, 0.5f);
  ctx.pickFallback = &view;
  tools.eyedropper.press(ctx, {.pos = {30, 30}});
  tools.eyedropper.release(ctx, {.pos = {30, 30}});
  CHECK(brush.color.z == doctest::Approx(0.5f));
}

TEST_CASE("the stroke tool records a directed polyline in annotation coordinates; Shift makes it straight") {
  Document doc("/tmp/none", handMadeProject());
  ui::BrushSettings brush{.size = 4.75f};
  ui::ToolBox tools;
  std::vector<int> selected;
  ui::ToolContext ctx{.document = doc, .frame = 30, .brush = brush, .selection = &selected};
  tools.stroke.press(ctx, {.pos = {10, 10}});
  for (int i = 1; i <= 40; ++i) tools.stroke.drag(ctx, {.pos = {10.0f + i, 10.0f + 0.5f * i}});
  tools.stroke.release(ctx, {.pos = {50.5f, 30.25f}});
  const auto& strokes = doc.project().exemplar(30)->strokes;
  REQUIRE(strokes.size() == 1);
  const double s = 95.0;  // max(96, 64) − 1
  CHECK(strokes[0].width == doctest::Approx(4.75 / s));
  CHECK(strokes[0].points.front().x * s == doctest::Approx(10.0));
  CHECK(strokes[0].points.back().x * s == doctest::Approx(50.5));
  CHECK(strokes[0].points.back().y * s == doctest::Approx(30.25));
  CHECK(strokes[0].points.size() >= 15);
  for (std::size_t i = 1; i < strokes[0].points.size(); ++i)  // in drawing order
    CHECK(strokes[0].points[i].x > strokes[0].points[i - 1].x);
  CHECK(selected == std::vector<int>{0});

  tools.stroke.press(ctx, {.pos = {80, 60}});
  for (int i = 1; i <= 20; ++i) tools.stroke.drag(ctx, {.pos = {80.0f - i, 60.0f - 2.0f * i}, .shift = true});
  tools.stroke.release(ctx, {.pos = {60, 20}, .shift = true});
  REQUIRE(strokes.size() == 2);
  CHECK(strokes[1].points.size() == 2);
  CHECK(strokes[1].points[1].y * s == doctest::Approx(20.0));

  // A click selects the stroke under it (or none) and adds nothing.
  tools.stroke.press(ctx, {.pos = {30, 20}});
  tools.stroke.release(ctx, {.pos = {30.5f, 20}});
  CHECK(strokes.size() == 2);
  CHECK(selected == std::vector<int>{0});
  tools.stroke.press(ctx, {.pos = {5, 60}});
  tools.stroke.release(ctx, {.pos = {5, 60}});
  CHECK(selected.empty());

  // Delete removes the selected stroke, or the last one.
  selected = {0};
  CHECK(ui::deleteStrokes(doc, 30, &selected));
  REQUIRE(strokes.size() == 1);
  CHECK(strokes[0].points.size() == 2);
  CHECK(ui::deleteStrokes(doc, 30, &selected));
  CHECK(strokes.empty());
  CHECK_FALSE(ui::deleteStrokes(doc, 30, &selected));
  doc.undo();
  doc.undo();
  CHECK(strokes.size() == 2);
}

TEST_CASE("what the app edits survives a save and load") {
  const test::TempDir tmp("editing_round_trip");
  const std::filesystem::path dir = tmp.path();
  Document doc(dir, handMadeProject());
  ui::BrushSettings brush{.size = 12.0f, .hardness = 1.0f, .opacity = 1.0f, .color = {1.0f, 1.0f, 0.0f}};
  ui::ToolBox tools;
  ui::ToolContext ctx{.document = doc, .frame = 30, .brush = brush};
  tools.brush.press(ctx, {.pos = {40, 30}});
  tools.brush.release(ctx, {.pos = {60, 30}});
  tools.stroke.press(ctx, {.pos = {10, 50}});
  tools.stroke.drag(ctx, {.pos = {30, 40}});
  tools.stroke.release(ctx, {.pos = {50, 45}});
  learn::ExemplarAnnotation added;
  added.frame = 20;
  added.width = 96;
  added.height = 64;
  doc.execute(std::make_unique<ui::ExemplarEdit>(added, true));
  project::saveProject(dir, *doc.snapshot());
  const project::Project loaded = project::loadProject(dir);
  REQUIRE(loaded.exemplars.size() == 3);
  const Image& c = loaded.exemplar(30)->color;
  REQUIRE(c.width == 96);
  CHECK(c.at(50, 30, 0) == doctest::Approx(1.0f));
  CHECK(c.at(50, 30, 2) == doctest::Approx(0.0f));
  CHECK(c.at(50, 30, 3) == doctest::Approx(1.0f));
  CHECK(c.at(5, 5, 3) == 0.0f);
  REQUIRE(loaded.exemplar(30)->strokes.size() == 1);
  const auto& pts = loaded.exemplar(30)->strokes[0].points;
  CHECK(pts.front().x * 95.0 == doctest::Approx(10.0));
  CHECK(pts.back().y * 95.0 == doctest::Approx(45.0));
  // The colour layer of frame 10 is 8-bit after a save: within one step of what was painted.
  const Image& a = loaded.exemplar(10)->color;
  CHECK(std::abs(a.at(50, 10, 0) - 50.0f / 95.0f) <= 0.5f / 255.0f + 1e-6f);
  CHECK(sameStrokes(loaded.exemplar(10)->strokes, doc.project().exemplar(10)->strokes));
}

}  // namespace
}  // namespace plume
