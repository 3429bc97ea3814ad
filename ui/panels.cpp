#include "ui/panels.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <fmt/format.h>

namespace plume::ui {
namespace {

void text(const std::string& s) {
  ImGui::TextUnformatted(s.c_str());
}

std::string vec3Text(const glm::dvec3& v, int digits = 3) {
  return fmt::format("({:.{}f}, {:.{}f}, {:.{}f})", v.x, digits, v.y, digits, v.z, digits);
}

const char* lightTypeName(scene::LightType type) {
  switch (type) {
    case scene::LightType::Point: return "point";
    case scene::LightType::Directional: return "directional";
    case scene::LightType::Ambient: return "ambient";
  }
  return "?";
}

const char* emissionName(scene::Medium::Emission emission) {
  switch (emission) {
    case scene::Medium::Emission::None: return "none";
    case scene::Medium::Emission::Planck: return "Planck blackbody";
    case scene::Medium::Emission::CyclesBlackbody: return "Cycles blackbody";
  }
  return "?";
}

ImU32 toColor(const glm::dvec3& linear, float alpha = 1.0f) {
  auto c = [](double v) { return float(std::clamp(v, 0.0, 1.0)); };
  return ImGui::GetColorU32(ImVec4(c(linear.r), c(linear.g), c(linear.b), alpha));
}

/// A two-column key/value row in the current table.
void row(const char* key, const std::string& value) {
  ImGui::TableNextRow();
  ImGui::TableSetColumnIndex(0);
  ImGui::TextUnformatted(key);
  ImGui::TableSetColumnIndex(1);
  ImGui::TextWrapped("%s", value.c_str());
}

bool beginKeyValueTable(const char* id) {
  if (!ImGui::BeginTable(id, 2, ImGuiTableFlags_SizingStretchProp | ImGuiTableFlags_RowBg)) return false;
  ImGui::TableSetupColumn("key", ImGuiTableColumnFlags_WidthFixed, 90.0f);
  ImGui::TableSetupColumn("value", ImGuiTableColumnFlags_WidthStretch);
  return true;
}

}  // namespace

Layout computeLayout(ImVec2 displaySize) {
  const float w = std::max(displaySize.x, 320.0f), h = std::max(displaySize.y, 240.0f);
  const float sideWidth = std::clamp(w * 0.3f, 260.0f, 420.0f);
  const float timelineHeight = 96.0f;
  Layout layout;
  layout.scene = {{0, 0}, {sideWidth, h - timelineHeight}};
  layout.viewport = {{sideWidth, 0}, {w - sideWidth, h - timelineHeight}};
  layout.timeline = {{0, h - timelineHeight}, {w, timelineHeight}};
  return layout;
}

// === Scene panel

bool drawScenePanel(const scene::Scene& scene, AppState& state, const FrameSummary* summary, const PanelRect& rect) {
  bool changed = false;
  placeWindow(rect);
  if (!ImGui::Begin("Scene", nullptr, kTiledWindow)) {
    ImGui::End();
    return false;
  }
  text(scene.name.empty() ? std::string("(unnamed scene)") : scene.name);
  if (!scene.origin.empty()) ImGui::TextDisabled("%s", scene.origin.c_str());
  ImGui::Separator();

  if (ImGui::CollapsingHeader("Frames", ImGuiTreeNodeFlags_DefaultOpen) && beginKeyValueTable("frames")) {
    row("range", fmt::format("{} - {} ({} frames)", scene.frameStart, scene.frameEnd, scene.frameCount()));
    row("rate", fmt::format("{:g} fps ({:.2f} s)", scene.fps, scene.fps > 0 ? scene.frameCount() / scene.fps : 0.0));
    row("current", fmt::format("{}", state.frame));
    ImGui::EndTable();
  }

  if (ImGui::CollapsingHeader("Medium", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (!scene.volume) {
      ImGui::TextDisabled("no medium");
    } else {
      ImGui::TextWrapped("%s", scene.volume->describe().c_str());
      if (beginKeyValueTable("medium")) {
        row("extinction", fmt::format("{:g} x density / unit", scene.extinctionScale));
        row("albedo", vec3Text(scene.medium.albedo, 2));
        row("phase g", scene.medium.gBlend > 0 ? fmt::format("{:g} / {:g} (blend {:g})", scene.medium.g1,
                                                             scene.medium.g2, scene.medium.gBlend)
                                               : fmt::format("{:g}", scene.medium.g1));
        row("emission", emissionName(scene.medium.emission));
        ImGui::EndTable();
      }
      const bool current = summary && summary->frame == state.frame;
      if (ImGui::BeginTable(
              "grids", 3, ImGuiTableFlags_SizingStretchProp | ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerH)) {
        ImGui::TableSetupColumn("grid");
        ImGui::TableSetupColumn("cells");
        ImGui::TableSetupColumn("range");
        ImGui::TableHeadersRow();
        for (const std::string& name : scene.volume->channels()) {
          ImGui::TableNextRow();
          ImGui::TableSetColumnIndex(0);
          text(name);
          const ChannelSummary* c = nullptr;
          if (current)
            for (const ChannelSummary& s : summary->channels)
              if (s.name == name) c = &s;
          ImGui::TableSetColumnIndex(1);
          text(c ? fmt::format("{}x{}x{}", c->dims.x, c->dims.y, c->dims.z) : std::string("..."));
          ImGui::TableSetColumnIndex(2);
          text(c ? fmt::format("{:.3g} .. {:.3g}", c->min, c->max) : std::string("..."));
        }
        ImGui::EndTable();
      }
      if (current && !summary->volumeBounds.empty())
        ImGui::TextWrapped("bounds %s - %s", vec3Text(summary->volumeBounds.lo, 2).c_str(),
                           vec3Text(summary->volumeBounds.hi, 2).c_str());
    }
  }

  if (ImGui::CollapsingHeader("Camera", ImGuiTreeNodeFlags_DefaultOpen) && beginKeyValueTable("camera")) {
    const scene::Camera cam = scene.camera.at(state.frame);
    row("position", vec3Text(cam.position()));
    row("forward", vec3Text(cam.forward()));
    row("fov", fmt::format("{:.2f} deg", cam.fovDeg));
    row("image", fmt::format("{} x {} px", cam.width, cam.height));
    row("track", scene.camera.animated() ? "animated" : "fixed");
    ImGui::EndTable();
  }

  const std::string lightsHeader = fmt::format("Lights ({})###lights", scene.lights.size());
  if (ImGui::CollapsingHeader(lightsHeader.c_str(), ImGuiTreeNodeFlags_DefaultOpen)) {
    if (scene.lights.empty()) ImGui::TextDisabled("no lights");
    for (std::size_t i = 0; i < scene.lights.size(); ++i) {
      const scene::Light light = scene.lights[i].at(state.frame);
      ImGui::ColorButton(fmt::format("##light{}", i).c_str(),
                         ImVec4(float(std::min(light.color.r, 1.0)), float(std::min(light.color.g, 1.0)),
                                float(std::min(light.color.b, 1.0)), 1.0f),
                         ImGuiColorEditFlags_NoTooltip, ImVec2(12, 12));
      ImGui::SameLine();
      std::string where;
      if (light.type == scene::LightType::Point) where = " at " + vec3Text(light.position, 2);
      if (light.type == scene::LightType::Directional) where = " along " + vec3Text(light.direction, 2);
      ImGui::TextWrapped("%s: %s x%g%s%s", light.name.empty() ? "light" : light.name.c_str(), lightTypeName(light.type),
                         light.intensity, where.c_str(), scene.lights[i].animated() ? " (animated)" : "");
    }
  }

  const std::string surfacesHeader = fmt::format("Surfaces ({})###surfaces", scene.surfaces.size());
  if (ImGui::CollapsingHeader(surfacesHeader.c_str(), ImGuiTreeNodeFlags_DefaultOpen)) {
    if (scene.surfaces.empty()) ImGui::TextDisabled("no surfaces");
    for (const scene::Surface& s : scene.surfaces) {
      ImGui::BulletText("%s (id %d)%s", s.name.c_str(), s.objectId,
                        s.source && s.source->animated() ? ", animated" : "");
      if (s.source) ImGui::TextDisabled("  %s", s.source->describe().c_str());
    }
  }

  const std::string exemplarHeader = fmt::format("Exemplars ({})###exemplars", state.exemplarFrames.size());
  if (ImGui::CollapsingHeader(exemplarHeader.c_str(), ImGuiTreeNodeFlags_DefaultOpen)) {
    if (state.exemplarFrames.empty()) ImGui::TextDisabled("none chosen yet");
    for (std::size_t i = 0; i < state.exemplarFrames.size(); ++i) {
      const std::string label = fmt::format("frame {}", state.exemplarFrames[i]);
      if (ImGui::Selectable(label.c_str(), state.selectedExemplar == int(i))) {
        state.selectedExemplar = int(i);
        state.frame = state.exemplarFrames[i];
        state.playing = false;
        clampToScene(scene, state);
        changed = true;
      }
    }
  }
  ImGui::End();
  return changed;
}

// === Timeline

bool drawTimelinePanel(const scene::Scene& scene, AppState& state, const PanelRect& rect) {
  const int before = state.frame;
  const bool wasPlaying = state.playing;
  placeWindow(rect);
  if (!ImGui::Begin("Timeline", nullptr, kTiledWindow)) {
    ImGui::End();
    return false;
  }
  if (ImGui::Button("|<")) jumpToStart(scene, state);
  tooltip("the first frame");
  ImGui::SameLine();
  if (ImGui::Button("<")) stepFrame(scene, state, -1);
  tooltip("the previous frame (Left arrow)");
  ImGui::SameLine();
  if (ImGui::Button(state.playing ? "Pause" : "Play", ImVec2(56 * uiScale(), 0))) {
    state.playing = !state.playing;
    state.playbackClock = 0.0;
  }
  tooltip("play the shot at its frame rate, or pause");
  ImGui::SameLine();
  if (ImGui::Button(">")) stepFrame(scene, state, +1);
  tooltip("the next frame (Right arrow)");
  ImGui::SameLine();
  if (ImGui::Button(">|")) jumpToEnd(scene, state);
  tooltip("the last frame");
  ImGui::SameLine();
  ImGui::Checkbox("loop", &state.loop);
  tooltip("play from the start again after the last frame");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(120 * uiScale());
  ImGui::SliderFloat("speed", &state.playbackSpeed, 0.1f, 4.0f, "%.2fx", ImGuiSliderFlags_AlwaysClamp);
  tooltip("playback speed relative to the shot's frame rate");
  ImGui::SameLine();
  const double seconds = scene.fps > 0 ? (state.frame - scene.frameStart) / scene.fps : 0.0;
  ImGui::Text("t = %.2f s", seconds);
  if (!state.status.empty()) {
    ImGui::SameLine();
    ImGui::TextDisabled("| %s", state.status.c_str());
  }

  ImGui::SetNextItemWidth(-1);
  int frame = state.frame;
  const int last = std::max(scene.frameStart, scene.frameEnd);
  const bool scrubbed =
      ImGui::SliderInt("##frame", &frame, scene.frameStart, last, "frame %d", ImGuiSliderFlags_AlwaysClamp);
  tooltip("drag to scrub the shot; the marks are the exemplar frames");
  if (scrubbed) {
    state.frame = frame;
    state.playing = false;
    clampToScene(scene, state);
  }
  if (!state.exemplarFrames.empty() && last > scene.frameStart) {
    const ImVec2 lo = ImGui::GetItemRectMin(), hi = ImGui::GetItemRectMax();
    ImDrawList* draw = ImGui::GetWindowDrawList();
    const float grab = ImGui::GetStyle().GrabMinSize;
    for (int f : state.exemplarFrames) {
      const float u = float(f - scene.frameStart) / float(last - scene.frameStart);
      const float x = lo.x + grab * 0.5f + u * (hi.x - lo.x - grab);
      draw->AddTriangleFilled(ImVec2(x - 4, hi.y + 6), ImVec2(x + 4, hi.y + 6), ImVec2(x, hi.y + 1),
                              IM_COL32(255, 190, 60, 255));
    }
    if (!state.frameStates.empty()) {  // the painted timeline: a cell per frame under the slider
      const float cell = (hi.x - lo.x - grab) / float(std::max(1, last - scene.frameStart));
      static const ImU32 kColors[] = {0, IM_COL32(70, 130, 210, 255), IM_COL32(90, 190, 110, 255),
                                      IM_COL32(220, 150, 60, 255)};
      for (std::size_t i = 0; i < state.frameStates.size(); ++i) {
        const std::uint8_t st = state.frameStates[i];
        if (st == 0 || st > 3) continue;
        const float x = lo.x + grab * 0.5f + float(i) * cell;
        draw->AddRectFilled(ImVec2(x - 0.5f * cell, hi.y + 8), ImVec2(x + 0.5f * cell, hi.y + 12), kColors[st]);
      }
    }
    if (state.validationFrame) {  // the validation frame: a hollow cyan marker
      const float u = float(*state.validationFrame - scene.frameStart) / float(last - scene.frameStart);
      const float x = lo.x + grab * 0.5f + u * (hi.x - lo.x - grab);
      draw->AddTriangle(ImVec2(x - 4, hi.y + 6), ImVec2(x + 4, hi.y + 6), ImVec2(x, hi.y + 1),
                        IM_COL32(90, 210, 230, 255), 1.5f);
    }
  }
  ImGui::End();
  return state.frame != before || state.playing != wasPlaying;
}

// === Viewport

std::vector<Segment2> projectBoxEdges(const scene::Box3& box, const scene::Camera& camera) {
  std::vector<Segment2> out;
  if (box.empty()) return out;
  std::array<glm::dvec3, 8> corners;
  for (int i = 0; i < 8; ++i)
    corners[std::size_t(i)] = {(i & 1) ? box.hi.x : box.lo.x, (i & 2) ? box.hi.y : box.lo.y,
                               (i & 4) ? box.hi.z : box.lo.z};
  const glm::dmat4 toCamera = camera.worldToCamera();
  const double nearDepth = std::max(camera.clipNear, 1e-9);
  auto depth = [&](const glm::dvec3& p) { return -(toCamera * glm::dvec4(p, 1.0)).z; };
  for (int i = 0; i < 8; ++i)
    for (int axis = 1; axis < 8; axis <<= 1) {
      if (i & axis) continue;
      glm::dvec3 a = corners[std::size_t(i)], b = corners[std::size_t(i | axis)];
      const double da = depth(a), db = depth(b);
      if (da < nearDepth && db < nearDepth) continue;
      if (da < nearDepth) a = a + (b - a) * ((nearDepth - da) / (db - da));
      if (db < nearDepth) b = b + (a - b) * ((nearDepth - db) / (da - db));
      const auto pa = camera.project(a), pb = camera.project(b);
      if (pa && pb) out.push_back({glm::dvec2(*pa), glm::dvec2(*pb)});
    }
  return out;
}

bool drawViewportPanel(const scene::Scene& scene, AppState& state, const ViewportView& view, const PanelRect& rect) {
  bool changed = false;
  placeWindow(rect);
  if (!ImGui::Begin("Viewport", nullptr, kTiledWindow)) {
    ImGui::End();
    return false;
  }
  changed |= ImGui::Checkbox("max density", &state.showDensity);
  tooltip("the density's maximum along each ray, as a grey image");
  ImGui::SameLine();
  changed |= ImGui::Checkbox("bounds", &state.showBounds);
  tooltip("the grids' and the domain's boxes");
  ImGui::SameLine();
  if (view.summary && !scene.hasMedium())
    ImGui::TextDisabled("frame %d, no medium%s", view.summary->frame, view.busy ? ", updating..." : "");
  else if (view.summary)
    ImGui::TextDisabled("preview of frame %d, max density %.3g%s", view.summary->frame, view.summary->maxDensity,
                        view.busy ? ", updating..." : "");
  else
    ImGui::TextDisabled("%s", view.busy ? "computing preview..." : "no preview");
  if (!view.error.empty()) ImGui::TextColored(ImVec4(1.0f, 0.45f, 0.35f, 1.0f), "%s", view.error.c_str());

  const scene::Camera camera = scene.camera.at(state.frame);
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const double aspect = double(std::max(camera.width, 1)) / double(std::max(camera.height, 1));
  float w = std::max(avail.x, 1.0f), h = std::max(avail.y, 1.0f);
  if (w / h > aspect)
    w = float(h * aspect);
  else
    h = float(w / aspect);
  const ImVec2 p0(origin.x + (avail.x - w) * 0.5f, origin.y + (avail.y - h) * 0.5f);
  const ImVec2 p1(p0.x + w, p0.y + h);
  ImGui::InvisibleButton("##viewport_canvas", ImVec2(std::max(avail.x, 1.0f), std::max(avail.y, 1.0f)));

  ImDrawList* draw = ImGui::GetWindowDrawList();
  draw->PushClipRect(p0, p1, true);
  draw->AddRectFilled(p0, p1, toColor(scene.background));
  if (state.showDensity && view.densityTexture) draw->AddImage(view.densityTexture, p0, p1);
  auto toScreen = [&](const glm::dvec2& px) {
    return ImVec2(p0.x + float(px.x / camera.width) * w, p0.y + float(px.y / camera.height) * h);
  };
  if (state.showBounds && view.summary) {
    auto drawBox = [&](const scene::Box3& box, ImU32 color) {
      for (const Segment2& s : projectBoxEdges(box, camera)) draw->AddLine(toScreen(s.a), toScreen(s.b), color, 1.5f);
    };
    drawBox(view.summary->volumeBounds, IM_COL32(90, 200, 255, 255));
    for (const scene::Box3& box : view.summary->surfaceBounds) drawBox(box, IM_COL32(120, 230, 120, 255));
  }
  draw->PopClipRect();
  draw->AddRect(p0, p1, IM_COL32(110, 110, 120, 255));
  const std::string label = fmt::format("frame {}  |  camera fov {:.1f} deg", state.frame, camera.fovDeg);
  const ImVec2 labelSize = ImGui::CalcTextSize(label.c_str());
  draw->AddRectFilled(ImVec2(p0.x + 1, p0.y + 1), ImVec2(p0.x + labelSize.x + 11, p0.y + labelSize.y + 7),
                      IM_COL32(0, 0, 0, 170));
  draw->AddText(ImVec2(p0.x + 6, p0.y + 4), IM_COL32(230, 230, 230, 255), label.c_str());
  ImGui::End();
  return changed;
}

// === Error modal

bool drawErrorModal(AppState& state) {
  if (state.errorMessage.empty()) return false;
  const std::string id = fmt::format("{}###plume_error", state.errorTitle.empty() ? "Error" : state.errorTitle);
  if (!ImGui::IsPopupOpen(id.c_str())) ImGui::OpenPopup(id.c_str());
  bool changed = false;
  const ImVec2 center(ImGui::GetIO().DisplaySize.x * 0.5f, ImGui::GetIO().DisplaySize.y * 0.5f);
  ImGui::SetNextWindowPos(center, ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSizeConstraints(ImVec2(320 * uiScale(), 0), ImVec2(720 * uiScale(), 480 * uiScale()));
  if (ImGui::BeginPopupModal(id.c_str(), nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::PushTextWrapPos(680.0f);
    ImGui::TextUnformatted(state.errorMessage.c_str());
    ImGui::PopTextWrapPos();
    ImGui::Separator();
    const bool ok = ImGui::Button("OK", ImVec2(120 * uiScale(), 0));
    tooltip("dismiss the message (Esc, Enter)");
    if (ok || ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape)) ||
        ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Enter))) {
      state.errorMessage.clear();
      state.errorTitle.clear();
      ImGui::CloseCurrentPopup();
      changed = true;
    }
    ImGui::EndPopup();
  }
  return changed;
}

}  // namespace plume::ui
