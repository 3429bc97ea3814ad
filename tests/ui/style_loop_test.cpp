// The live loop without a window or GL: on a small project made by the core (exemplars from its
// own render), the loop's background retrain gives the style `plume-cli train` gives; an edit
// retrains reusing the feature selection; a newer edit supersedes a run in progress and only
// the newest revision's style is kept.
#include <doctest/doctest.h>

#include <chrono>
#include <optional>
#include <thread>

#include "learn/style.h"
#include "project/new_project.h"
#include "project/project.h"
#include "project/train.h"
#include "scene/scene.h"
#include "support/test_support.h"
#include "ui/document.h"
#include "ui/feature_views.h"
#include "ui/style_loop.h"
#include "ui/tools.h"

namespace plume {
namespace {

namespace pp = project;

/// Exemplar frame 3 (and `validation`, the project's validation frame, when given) painted from
/// the shot's own render.
std::filesystem::path makeProject(const std::filesystem::path& dir, std::optional<int> validation = {}) {
  pp::NewProjectOptions np;
  np.width = 48;
  np.select = false;
  pp::Project p = pp::createProject("builtin:rising-smoke?res=16&frames=6", dir, np, {}).project;
  for (int frame : {3, validation.value_or(3)}) {
    if (p.exemplar(frame)) continue;
    learn::ExemplarAnnotation e;
    e.frame = frame;
    e.width = e.height = 48;
    p.exemplars.push_back(e);
  }
  p.validationFrame = validation;
  pp::saveProject(dir, p);
  pp::exemplarsFromRender(dir, {}, {});
  return dir;
}

/// A project open in a document, its exemplar's features loading, the loop started (no debounce).
struct OpenLoop {
  ui::Document doc;
  ui::FeatureViewStore store;
  ui::StyleLoop loop{nullptr, {}};
  explicit OpenLoop(const std::filesystem::path& dir) : doc(dir, pp::loadProject(dir)) {
    store.setProject(dir, doc.snapshot(), nullptr);
    store.request(3);
    for (const auto& e : doc.project().exemplars) store.request(e.frame);
    loop.debounce = 0.0;
    loop.reset(dir);
  }
};

/// Runs the loop (and the feature store) until `done`, at most 60 s.
template <class Done>
bool runUntil(ui::StyleLoop& loop, ui::Document& doc, ui::FeatureViewStore& store, Done done) {
  for (int i = 0; i < 6000; ++i) {
    store.poll();
    loop.update(doc, store, 3, false);
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

TEST_CASE("the live loop retrains in the background: the style plume-cli train gives, then edits reuse the selection") {
  const test::TempDir tmp("plume-style-loop");
  const auto dir = makeProject(tmp / "proj");
  const learn::Style cli = pp::trainProject(dir, {}, {}).style;

  OpenLoop open(dir);
  ui::Document& doc = open.doc;  // references, not bindings: lambdas capture them (clang 14)
  ui::FeatureViewStore& store = open.store;
  ui::StyleLoop& loop = open.loop;
  REQUIRE(runUntil(loop, doc, store, [&] { return loop.trained() != nullptr; }));
  CHECK(loop.trained()->selected);
  CHECK(loop.trained()->frames == std::vector<int>{3});
  CHECK(learn::styleToJson(*loop.trained()->style).dump() == learn::styleToJson(cli).dump());
  CHECK(loop.state() == ui::LoopState::Idle);

  // An edit: the colour layer changes, the selection is reused and the style follows.
  const std::uint64_t before = loop.trained()->revision;
  ui::BrushSettings brush{.size = 12.0f, .hardness = 1.0f, .opacity = 1.0f, .color = {1.0f, 0.0f, 0.0f}};
  ui::ToolBox tools;
  ui::ToolContext ctx{.document = doc, .frame = 3, .brush = brush};
  tools.brush.press(ctx, {.pos = {20, 20}});
  tools.brush.release(ctx, {.pos = {30, 24}});
  REQUIRE(runUntil(loop, doc, store, [&] {
    return loop.trained()->revision == doc.annotationRevision() && loop.state() == ui::LoopState::Idle;
  }));
  CHECK(loop.trained()->revision != before);
  CHECK_FALSE(loop.trained()->selected);
  CHECK(loop.timings().retrainSeconds.size() >= 2);

  // Two edits in a row: the first run is superseded; the kept style is the newest revision's.
  doc.execute(ui::StrokeEdit::insert(3, 0, {.points = {{0.2, 0.2}, {0.4, 0.3}}, .width = 0.05}));
  store.poll();
  loop.update(doc, store, 3, false);  // starts a retrain of this revision
  doc.execute(ui::StrokeEdit::insert(3, 0, {.points = {{0.3, 0.5}, {0.6, 0.5}}, .width = 0.04}));
  REQUIRE(runUntil(loop, doc, store, [&] {
    return loop.trained()->revision == doc.annotationRevision() && loop.state() == ui::LoopState::Idle;
  }));
  // Undoing everything back to what plume-cli trained and selecting again gives its style again.
  while (doc.undo()) {
  }
  loop.requestSelection();
  REQUIRE(runUntil(loop, doc, store, [&] {
    return loop.trained()->revision == doc.annotationRevision() && loop.trained()->selected &&
           loop.state() == ui::LoopState::Idle;
  }));
  CHECK(learn::styleToJson(*loop.trained()->style).dump() == learn::styleToJson(cli).dump());
}

TEST_CASE("a retrain that fails says why, keeps the work, and the loop goes on") {
  const test::TempDir tmp("plume-style-loop-bad");
  const auto dir = makeProject(tmp / "proj");
  OpenLoop open(dir);
  ui::Document& doc = open.doc;  // references, not bindings: lambdas capture them (clang 14)
  ui::FeatureViewStore& store = open.store;
  ui::StyleLoop& loop = open.loop;
  REQUIRE(runUntil(loop, doc, store, [&] { return loop.trained() != nullptr; }));
  // A stroke with a zero width is skipped with a warning; with no usable stroke left, training fails.
  const auto strokes = doc.project().exemplar(3)->strokes;
  for (std::size_t i = 0; i < strokes.size(); ++i) doc.execute(ui::StrokeEdit::erase(doc.project(), 3, 0));
  doc.execute(ui::StrokeEdit::insert(3, 0, {.points = {{0.2, 0.2}, {0.2, 0.2}}, .width = 0.05}));
  REQUIRE(runUntil(loop, doc, store, [&] { return loop.state() == ui::LoopState::Failed; }));
  CHECK_FALSE(loop.error().empty());
  MESSAGE("the loop says: " << loop.error());
  CHECK(doc.project().exemplar(3)->strokes.size() == 1);  // the artist's work is untouched
  doc.undo();
  for (int i = 0; i < 3; ++i) doc.undo();
  REQUIRE(runUntil(loop, doc, store, [&] {
    return loop.state() == ui::LoopState::Idle && loop.trained()->revision == doc.annotationRevision();
  }));
  CHECK(loop.error().empty());
}

TEST_CASE("a painted validation frame is held out and the loop reports the style's error there, as train does") {
  const test::TempDir tmp("plume-style-loop-validation");
  const auto dir = makeProject(tmp / "proj", 5);
  const pp::TrainReport cli = pp::trainProject(dir, {}, {});
  REQUIRE(cli.validation);
  OpenLoop open(dir);
  ui::Document& doc = open.doc;  // references, not bindings: lambdas capture them (clang 14)
  ui::FeatureViewStore& store = open.store;
  ui::StyleLoop& loop = open.loop;
  REQUIRE(runUntil(loop, doc, store, [&] { return loop.validation() != nullptr; }));
  CHECK(loop.trained()->frames == std::vector<int>{3});
  CHECK(learn::styleToJson(*loop.trained()->style).dump() == learn::styleToJson(cli.style).dump());
  const ui::ValidationCheck& v = *loop.validation();
  CHECK(v.problem.empty());
  REQUIRE(v.error);
  CHECK(v.error->frame == 5);
  CHECK(v.error->pixels == cli.validation->pixels);
  CHECK(v.error->colorDeltaE == doctest::Approx(cli.validation->colorDeltaE));
  CHECK(v.error->orientationDegrees == doctest::Approx(cli.validation->orientationDegrees));
  // An edit of exemplar 3 retrains and checks again.
  const double before = v.error->colorDeltaE;
  doc.execute(ui::StrokeEdit::insert(3, 0, {.points = {{0.2, 0.2}, {0.4, 0.3}}, .width = 0.05}));
  REQUIRE(runUntil(loop, doc, store, [&] {
    return loop.trained()->revision == doc.annotationRevision() && loop.validation() != nullptr;
  }));
  REQUIRE(loop.validation()->error);
  CHECK(loop.validation()->revision == loop.trained()->revision);
  MESSAGE("validation dE " << before << " -> " << loop.validation()->error->colorDeltaE);
}

TEST_CASE("the feature store keeps loaded frames within its budget, the pinned ones always") {
  const test::TempDir tmp("plume-feature-budget");
  const auto dir = makeProject(tmp / "proj");
  const pp::Project p = pp::loadProject(dir);
  auto scene = std::make_shared<const scene::Scene>(scene::openScene(pp::resolvedScene(dir, p), {}));
  ui::FeatureViewStore store;
  store.setProject(dir, std::make_shared<const pp::Project>(p), scene);
  auto load = [&](int frame) {
    store.request(frame);
    for (int i = 0; i < 6000 && !(store.frame(frame) && store.frame(frame)->features); ++i) {
      store.poll();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    REQUIRE(store.frame(frame));
  };
  load(3);
  const std::size_t one = store.bytes();
  CHECK(one > 48u * 48u * 4u * 10u);  // channels of a 48² frame, and its view
  store.budgetBytes = one + one / 2;  // room for one frame and a half
  // As the editor does: the exemplar (3) and the current frame pinned.
  store.pin({3, 4});
  load(4);
  CHECK(store.frame(3) != nullptr);
  CHECK(store.frame(4) != nullptr);
  store.pin({3, 5});
  load(5);  // 4 is not pinned any more and over the budget: it goes
  CHECK(store.frame(3) != nullptr);
  CHECK(store.frame(5) != nullptr);
  CHECK(store.frame(4) == nullptr);
  store.pin({3, 4});
  load(4);  // asked for again, it is read again from the cache, and 5 goes
  CHECK(store.frame(4) != nullptr);
  CHECK(store.frame(5) == nullptr);
}

}  // namespace
}  // namespace plume
