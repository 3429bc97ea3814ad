// The tools panel (declared in ui/editor_panels.h): the tools, the brush, colours and swatches,
// the current tool's options (eraser target, region labels, selection), the feature view, the
// layers, the history and the values under the cursor.
#include <algorithm>

#include <fmt/format.h>

#include "ui/editor_panels.h"

namespace plume::ui {
namespace {

ImVec4 vec4(glm::vec3 c) {
  return {c.r, c.g, c.b, 1.0f};
}
json::Json colorJson(glm::vec3 c) {
  return json::Json::array({c.r, c.g, c.b});
}

void layerRow(const char* name, LayerDisplay& layer, bool exists, const char* help) {
  ImGui::PushID(name);
  ImGui::Checkbox("##visible", &layer.visible);
  tooltip("show or hide the layer on the canvas");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(80 * uiScale());
  ImGui::SliderFloat("##opacity", &layer.opacity, 0.0f, 1.0f, "%.2f", ImGuiSliderFlags_AlwaysClamp);
  tooltip("layer opacity on the canvas (display only)");
  ImGui::SameLine();
  if (exists)
    ImGui::TextUnformatted(name);
  else
    ImGui::TextDisabled("%s (empty)", name);
  tooltip(help);
  ImGui::PopID();
}

const char* viewLabel(const std::string& name) {
  if (name == "intensity") return "intensity (colour)";
  if (name == "lab") return "L*a*b* (colour)";
  if (name == "model_colour") return "model: transferred colour";
  if (name == "model_width") return "model: stroke width";
  if (name == "model_length") return "model: stroke length";
  if (name == "model_orientation") return "model: orientation";
  return name.c_str();
}

const char* toolHelp(ToolKind k) {
  switch (k) {
    case ToolKind::Brush: return "paint the colour target (Alt: pick a colour)";
    case ToolKind::Mask: return "paint where the exemplar counts as medium; the eraser removes it";
    case ToolKind::Region: return "paint the current region label (exact colours, hard edge)";
    case ToolKind::Eraser: return "erase the layer chosen below (it follows the painting tool used last)";
    case ToolKind::Stroke:
      return "drag a directed stroke: its width, length and orientation are the target; click selects";
    case ToolKind::Comb: return "drag across strokes to turn them along the drag (size: reach, opacity: strength)";
    case ToolKind::Select: return "click or drag a box to select strokes (Shift adds); drag a selected stroke to move";
    case ToolKind::Eyedropper: return "pick the colour under the cursor (the painted layer, else the intensity view)";
  }
  return "";
}

/// A tool's name short enough for two columns of the panel.
const char* shortName(ToolKind k) {
  switch (k) {
    case ToolKind::Brush: return "Brush";
    case ToolKind::Mask: return "Mask";
    case ToolKind::Region: return "Regions";
    case ToolKind::Eraser: return "Eraser";
    case ToolKind::Stroke: return "Stroke";
    case ToolKind::Comb: return "Comb";
    case ToolKind::Select: return "Select";
    case ToolKind::Eyedropper: return "Picker";
  }
  return "?";
}

/// The tools in two columns.
void toolButtons(EditorState& ed) {
  const float column = 0.5f * ImGui::GetContentRegionAvail().x;
  int i = 0;
  for (ToolKind k : kAllTools) {
    if (i++ % 2) ImGui::SameLine(column);
    const std::string label = fmt::format("{} ({})", shortName(k), toolShortcut(k));
    if (ImGui::RadioButton(label.c_str(), ed.tools.current == k) && !ed.tools.currentTool().active())
      ed.tools.choose(k);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s: %s", toolName(k), toolHelp(k));
  }
}

void brushSettings(EditorState& ed) {
  ImGui::SliderFloat("size", &ed.brush.size, 1.0f, 256.0f, "%.1f px", ImGuiSliderFlags_Logarithmic);
  tooltip("brush diameter in exemplar pixels; the stroke tool's width and the comb's reach ([ and ])");
  ImGui::SliderFloat("hardness", &ed.brush.hardness, 0.0f, 1.0f, "%.2f", ImGuiSliderFlags_AlwaysClamp);
  tooltip("fraction of the radius painted at full strength (colour and mask brushes)");
  ImGui::SliderFloat("opacity", &ed.brush.opacity, 0.0f, 1.0f, "%.2f", ImGuiSliderFlags_AlwaysClamp);
  tooltip("coverage at the brush's centre; the comb's strength");
}

/// Primary and secondary colours, and the project's swatches (click: use, right click: remove).
void colors(const ToolsModel& m, EditorState& ed, std::vector<Action>& actions) {
  ImGui::ColorEdit3("colour", &ed.brush.color.x, ImGuiColorEditFlags_NoInputs);
  tooltip("the primary colour (click to edit)");
  ImGui::SameLine();
  ImGui::ColorEdit3("##secondary", &ed.brush.secondary.x, ImGuiColorEditFlags_NoInputs);
  tooltip("the secondary colour");
  ImGui::SameLine();
  if (ImGui::SmallButton("X")) std::swap(ed.brush.color, ed.brush.secondary);
  tooltip("swap the primary and secondary colours (X)");
  if (!m.swatches) return;
  for (std::size_t i = 0; i < m.swatches->size(); ++i) {
    ImGui::PushID(int(i));
    if (i % 8 != 0) ImGui::SameLine();
    if (ImGui::ColorButton("##swatch", vec4((*m.swatches)[i]), ImGuiColorEditFlags_NoTooltip,
                           ImVec2(20 * uiScale(), 20 * uiScale())))
      ed.brush.color = (*m.swatches)[i];
    if (ImGui::IsItemClicked(ImGuiMouseButton_Right))
      actions.push_back({.kind = ActionKind::RemoveSwatch, .frame = int(i)});
    tooltip("swatch: click to paint with it, right click to remove it");
    ImGui::PopID();
  }
  if (!m.swatches->empty() && m.swatches->size() % 8 != 0) ImGui::SameLine();
  if (ImGui::Button("+##swatch", ImVec2(20 * uiScale(), 20 * uiScale())))
    actions.push_back({.kind = ActionKind::AddSwatch, .value = colorJson(ed.brush.color)});
  tooltip("keep the primary colour as a swatch (saved with the project)");
}

/// The region labels: click a row to paint it, edit its colour (repaints its pixels) and name.
void labelList(const ToolsModel& m, EditorState& ed, std::vector<Action>& actions) {
  const auto& labels = *m.labels;
  ed.labelNames.resize(labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    ImGui::PushID(int(i));
    glm::vec3 c = labels[i].color;
    if (ImGui::RadioButton("##current", ed.currentLabel == int(i))) ed.currentLabel = int(i);
    tooltip("paint this label");
    ImGui::SameLine();
    ImGui::ColorEdit3("##color", &c.x, ImGuiColorEditFlags_NoInputs);
    if (ImGui::IsItemDeactivatedAfterEdit())
      actions.push_back({.kind = ActionKind::RecolorLabel, .frame = int(i), .value = colorJson(c)});
    tooltip("the label's colour: changing it repaints its pixels in every exemplar");
    ImGui::SameLine();
    if (ed.editingLabel != int(i)) ed.labelNames[i] = labels[i].name;
    ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x - 28 * uiScale());
    inputString("##name", ed.labelNames[i], 0);
    if (ImGui::IsItemActive()) ed.editingLabel = int(i);
    if (ImGui::IsItemDeactivated()) {
      ed.editingLabel = -1;
      if (ed.labelNames[i] != labels[i].name && !ed.labelNames[i].empty())
        actions.push_back({.kind = ActionKind::RenameLabel, .path = ed.labelNames[i], .frame = int(i)});
    }
    tooltip("the label's name");
    ImGui::SameLine();
    if (ImGui::SmallButton("x")) actions.push_back({.kind = ActionKind::RemoveLabel, .frame = int(i)});
    tooltip("remove the label and clear its pixels in every exemplar (undoable)");
    ImGui::PopID();
  }
  if (ImGui::Button("Add a label")) actions.push_back({ActionKind::AddLabel});
  tooltip("a new region label in a colour no other label has");
}

/// What the current tool needs besides the brush.
void toolOptions(const ToolsModel& m, EditorState& ed, std::vector<Action>& actions) {
  const ToolKind k = ed.tools.current;
  if (k == ToolKind::Eraser) {
    int t = int(ed.tools.eraseTarget);
    const char* targets[] = {"colour layer", "mask", "region labels", "strokes"};
    ImGui::SetNextItemWidth(-1);
    if (ImGui::Combo("##erase", &t, targets, 4) && !ed.tools.currentTool().active())
      ed.tools.eraseTarget = EraseTarget(t);
    tooltip("what the eraser erases");
  }
  if (k == ToolKind::Region && m.labels) labelList(m, ed, actions);
  if (k == ToolKind::Mask)
    ImGui::TextDisabled(m.hasMask ? "painted: medium; erased: not medium" : "no mask yet: all is medium");
  if (k == ToolKind::Stroke || k == ToolKind::Select || k == ToolKind::Comb) {
    ImGui::TextDisabled("%zu stroke%s, %zu selected", m.strokes, m.strokes == 1 ? "" : "s", ed.selection.size());
    ImGui::BeginDisabled(m.strokes == 0);
    ImGui::SameLine();
    if (ImGui::SmallButton(ed.selection.empty() ? "delete last" : "delete"))
      actions.push_back({ActionKind::DeleteStroke});
    tooltip("delete the selected strokes, or the last one (Del)");
    ImGui::EndDisabled();
  }
  if ((k == ToolKind::Select || k == ToolKind::Stroke) && !ed.selection.empty()) {
    if (!ImGui::IsAnyItemActive()) ed.selectionWidthInput = m.selectionWidth;
    ImGui::SliderFloat("width", &ed.selectionWidthInput, 1.0f, 256.0f, "%.1f px", ImGuiSliderFlags_Logarithmic);
    if (ImGui::IsItemDeactivatedAfterEdit())
      actions.push_back({.kind = ActionKind::SetSelectionWidth, .value = ed.selectionWidthInput});
    tooltip("the selected strokes' width in exemplar pixels (Alt+[ and Alt+])");
  }
}

void viewSection(const ToolsModel& m, EditorState& ed) {
  ImGui::TextUnformatted("Feature view");
  ImGui::SetNextItemWidth(-1);
  if (ImGui::BeginCombo("##view", viewLabel(ed.view))) {
    for (const std::string& v : m.views)
      if (ImGui::Selectable(viewLabel(v), v == ed.view)) ed.view = v;
    ImGui::EndCombo();
  }
  tooltip("the feature channel shown under the layers");
  int basis = int(ed.basisDisplay);
  ImGui::RadioButton("line integral", &basis, int(BasisDisplay::Lic));
  tooltip("basis fields as a line-integral texture");
  ImGui::SameLine();
  ImGui::RadioButton("arrows", &basis, int(BasisDisplay::Arrows));
  tooltip("basis fields as arrows");
  ed.basisDisplay = BasisDisplay(basis);
}

void layersSection(const ToolsModel& m, EditorState& ed, std::vector<Action>& actions) {
  ImGui::TextUnformatted("Layers");
  layerRow("strokes", ed.strokeLayer, m.strokes > 0, "the annotation strokes: width, length and orientation");
  layerRow("mask", ed.maskLayer, m.hasMask, "where the exemplar counts as medium (dark: not medium)");
  layerRow("regions", ed.regionLayer, m.hasRegions, "the region labels, one colour each");
  layerRow("colour", ed.colorLayer, m.hasColor, "the painted colour layer");
  layerRow("feature view", ed.featureLayer, !m.views.empty(), "the feature channel under the layers");
  ImGui::BeginDisabled(!m.exemplar);
  if (ImGui::Button("Start from the render", ImVec2(-1, 0)))
    actions.push_back({.kind = ActionKind::StartFromRender, .frame = m.frame});
  ImGui::EndDisabled();
  tooltip(
      "make this exemplar's colour layer, mask and strokes from the frame's own features, to repaint "
      "(asks before replacing what is painted; undoable)");
}

void historySection(const ToolsModel& m) {
  if (!m.history) return;
  ImGui::Text("History: %zu undo, %zu redo", m.history->undoSteps(), m.history->redoSteps());
  ImGui::TextDisabled("%.1f of %.0f MB", double(m.history->bytes()) / 1048576.0,
                      double(m.history->budget()) / 1048576.0);
  if (m.history->droppedSteps() > 0)
    ImGui::TextColored(ImVec4(1.0f, 0.75f, 0.3f, 1.0f), "%zu oldest step%s dropped (undo memory full)",
                       m.history->droppedSteps(), m.history->droppedSteps() == 1 ? "" : "s");
}

void cursorValues(const ToolsModel& m) {
  if (!ImGui::CollapsingHeader("Under the cursor", ImGuiTreeNodeFlags_DefaultOpen)) return;
  if (m.values.empty()) ImGui::TextDisabled("move over the exemplar");
  if (m.values.empty() || !ImGui::BeginTable("values", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingStretchProp))
    return;
  for (const auto& [name, value] : m.values) {
    ImGui::TableNextRow();
    ImGui::TableSetColumnIndex(0);
    ImGui::TextUnformatted(name.c_str());
    ImGui::TableSetColumnIndex(1);
    ImGui::TextUnformatted(value.c_str());
  }
  ImGui::EndTable();
}

}  // namespace

void drawToolsPanel(const ToolsModel& m, EditorState& ed, std::vector<Action>& actions, const PanelRect& rect) {
  placeWindow(rect);
  if (!ImGui::Begin("Tools", nullptr, kTiledWindow)) {
    ImGui::End();
    return;
  }
  toolButtons(ed);
  ImGui::Separator();
  brushSettings(ed);
  colors(m, ed, actions);
  toolOptions(m, ed, actions);
  ImGui::Separator();
  viewSection(m, ed);
  ImGui::Separator();
  layersSection(m, ed, actions);
  ImGui::Separator();
  historySection(m);
  cursorValues(m);
  ImGui::End();
}

void drawFromRenderPrompt(EditorState& ed, std::vector<Action>& actions) {
  if (ed.confirmFromRender < 0) return;
  constexpr const char* kId = "Start from the render?###from_render";
  if (!ImGui::IsPopupOpen(kId)) ImGui::OpenPopup(kId);
  ImGui::SetNextWindowPos(ImVec2(ImGui::GetIO().DisplaySize.x * 0.5f, ImGui::GetIO().DisplaySize.y * 0.4f),
                          ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  if (!ImGui::BeginPopupModal(kId, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  ImGui::Text("Frame %d is painted already.", ed.confirmFromRender);
  ImGui::TextUnformatted("Starting from the render replaces its colour layer, mask and strokes.");
  ImGui::TextDisabled("One undo step: Ctrl+Z brings the painting back.");
  const bool replace = ImGui::Button("Replace", ImVec2(110 * uiScale(), 0));
  tooltip("replace the painted layers and strokes with ones made from the render");
  if (replace) {
    actions.push_back({.kind = ActionKind::StartFromRender, .frame = ed.confirmFromRender, .confirmed = true});
    ed.confirmFromRender = -1;
    ImGui::CloseCurrentPopup();
  }
  ImGui::SameLine();
  const bool cancel = ImGui::Button("Cancel", ImVec2(110 * uiScale(), 0));
  tooltip("keep the painting (Esc)");
  if (cancel || ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape))) {
    ed.confirmFromRender = -1;
    ImGui::CloseCurrentPopup();
  }
  ImGui::EndPopup();
}

}  // namespace plume::ui
