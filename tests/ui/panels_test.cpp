// UI tier: every panel built for a few frames by a window-less Dear ImGui (no platform or
// renderer backend: display size, time step and font atlas set by hand), over a Scene filled in
// by hand; the timeline driven both through its functions and through a simulated mouse drag;
// the viewport's projections checked against what the camera must see.
#include <doctest/doctest.h>

#include <cmath>
#include <memory>

#include <imgui.h>
#include <imgui_internal.h>

#include "scene/scene.h"
#include "ui/app_state.h"
#include "ui/density_preview.h"
#include "ui/panels.h"
#include "ui/null_imgui.h"

namespace plume {
namespace {

/// A cube of constant density `value` filling `dims` cells of size `cell` centred at the origin.
scene::DenseGrid cubeGrid(int n, double cell, float value) {
  glm::dmat4 m(cell);
  m[3] = glm::dvec4(glm::dvec3(-0.5 * cell * (n - 1)), 1.0);
  scene::DenseGrid grid(glm::ivec3(n), m);
  for (float& v : grid.data()) v = value;
  return grid;
}

class CubeVolume final : public scene::VolumeSource {
 public:
  std::string describe() const override { return "test cube, 8^3 cells of density 2"; }
  scene::VolumeFrame load(int frame, const RunContext&) const override {
    scene::VolumeFrame f;
    f.frame = frame;
    f.scalars.emplace(scene::channel::kDensity, cubeGrid(8, 0.25, 2.0f));
    f.scalars.emplace(scene::channel::kTemperature, cubeGrid(8, 0.25, 300.0f));
    return f;
  }
  std::vector<scene::GridInfo> inspect(int, const RunContext&) const override { return {}; }
  std::vector<std::string> channels() const override {
    return {scene::channel::kDensity, scene::channel::kTemperature};
  }
};

class UnitBoxSurface final : public scene::SurfaceSource {
 public:
  std::string describe() const override { return "test box"; }
  scene::TriangleMesh mesh(int) const override {
    scene::TriangleMesh m;
    m.positions = {{1, -0.5, -0.5}, {2, -0.5, -0.5}, {2, 0.5, -0.5}, {1, 0.5, 0.5}};
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    return m;
  }
  bool animated() const override { return false; }
};

scene::Scene handMadeScene() {
  scene::Scene s;
  s.name = "hand-made";
  s.origin = "tests/ui";
  s.frameStart = 3;
  s.frameEnd = 12;
  s.fps = 10.0;
  s.volume = std::make_shared<CubeVolume>();
  s.camera = scene::CameraTrack(scene::Camera::lookAt({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 40.0, 160, 120));
  scene::Light key;
  key.name = "key";
  key.position = {2, 3, 4};
  s.lights.emplace_back(key);
  scene::Light sun;
  sun.name = "sun";
  sun.type = scene::LightType::Directional;
  s.lights.emplace_back(sun);
  s.surfaces.push_back({.name = "box", .source = std::make_shared<UnitBoxSurface>()});
  return s;
}

}  // namespace

TEST_SUITE("ui") {
  TEST_CASE("every panel builds for a few frames without a window") {
    test::NullImGui imgui;
    const scene::Scene scene = handMadeScene();
    ui::AppState state;
    state.exemplarFrames = {4, 9};
    state.selectedExemplar = 1;
    ui::clampToScene(scene, state);
    CHECK(state.frame == 3);
    auto preview = ui::computeFramePreview(scene, state.frame, 64, RunContext{.threads = 1});
    auto& image = preview.first;  // not bindings: lambdas capture them (clang 14)
    auto& summary = preview.second;
    REQUIRE(summary.channels.size() == 2);
    CHECK(summary.surfaceBounds.size() == 1);
    CHECK(summary.maxDensity == doctest::Approx(2.0));
    CHECK(image.width == 64);
    CHECK(image.height == 48);

    const ui::Layout layout = ui::computeLayout(ImGui::GetIO().DisplaySize);
    for (int i = 0; i < 4; ++i) {
      if (i == 2) ui::reportError(state, "Could not open the scene", "file 'x.json': unknown key '/volumes/0/gird'");
      imgui.frame([&] {
        ui::drawScenePanel(scene, state, &summary, layout.scene);
        ui::drawViewportPanel(scene, state,
                              {.densityTexture = reinterpret_cast<ImTextureID>(std::uintptr_t(1)),
                               .summary = &summary,
                               .busy = i % 2 == 0,
                               .error = i == 3 ? "frame 3: cannot read" : ""},
                              layout.viewport);
        ui::drawTimelinePanel(scene, state, layout.timeline);
        ui::drawErrorModal(state);
      });
    }
    CHECK(!state.errorMessage.empty());  // the modal stays up until dismissed

    const scene::Scene empty;
    ui::AppState emptyState;
    imgui.frame([&] {
      ui::drawScenePanel(empty, emptyState);
      ui::drawViewportPanel(empty, emptyState, {});
      ui::drawTimelinePanel(empty, emptyState);
    });
    CHECK(emptyState.frame == 1);
  }

  TEST_CASE("timeline functions step, jump and clamp the current frame") {
    const scene::Scene scene = handMadeScene();
    ui::AppState state;
    ui::clampToScene(scene, state);
    ui::stepFrame(scene, state, +1);
    CHECK(state.frame == 4);
    ui::stepFrame(scene, state, -5);
    CHECK(state.frame == 3);
    ui::jumpToEnd(scene, state);
    CHECK(state.frame == 12);
    ui::stepFrame(scene, state, +1);
    CHECK(state.frame == 12);
    state.playing = true;
    ui::jumpToStart(scene, state);
    CHECK(state.frame == 3);
    CHECK(!state.playing);
  }

  TEST_CASE("playback advances at fps x speed and wraps or stops at the end") {
    const scene::Scene scene = handMadeScene();  // 10 fps, frames 3..12
    ui::AppState state;
    ui::clampToScene(scene, state);
    CHECK(!ui::advancePlayback(scene, state, 1.0));  // not playing
    state.playing = true;
    CHECK(!ui::advancePlayback(scene, state, 0.05));
    CHECK(ui::advancePlayback(scene, state, 0.06));
    CHECK(state.frame == 4);
    CHECK(ui::advancePlayback(scene, state, 0.5));
    CHECK(state.frame == 9);
    CHECK(ui::advancePlayback(scene, state, 0.5));  // 9 + 5 = 14 wraps to 4
    CHECK(state.frame == 4);
    state.loop = false;
    state.playbackSpeed = 2.0f;
    CHECK(ui::advancePlayback(scene, state, 1.0));
    CHECK(state.frame == 12);
    CHECK(!state.playing);
  }

  TEST_CASE("dragging the timeline slider to its right end moves to the last frame") {
    test::NullImGui imgui;
    const scene::Scene scene = handMadeScene();
    ui::AppState state;
    ui::clampToScene(scene, state);
    const ui::Layout layout = ui::computeLayout(ImGui::GetIO().DisplaySize);
    imgui.frame([&] { ui::drawTimelinePanel(scene, state, layout.timeline); });
    const ImGuiWindow* window = ImGui::FindWindowByName("Timeline");
    REQUIRE(window != nullptr);
    const ImVec2 target(window->Pos.x + window->Size.x - ImGui::GetStyle().WindowPadding.x - 2.0f,
                        window->DC.CursorMaxPos.y - ImGui::GetFrameHeight() * 0.5f);
    ImGuiIO& io = ImGui::GetIO();
    io.MousePos = target;
    bool changed = false;
    for (int i = 0; i < 3; ++i) {
      io.MouseDown[0] = i < 2;
      imgui.frame([&] { changed |= ui::drawTimelinePanel(scene, state, layout.timeline); });
    }
    CHECK(changed);
    CHECK(state.frame == 12);
  }

  TEST_CASE("the max-density projection sees the cube where the camera sees it") {
    const scene::Scene scene = handMadeScene();
    const scene::Camera camera = scene.camera.at(3);
    const scene::DenseGrid cube = cubeGrid(8, 0.25, 2.0f);  // world [-1, 1]^3
    const Image image = ui::maxDensityProjection(cube, camera, 80, RunContext{.threads = 1});
    REQUIRE(image.width == 80);
    REQUIRE(image.height == 60);
    CHECK(image.at(40, 30, 0) == doctest::Approx(2.0f));
    CHECK(image.at(1, 1, 0) == 0.0f);
    CHECK(image.at(78, 58, 0) == 0.0f);
    // The cube's front face (z = 1, distance 4) spans tan⁻¹(1/4) either side of the axis.
    const double tanHalf = camera.tanHalfExtent().x;
    const double halfWidthPx = 0.25 / tanHalf * 40.0;
    CHECK(image.at(int(40 + halfWidthPx * 0.8), 30, 0) == doctest::Approx(2.0f));
    CHECK(image.at(int(40 + halfWidthPx * 1.7), 30, 0) == 0.0f);
  }

  TEST_CASE("box edges project through the camera and clip at the near plane") {
    const scene::Camera camera = scene::Camera::lookAt({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 40.0, 160, 120);
    scene::Box3 box;
    box.extend({-1, -1, -1});
    box.extend({1, 1, 1});
    const auto edges = ui::projectBoxEdges(box, camera);
    REQUIRE(edges.size() == 12);
    glm::dvec2 lo(1e9), hi(-1e9);
    for (const ui::Segment2& s : edges)
      for (const glm::dvec2& p : {s.a, s.b}) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
      }
    // The front face (distance 4) is the silhouette, centred on the image.
    const double halfWidthPx = 0.25 / camera.tanHalfExtent().x * 80.0;
    CHECK(lo.x == doctest::Approx(80.0 - halfWidthPx));
    CHECK(hi.x == doctest::Approx(80.0 + halfWidthPx));
    CHECK(lo.y + hi.y == doctest::Approx(120.0));
    CHECK(hi.x - lo.x ==
          doctest::Approx((hi.y - lo.y) * camera.tanHalfExtent().y / camera.tanHalfExtent().x * 160.0 / 120.0));
    scene::Box3 straddling;
    straddling.extend({-1, -1, 4});
    straddling.extend({1, 1, 7});  // the camera at z = 5 sits inside
    const auto clipped = ui::projectBoxEdges(straddling, camera);
    CHECK(clipped.size() == 8);  // 4 edges wholly behind the camera are dropped
    CHECK(ui::projectBoxEdges(scene::Box3{}, camera).empty());
  }
}

}  // namespace plume
