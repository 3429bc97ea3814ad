#include "ui/style_panels.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <imgui.h>

namespace plume::ui {
namespace {

ImVec4 stateColor(LoopState s) {
  switch (s) {
    case LoopState::Idle: return {0.55f, 0.85f, 0.55f, 1.0f};
    case LoopState::Failed: return {1.0f, 0.45f, 0.4f, 1.0f};
    default: return {1.0f, 0.8f, 0.35f, 1.0f};
  }
}

/// One attribute of the inspector: held-out error, then the chosen features by importance.
void attributeRow(const char* name, const learn::AttributeSelection& a) {
  const double gain = a.baselineError > 0.0 ? 1.0 - a.error / a.baselineError : 0.0;
  const std::string header =
      fmt::format("{}: {} feature{}###{}", name, a.chosen.size(), a.chosen.size() == 1 ? "" : "s", name);
  if (!ImGui::TreeNode(header.c_str())) return;
  ImGui::TextWrapped("held-out error %.4g, %.0f%% %s the constant model's (%.4g)", a.error, 100.0 * std::abs(gain),
                     gain >= 0.0 ? "below" : "above", a.baselineError);
  if (!a.note.empty()) ImGui::TextWrapped("%s", a.note.c_str());
  if (a.chosen.empty()) ImGui::TextDisabled("no feature: the constant model is best");
  for (const std::string& c : a.chosen) {
    const auto it = std::find_if(a.importance.begin(), a.importance.end(), [&](const auto& f) { return f.name == c; });
    ImGui::BulletText("%s", c.c_str());
    if (it != a.importance.end()) {
      ImGui::SameLine();
      ImGui::TextDisabled("importance %.3g", it->importance);
    }
  }
  ImGui::TreePop();
}

}  // namespace

const char* previewModeName(PreviewMode mode) {
  switch (mode) {
    case PreviewMode::Off: return "off";
    case PreviewMode::Painted: return "painted";
    case PreviewMode::SideBySide: return "side by side";
  }
  return "?";
}

void drawStylePanel(const StylePanelModel& m, EditorState& ed, std::vector<Action>& actions, const PanelRect& rect) {
  placeWindow(rect);
  if (!ImGui::Begin("Style", nullptr, kTiledWindow)) {
    ImGui::End();
    return;
  }
  int mode = int(ed.preview);
  ImGui::TextUnformatted("Preview (P)");
  ImGui::RadioButton("off", &mode, int(PreviewMode::Off));
  ImGui::SameLine();
  ImGui::RadioButton("painted", &mode, int(PreviewMode::Painted));
  ImGui::SameLine();
  ImGui::RadioButton("side by side", &mode, int(PreviewMode::SideBySide));
  ed.preview = PreviewMode(mode);
  if (!m.projectOpen) {
    ImGui::End();
    return;
  }
  ImGui::TextColored(stateColor(m.state), "%s", loopStateName(m.state));
  if (m.trained) {
    ImGui::SameLine();
    ImGui::TextDisabled("| trained on %zu exemplar%s in %.2f s (%s)", m.trained->frames.size(),
                        m.trained->frames.size() == 1 ? "" : "s", m.trained->seconds,
                        m.trained->selected ? "features selected" : "selection reused");
  }
  if (!m.error.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, stateColor(LoopState::Failed));
    ImGui::TextWrapped("%s", m.error.c_str());
    ImGui::PopStyleColor();
  }
  if (ImGui::Button("Select features again")) actions.push_back({ActionKind::SelectFeatures});
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("retrain choosing the features anew (edits reuse the last choice while the painted exemplars "
                      "stay the same)");
  if (m.trained && m.trained->style) {
    const learn::FeatureSelection& s = m.trained->style->selection;
    ImGui::Separator();
    ImGui::TextUnformatted("Model (held-out error per attribute)");
    attributeRow("colour", s.color);
    attributeRow("width", s.width);
    attributeRow("length", s.length);
    attributeRow("orientation", s.orientation);
    for (const std::string& w : m.trained->warnings) ImGui::TextColored(stateColor(LoopState::Waiting), "%s", w.c_str());
  } else if (m.state == LoopState::Idle) {
    ImGui::TextWrapped("Paint a colour layer and draw strokes on an exemplar: the style trains as you paint.");
  }
  ImGui::End();
}

}  // namespace plume::ui
