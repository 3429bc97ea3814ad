// The authoring panels without a window: every panel builds over a hand-made project; the canvas
// maps between screen and layer pixels, zooms about the cursor and routes a simulated mouse drag
// to the current tool; shortcuts become actions; the session opens, saves and refuses what it
// must; feature views are made from a hand-made frame.
#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include <imgui.h>

#include "features/frame_features.h"
#include "project/project.h"
#include "support/test_support.h"
#include "ui/canvas.h"
#include "ui/editor_panels.h"
#include "ui/selection_plot.h"
#include "util/fs.h"
#include "ui/feature_views.h"
#include "ui/null_imgui.h"
#include "ui/session.h"

namespace plume {
namespace {

project::Project smallProject() {
  project::Project p;
  p.scene = "builtin:sphere";
  learn::ExemplarAnnotation e;
  e.frame = 5;
  e.width = 80;
  e.height = 60;
  e.color = Image(80, 60, 4, 0.5f);
  e.strokes = {{.points = {{0.1, 0.1}, {0.5, 0.3}}, .width = 0.05}};
  p.exemplars = {e};
  p.validationFrame = 9;
  return p;
}

/// Polls the session until `done` says so (at most 5 s); returns the messages seen.
template <class Done>
std::vector<ui::SessionMessage> pollUntil(ui::Session& session, Done done) {
  std::vector<ui::SessionMessage> seen;
  for (int i = 0; i < 500 && !done(seen); ++i) {
    for (auto& m : session.poll()) seen.push_back(std::move(m));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return seen;
}

features::FrameFeatures smallFeatures() {
  features::FrameFeatures f;
  f.frame = 5;
  f.width = 16;
  f.height = 12;
  const std::size_t n = 16 * 12;
  for (const char* c : {"intensity_r", "intensity_g", "intensity_b", "mean_free_path", "mask"})
    f.channels[c] = std::vector<float>(n, 0.5f);
  f.channels["intensity_l"] = std::vector<float>(n, 50.0f);
  f.channels["intensity_astar"] = std::vector<float>(n, 0.0f);
  f.channels["intensity_bstar"] = std::vector<float>(n, 0.0f);
  f.channels["silhouette_guided_para.x"] = std::vector<float>(n, 1.0f);
  f.channels["silhouette_guided_para.y"] = std::vector<float>(n, 0.0f);
  for (std::size_t i = 0; i < n; ++i) f.channels["mean_free_path"][i] = float(i) / float(n);
  return f;
}

TEST_CASE("the canvas maps screen to layer pixels, fits, and zooms about the cursor") {
  ui::CanvasView v;
  ui::layoutCanvas(v, {100, 50}, {900, 650}, 200, 100);
  CHECK(v.zoom == doctest::Approx(0.96f * 4.0f));
  const glm::vec2 p(37.0f, 81.0f);
  const glm::vec2 back = ui::screenToImage(v, ui::imageToScreen(v, p));
  CHECK(back.x == doctest::Approx(p.x));
  CHECK(back.y == doctest::Approx(p.y));
  // The image's centre sits at the canvas centre.
  const glm::vec2 c = ui::imageToScreen(v, {99.5f, 49.5f});
  CHECK(std::abs(c.x - 500.0f) <= 1.0f);
  CHECK(std::abs(c.y - 350.0f) <= 1.0f);
  const glm::vec2 about(300, 200);
  const glm::vec2 under = ui::screenToImage(v, about);
  ui::zoomCanvas(v, 2.0f, about, 200, 100);
  const glm::vec2 still = ui::screenToImage(v, about);
  CHECK(still.x == doctest::Approx(under.x).epsilon(1e-4));
  CHECK(still.y == doctest::Approx(under.y).epsilon(1e-4));
  ui::zoomCanvas(v, 1e6f, about, 200, 100);
  CHECK(v.zoom == 64.0f);
  v.oneToOneRequested = true;
  ui::layoutCanvas(v, {100, 50}, {900, 650}, 200, 100);
  CHECK(v.zoom == 1.0f);
}

TEST_CASE("every editor panel builds for a few frames over a hand-made project") {
  test::NullImGui imgui;
  ui::Document doc("/tmp/none", smallProject());
  ui::EditorState ed;
  ui::AppState state;
  state.frame = 5;
  std::vector<ui::Action> actions;
  ui::MenuModel model{.projectOpen = true, .modified = true, .undoLabel = "add stroke", .recent = {"/a", "/b"},
                      .projectName = "proj", .frame = 5, .frameIsExemplar = true, .canAddExemplar = true};
  const features::FrameFeatures f = smallFeatures();
  const ui::FeatureView view = ui::makeView(f, "mean_free_path");
  ed.dialog = ui::PathDialog::SaveAs;
  for (int i = 0; i < 4; ++i) {
    imgui.frame([&] {
      const ui::EditorLayout layout = ui::computeEditorLayout(ImGui::GetIO().DisplaySize, 19.0f);
      ui::drawMainMenu(model, ed, actions);
      ui::drawGalleryPanel({{.frame = 5, .width = 80, .height = 60, .validation = false, .strokes = 1, .painted = true}},
                           model, 9, state, actions, layout.gallery);
      ui::CanvasContent content{.frame = 5, .exemplar = doc.project().exemplar(5), .view = &view,
                                .viewTexture = ImTextureID(1), .features = &f};
      ui::drawCanvasPanel(content, ed, &doc, layout.canvas);
      ui::drawToolsPanel({.views = ui::viewNames(f), .history = &doc.history(), .hasColor = true, .strokes = 1}, ed,
                         actions, layout.tools);
      ui::drawStatusBar("left", "right", layout.status);
      ui::drawPathDialog(model, ed, actions);
      ui::drawUnsavedPrompt(model, ed, actions);
    });
  }
  CHECK(actions.empty());
  ed.dialog = ui::PathDialog::None;
  ed.pending = ui::PendingAction::Quit;
  bool promptOpen = false;
  for (int i = 0; i < 3; ++i)
    imgui.frame([&] {
      ui::drawUnsavedPrompt(model, ed, actions);
      promptOpen = ImGui::IsPopupOpen("Unsaved changes###unsaved");
    });
  CHECK(promptOpen);
  CHECK(ed.pending == ui::PendingAction::Quit);
  CHECK(actions.empty());  // nothing happens until the artist answers
}

TEST_CASE("a mouse drag on the canvas goes to the stroke tool and becomes one stroke") {
  test::NullImGui imgui;
  ui::Document doc("/tmp/none", smallProject());
  ui::EditorState ed;
  ed.tools.current = ui::ToolKind::Stroke;
  ed.brush.size = 3.0f;
  const ui::CanvasContent content{.frame = 5, .exemplar = doc.project().exemplar(5)};
  const ui::PanelRect rect{{200, 0}, {800, 600}};
  ImGuiIO& io = ImGui::GetIO();
  auto frameAt = [&](glm::vec2 imagePoint, bool down) {
    io.MousePos = ImVec2(ui::imageToScreen(ed.canvas, imagePoint).x, ui::imageToScreen(ed.canvas, imagePoint).y);
    io.MouseDown[0] = down;
    imgui.frame([&] { ui::drawCanvasPanel(content, ed, &doc, rect); });
  };
  frameAt({10, 10}, false);  // lays the canvas out
  frameAt({10, 10}, false);
  frameAt({10, 10}, true);
  for (int i = 1; i <= 10; ++i) frameAt({10.0f + 5.0f * i, 10.0f + 2.0f * i}, true);
  frameAt({60, 30}, false);
  frameAt({60, 30}, false);
  const auto& strokes = doc.project().exemplar(5)->strokes;
  REQUIRE(strokes.size() == 2);
  const double s = 79.0;
  CHECK(strokes[1].points.front().x * s == doctest::Approx(10.0).epsilon(0.01));
  CHECK(strokes[1].points.back().x * s == doctest::Approx(60.0).epsilon(0.01));
  CHECK(strokes[1].points.back().y * s == doctest::Approx(30.0).epsilon(0.01));
  CHECK(strokes[1].width * s == doctest::Approx(3.0));
  CHECK(doc.history().undoSteps() == 1);
}

TEST_CASE("shortcuts switch tools, size the brush and ask for undo, redo and delete") {
  test::NullImGui imgui;
  ImGuiIO& io = ImGui::GetIO();
  io.KeyMap[ImGuiKey_Delete] = 261;
  ui::EditorState ed;
  std::vector<ui::Action> actions;
  const ui::MenuModel model{.projectOpen = true};
  auto press = [&](int key, bool ctrl = false, bool shift = false) {
    io.KeysDown[key] = true;
    io.KeyCtrl = ctrl;
    io.KeyShift = shift;
    imgui.frame([&] { ui::handleShortcuts(model, ed, actions); });
    io.KeysDown[key] = false;
    io.KeyCtrl = io.KeyShift = false;
    imgui.frame([&] { ui::handleShortcuts(model, ed, actions); });
  };
  press('S');
  CHECK(ed.tools.current == ui::ToolKind::Stroke);
  press('E');
  CHECK(ed.tools.current == ui::ToolKind::Eraser);
  const float size = ed.brush.size;
  press(']');
  CHECK(ed.brush.size > size);
  const glm::vec3 primary = ed.brush.color;
  press('X');
  CHECK(ed.brush.secondary == primary);
  press('Z', true);
  press('Z', true, true);
  press(261);
  press('S', true);
  REQUIRE(actions.size() == 4);
  CHECK(actions[0].kind == ui::ActionKind::Undo);
  CHECK(actions[1].kind == ui::ActionKind::Redo);
  CHECK(actions[2].kind == ui::ActionKind::DeleteStroke);
  CHECK(actions[3].kind == ui::ActionKind::Save);
  CHECK(ed.tools.current == ui::ToolKind::Eraser);  // Ctrl+S is no tool switch
  CHECK(ui::shortcutList().size() >= 15);
  // The user guide's shortcut table lists every one (the F1 overlay shows the same list).
  const std::string guide = fs::readText(std::filesystem::path(PLUME_SOURCE_DIR) / "docs/app.md");
  for (const auto& shortcut : ui::shortcutList()) {
    const auto& keys = shortcut.first;  // no bindings: doctest's macros are lambdas (clang 14)
    const auto& what = shortcut.second;
    CHECK_MESSAGE(guide.find("| " + keys + " | " + what + " |") != std::string::npos, keys << ": " << what);
  }
}

TEST_CASE("feature views: every channel and basis has one; L*a*b* white is white") {
  const features::FrameFeatures f = smallFeatures();
  const auto names = ui::viewNames(f);
  CHECK(names.front() == "intensity");
  CHECK(names[1] == "lab");
  CHECK(std::find(names.begin(), names.end(), "silhouette_guided_para") != names.end());
  CHECK(std::find(names.begin(), names.end(), "silhouette_guided_para.x") == names.end());
  for (const std::string& n : names) {
    const ui::FeatureView v = ui::makeView(f, n);
    CHECK(v.rgba.size() == std::size_t(16 * 12 * 4));
  }
  const ui::FeatureView mfp = ui::makeView(f, "mean_free_path");
  REQUIRE(mfp.range);
  CHECK(mfp.range->hi > mfp.range->lo);
  CHECK(ui::viewKind(f, "silhouette_guided_para") == ui::ViewKind::Basis);
  CHECK_THROWS_AS(ui::makeView(f, "no_such_channel"), InputError);
  float rgb[3];
  ui::labToSrgb(100.0, 0.0, 0.0, rgb);
  for (float v : rgb) CHECK(v == doctest::Approx(1.0f).epsilon(0.01));
  ui::labToSrgb(0.0, 0.0, 0.0, rgb);
  for (float v : rgb) CHECK(v == doctest::Approx(0.0f));
}

TEST_CASE("the session opens a project in the background, saves it, and refuses to save over other files") {
  const test::TempDir tmp("plume-session");
  project::saveProject(tmp / "proj", smallProject());
  ui::Session session;
  session.open((tmp / "proj").string());
  pollUntil(session, [&](auto&) { return session.document() != nullptr; });
  REQUIRE(session.document());
  CHECK(session.document()->project().exemplars.size() == 1);
  CHECK(session.document()->project().exemplar(5)->color.channels == 4);
  session.document()->execute(
      ui::StrokeEdit::insert(5, 1, {.points = {{0.2, 0.2}, {0.3, 0.3}}, .width = 0.01}));
  CHECK(session.document()->modified());
  session.save(tmp / "copy");
  pollUntil(session, [&](auto&) { return !session.saving(); });
  CHECK_FALSE(session.document()->modified());
  CHECK(session.document()->dir() == std::filesystem::absolute(tmp / "copy"));
  CHECK(project::loadProject(tmp / "copy").exemplar(5)->strokes.size() == 2);
  CHECK(project::loadProject(tmp / "proj").exemplar(5)->strokes.size() == 1);

  test::writeFile(tmp / "other" / "notes.txt", "mine");
  CHECK_FALSE(ui::saveAsRefusal(tmp / "other").empty());
  CHECK(ui::saveAsRefusal(tmp / "copy").empty());
  CHECK(ui::saveAsRefusal(tmp / "new").empty());
  session.save(tmp / "other");
  const auto isError = [](const ui::SessionMessage& m) { return m.error; };
  const auto messages =
      pollUntil(session, [&](auto& seen) { return std::any_of(seen.begin(), seen.end(), isError); });
  // Other messages (the scene having opened) may come in between; exactly one error does.
  CHECK(std::count_if(messages.begin(), messages.end(), isError) == 1);
  CHECK(std::filesystem::exists(tmp / "other" / "notes.txt"));
  CHECK_FALSE(std::filesystem::exists(tmp / "other" / "project.json"));

  CHECK(ui::rebasedScene("builtin:sphere", "/a/p", "/b/q") == "builtin:sphere");
  CHECK(ui::rebasedScene("../shot/scene.json", "/a/p", "/a/q") == "../shot/scene.json");
  CHECK(ui::rebasedScene("../shot/scene.json", "/a/p", "/c/d/q") == "../../../a/shot/scene.json");
}

TEST_CASE("a project that cannot be read is an error message, and the session stays usable") {
  const test::TempDir tmp("plume-session-bad");
  test::writeFile(tmp / "proj" / "project.json", "{\"plume_project\": 99}");
  ui::Session session;
  session.open((tmp / "proj").string());
  const auto messages = pollUntil(session, [](auto& seen) { return !seen.empty(); });
  REQUIRE(messages.size() == 1);
  CHECK(messages[0].error);
  CHECK(messages[0].text.find("project.json") != std::string::npos);
  CHECK_FALSE(session.document());
  CHECK_FALSE(session.busy());
}

}  // namespace
}  // namespace plume

namespace plume {
namespace {

TEST_CASE("messages shown in the app lose only the marks its font lacks") {
  CHECK(ui::displayText("frames 1\u2013120, 512\u00d7512 \u2264 1\u2026") == "frames 1-120, 512\u00d7512 <= 1...");
  ui::AppState state;
  ui::reportError(state, "A \u2192 B", "range 3\u20135");
  CHECK(state.errorTitle == "A -> B");
  CHECK(state.errorMessage == "range 3-5");
}

}  // namespace
}  // namespace plume

#include "project/render.h"
#include "ui/style_panels.h"

namespace plume {
namespace {

TEST_CASE("the Style window builds; render-setting edits are validated and name the key") {
  test::NullImGui imgui;
  ui::EditorState ed;
  std::vector<ui::Action> actions;
  const json::Json style = {{"paint", {{"style", "pencil"}}}};
  project::Project p;
  p.style = style;
  const project::RenderSettings settings = project::renderSettingsFor(p, 24.0, {});
  CHECK(settings.paint.style == paint::PaintStyle::Pencil);
  const ui::LoopTimings timings;
  for (int i = 0; i < 3; ++i)
    imgui.frame([&] {
      ImGui::SetNextItemOpen(true);
      ui::drawStylePanel({.state = ui::LoopState::Failed,
                          .error = "no usable stroke",
                          .timings = &timings,
                          .projectOpen = true,
                          .style = &style,
                          .settings = &settings,
                          .command = "plume-cli render p"},
                         ed, actions, {{0, 0}, {320, 600}});
    });
  CHECK(actions.empty());
  const json::Json wider = ui::styleWith(style, "strokes", "width_factor", 0.5);
  CHECK(wider["strokes"]["width_factor"] == 0.5);
  CHECK(wider["paint"]["style"] == "pencil");
  CHECK(ui::styleProblem(wider, 24.0).empty());
  CHECK(ui::styleWith(wider, "strokes", "width_factor", json::Json()) == style);
  const std::string bad = ui::styleProblem(ui::styleWith(style, "paint", "canvas_width", -3), 24.0);
  CHECK(bad.find("canvas_width") != std::string::npos);
  CHECK_FALSE(ui::styleProblem(ui::styleWith(style, "paint", "no_such_key", 1), 24.0).empty());
}

}  // namespace

TEST_CASE("autosave copies unsaved work for recovery; a save removes it; the next open offers it back") {
  const test::TempDir tmp("plume-autosave");
  project::Project p = smallProject();
  p.scene = "../shots/smoke.vdb";  // a relative scene: the copy re-bases it, the restore back
  project::saveProject(tmp / "proj", p);
  const std::filesystem::path copy = ui::recoveryFolder(tmp / "proj");
  const learn::StrokeAnnotation added{.points = {{0.2, 0.2}, {0.3, 0.3}}, .width = 0.01};
  {
    ui::Session session;
    session.autosaveSeconds = 0.05;
    session.open((tmp / "proj").string());
    pollUntil(session, [&](auto&) { return session.document() != nullptr; });
    REQUIRE(session.document());
    session.autosave(false);
    CHECK_FALSE(std::filesystem::exists(copy));  // nothing unsaved
    session.document()->execute(ui::StrokeEdit::insert(5, 1, added));
    session.autosave(true);  // a drag in progress: not now
    std::this_thread::sleep_for(std::chrono::milliseconds(80));
    session.autosave(true);
    CHECK(session.recoveredRevision() == 0);
    pollUntil(session, [&](auto&) {
      session.autosave(false);
      return session.recoveredRevision() == session.document()->revision();
    });
    REQUIRE(std::filesystem::exists(project::manifestPath(copy)));
    const project::Project saved = project::loadProject(copy);
    CHECK(saved.exemplar(5)->strokes.size() == 2);
    CHECK(saved.scene == "../../shots/smoke.vdb");
    CHECK(project::loadProject(tmp / "proj").exemplar(5)->strokes.size() == 1);  // the project untouched
    // A save holds the work: the copy goes.
    session.save();
    pollUntil(session, [&](auto&) { return !session.saving(); });
    CHECK_FALSE(std::filesystem::exists(copy));
    // More work, copied, then the app "crashes": the session is not closed (its destructor would
    // remove the copy), so the copy is left as a crash leaves it.
    session.document()->execute(ui::StrokeEdit::insert(5, 2, added));
    pollUntil(session, [&](auto&) {
      session.autosave(false);
      return session.recoveredRevision() == session.document()->revision();
    });
    REQUIRE(std::filesystem::exists(project::manifestPath(copy)));
    std::filesystem::copy(copy, tmp / "crashed", std::filesystem::copy_options::recursive);
  }
  CHECK_FALSE(std::filesystem::exists(copy));  // a normal close removed it
  std::filesystem::copy(tmp / "crashed", copy, std::filesystem::copy_options::recursive);
  ui::Session next;
  next.open((tmp / "proj").string());
  pollUntil(next, [&](auto&) { return next.document() != nullptr; });
  REQUIRE(next.recoveryOffer());
  next.autosave(false);  // an offer not answered blocks autosave (and survives closing)
  next.restoreRecovery();
  CHECK_FALSE(next.recoveryOffer());
  CHECK(next.document()->modified());
  CHECK(next.document()->project().exemplar(5)->strokes.size() == 3);
  CHECK(next.document()->project().scene == "../shots/smoke.vdb");
  next.save();
  pollUntil(next, [&](auto&) { return !next.saving(); });
  CHECK(project::loadProject(tmp / "proj").exemplar(5)->strokes.size() == 3);
  CHECK_FALSE(std::filesystem::exists(copy));
}


TEST_CASE("a recovery copy older than the project's last save is not offered (killed between the save and its removal)") {
  const test::TempDir tmp("plume-stale-recovery");
  project::saveProject(tmp / "proj", smallProject());
  const std::filesystem::path copy = ui::recoveryFolder(tmp / "proj");
  const learn::StrokeAnnotation added{.points = {{0.2, 0.2}, {0.3, 0.3}}, .width = 0.01};
  {
    ui::Session session;
    session.autosaveSeconds = 0.0;
    session.open((tmp / "proj").string());
    pollUntil(session, [&](auto&) { return session.document() != nullptr; });
    REQUIRE(session.document());
    session.document()->execute(ui::StrokeEdit::insert(5, 1, added));
    pollUntil(session, [&](auto&) {
      session.autosave(false);
      return session.recoveredRevision() == session.document()->revision();
    });
    REQUIRE(std::filesystem::exists(project::manifestPath(copy)));
    std::filesystem::copy(copy, tmp / "crashed", std::filesystem::copy_options::recursive);
    // The project saved with one more stroke; the copy (one stroke fewer) is put back as a kill
    // right after the save's manifest would leave it.
    session.document()->execute(ui::StrokeEdit::insert(5, 2, added));
    session.save();
    pollUntil(session, [&](auto&) { return !session.saving(); });
  }
  CHECK(project::loadProject(tmp / "proj").exemplar(5)->strokes.size() == 3);
  std::filesystem::copy(tmp / "crashed", copy, std::filesystem::copy_options::recursive);
  CHECK(ui::recoveryIsStale(tmp / "proj"));
  ui::Session next;
  next.open((tmp / "proj").string());
  pollUntil(next, [&](auto&) { return next.document() != nullptr; });
  CHECK_FALSE(next.recoveryOffer());
  CHECK_FALSE(std::filesystem::exists(copy));
  CHECK(next.document()->project().exemplar(5)->strokes.size() == 3);
}

TEST_CASE("the selection plot: a point per step and runner-up; hovering names the frame, a click goes there") {
  const json::Json report = json::Json::parse(R"({"steps": [
      {"accepted": true, "criterion": 976995.3, "frame": 114, "runner_up": {"criterion": 982352.2, "frame": 84}},
      {"accepted": true, "criterion": 950000.0, "frame": 30},
      {"accepted": false, "criterion": 2126934.9, "frame": 66, "runner_up": {"criterion": 2131976.4, "frame": 72}}],
      "validation_frame": 66, "stop_reason": "criterion increased"})");
  const ui::SelectionPlotModel m = ui::selectionPlotModel(report);
  REQUIRE(m.steps.size() == 3);
  CHECK(m.validation == 66);
  CHECK(m.stopReason == "criterion increased");
  CHECK(m.steps[0].runnerUp == 84);
  CHECK_FALSE(m.steps[1].runnerUp);
  CHECK_FALSE(m.steps[2].accepted);
  CHECK(ui::selectionPlotModel(json::Json()).steps.empty());             // a project made without selection
  CHECK(ui::selectionPlotModel(json::Json::parse("[1, 2]")).steps.empty());  // not a report
  // Marks: steps left to right, a larger E higher up (screen y grows downwards).
  const auto marks = ui::selectionPlotMarks(m, 0, 0, 300, 150);
  REQUIRE(marks.size() == 5);
  CHECK(marks[0].frame == 114);
  CHECK(marks[1].frame == 84);
  CHECK_FALSE(marks[1].chosen);
  CHECK(marks[2].x > marks[0].x);
  CHECK(marks[2].y > marks[0].y);  // E fell: the point sits lower
  CHECK(marks[3].y < marks[2].y);  // the rejected step's E rose
  for (const auto& k : marks) {
    CHECK(k.y >= 0.0f);
    CHECK(k.y <= 150.0f);
  }
  // In a window: hover the validation frame's point and click it.
  test::NullImGui imgui;
  ui::AppState state;
  state.frame = 114;
  ImGuiIO& io = ImGui::GetIO();
  ImVec2 origin;
  auto frame = [&](ImVec2 mouse, bool down) {
    io.MousePos = mouse;
    io.MouseDown[0] = down;
    imgui.frame([&] {
      ImGui::SetNextWindowPos({0, 0});
      ImGui::SetNextWindowSize({320, 200});
      ImGui::Begin("plot", nullptr, ImGuiWindowFlags_NoDecoration);
      origin = ImGui::GetCursorScreenPos();
      ui::drawSelectionPlot(m, state, 150.0f);
      ImGui::End();
    });
  };
  frame({-100, -100}, false);  // lays it out
  const float width = 320.0f - 2.0f * ImGui::GetStyle().WindowPadding.x;
  const auto placed = ui::selectionPlotMarks(m, origin.x, origin.y, width, 150.0f);
  const ImVec2 target(placed[3].x, placed[3].y);
  frame(target, false);
  frame(target, true);
  frame(target, false);
  CHECK(state.frame == 66);
}

}  // namespace plume
