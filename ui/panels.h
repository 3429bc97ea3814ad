#pragma once
/// The app's panels: free functions that build one Dear ImGui window each from core state and
/// AppState. They own nothing and keep nothing between frames; each returns true when it
/// changed AppState. They need an ImGui frame in progress (ImGui::NewFrame) and no GL, so a
/// window-less ImGui context can build them in tests.
#include <array>
#include <cstdio>
#include <string>
#include <optional>
#include <vector>

#include <imgui.h>

#include "scene/scene.h"
#include "ui/app_state.h"
#include "ui/density_preview.h"

namespace plume::ui {

/// Where a panel goes on screen (pixels, top-left origin).
struct PanelRect {
  ImVec2 pos{0, 0};
  ImVec2 size{400, 300};
};

/// Flags of the app's tiled windows (placed by the layout, never moved by the user).
inline constexpr ImGuiWindowFlags kTiledWindow = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                                 ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoBringToFrontOnFocus;
/// Places the next window at `rect`.
inline void placeWindow(const PanelRect& rect) {
  ImGui::SetNextWindowPos(rect.pos, ImGuiCond_Always);
  ImGui::SetNextWindowSize(rect.size, ImGuiCond_Always);
}

/// The UI's scale relative to the 13 px default font (2 on a HiDPI monitor); 1 without a context.
inline float uiScale() {
  const float size = ImGui::GetCurrentContext() ? ImGui::GetFontSize() : 0.0f;
  return size > 0.0f ? size / 13.0f : 1.0f;
}

/// The last item's tooltip, shown while it is hovered.
inline void tooltip(const char* text) {
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", text);
}

/// A text field over a std::string (ImGui 1.86 has no std::string overload without misc/).
/// Returns what ImGui::InputText returns with `flags` (by default: Enter was pressed).
inline bool inputString(const char* label, std::string& value,
                        ImGuiInputTextFlags flags = ImGuiInputTextFlags_EnterReturnsTrue) {
  char buffer[2048];
  std::snprintf(buffer, sizeof buffer, "%s", value.c_str());
  const bool result = ImGui::InputText(label, buffer, sizeof buffer, flags);
  value = buffer;
  return result;
}

/// The tiled layout of the main window: scene panel left, viewport right of it, timeline below.
struct Layout {
  PanelRect scene, viewport, timeline;
};
/// Splits a display of `displaySize` pixels into the three panels.
Layout computeLayout(ImVec2 displaySize);

/// Frame range, fps, medium and grids (channels of scene.volume; ranges from `summary` when it
/// is of the current frame), the camera at the current frame, lights and surfaces.
bool drawScenePanel(const scene::Scene& scene, AppState& state, const FrameSummary* summary = nullptr,
                    const PanelRect& rect = {});

/// Frame slider, step / jump buttons, play/pause, loop and speed.
bool drawTimelinePanel(const scene::Scene& scene, AppState& state, const PanelRect& rect = {});

/// What the viewport shows besides the scene itself.
struct ViewportView {
  ImTextureID densityTexture = nullptr;   ///< preview of summary->frame; null: none yet
  const FrameSummary* summary = nullptr;  ///< of the shown preview
  bool busy = false;                      ///< a newer preview is being computed
  std::string error;                      ///< last preview failure
};

/// The scene through its camera at the current frame: the max-density preview image, the
/// volume's world bounding box and the surfaces' boxes as projected wireframes.
bool drawViewportPanel(const scene::Scene& scene, AppState& state, const ViewportView& view,
                       const PanelRect& rect = {});

/// The modal showing state.errorMessage while it is non-empty; dismissing clears it.
bool drawErrorModal(AppState& state);

/// A 2D line segment in camera pixel coordinates (top-left origin, +y down).
struct Segment2 {
  glm::dvec2 a, b;
};

/// The 12 edges of `box` projected through `camera` (Camera::project), in camera pixels.
/// Edges are clipped against the camera's near plane; edges wholly behind it are dropped.
std::vector<Segment2> projectBoxEdges(const scene::Box3& box, const scene::Camera& camera);

}  // namespace plume::ui
