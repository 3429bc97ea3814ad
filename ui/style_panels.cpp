#include "ui/style_panels.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <fmt/format.h>
#include <imgui.h>

#include "paint/color_optimization.h"
#include "paint/paint_settings.h"
#include "project/project.h"
#include "project/render.h"
#include "strokes/stroke_settings.h"
#include "ui/app_state.h"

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
  if (!ImGui::TreeNodeEx(header.c_str(), ImGuiTreeNodeFlags_DefaultOpen)) return;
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

/// One group of settings as editable fields: the value in effect, "set" when the project gives it
/// (with a reset to the default), an edit committed on Enter (or a click, for switches).
template <class S>
std::optional<json::Json> settingsGroup(const char* group, const S& current, const std::vector<SettingsField<S>>& fields,
                                        const json::Json& style) {
  std::optional<json::Json> edited;
  const json::Json* given = style.is_object() && style.contains(group) ? &style[group] : nullptr;
  for (const SettingsField<S>& f : fields) {
    ImGui::PushID(f.key);
    const bool explicitly = given && given->contains(f.key);
    std::visit(
        [&](auto m) {
          using T = std::remove_cvref_t<decltype(current.*m)>;
          T v = current.*m;
          ImGui::SetNextItemWidth(110);
          bool changed = false;
          if constexpr (std::is_same_v<T, bool>)
            changed = ImGui::Checkbox("##v", &v);
          else if constexpr (std::is_same_v<T, int>)
            changed = ImGui::InputInt("##v", &v, 0, 0, ImGuiInputTextFlags_EnterReturnsTrue);
          else
            changed = ImGui::InputDouble("##v", &v, 0.0, 0.0, "%.6g", ImGuiInputTextFlags_EnterReturnsTrue);
          if (ImGui::IsItemHovered())
            ImGui::SetTooltip("%s: Enter applies it (one undoable edit, the preview repaints)", f.key);
          if (changed) edited = styleWith(style, group, f.key, json::Json(v));
        },
        f.member);
    ImGui::SameLine();
    if (explicitly)
      ImGui::TextUnformatted(f.key);
    else
      ImGui::TextDisabled("%s", f.key);
    if (!std::holds_alternative<bool S::*>(f.member)) {
      ImGui::SameLine();
      ImGui::TextDisabled("%s", displayText(f.range.text()).c_str());
    }
    if (explicitly) {
      ImGui::SameLine();
      if (ImGui::SmallButton("reset")) edited = styleWith(style, group, f.key, json::Json());
      tooltip("back to the default (the key leaves the project's settings)");
    }
    ImGui::PopID();
  }
  return edited;
}

/// Continues the line when a button or radio labelled `label` still fits in the window.
void sameLineIfFits(const char* label) {
  const ImGuiStyle& st = ImGui::GetStyle();
  const float need = ImGui::CalcTextSize(label).x + 2.0f * st.FramePadding.x + st.ItemSpacing.x + ImGui::GetFrameHeight();
  const float right = ImGui::GetWindowPos().x + ImGui::GetWindowContentRegionMax().x;
  ImGui::SameLine();
  if (ImGui::GetCursorScreenPos().x + need > right) ImGui::NewLine();
}

/// A/B: keep the current style as A, compare, restore A's render settings, forget it.
void drawSnapshot(const StylePanelModel& m, std::vector<Action>& actions) {
  if (!m.snapshot) {
    ImGui::BeginDisabled(!m.trained);
    if (ImGui::Button("Keep as A")) actions.push_back({ActionKind::KeepSnapshot});
    ImGui::EndDisabled();
    if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
      ImGui::SetTooltip("keep this style and its render settings as A, then compare A with what you change (A | B)");
    ImGui::SameLine();
    return;
  }
  const StyleSnapshot& a = *m.snapshot;
  std::string frames;
  for (int f : a.frames) frames += (frames.empty() ? "" : ", ") + std::to_string(f);
  ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
  ImGui::TextWrapped("A: %s, trained on frame%s %s%s", std::string(paint::paintStyleName(a.settings.paint.style)).c_str(),
                     a.frames.size() == 1 ? "" : "s", frames.c_str(),
                     m.trained && m.trained->revision == a.revision ? "" : " (earlier annotations)");
  ImGui::PopStyleColor();
  if (ImGui::Button("Keep as A")) actions.push_back({ActionKind::KeepSnapshot});
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("keep the current style and render settings as A instead");
  const bool same = m.style && *m.style == a.styleJson;
  sameLineIfFits("Restore A");
  ImGui::BeginDisabled(same);
  if (ImGui::Button("Restore A"))
    actions.push_back({.kind = ActionKind::SetStyle, .path = "A's render settings", .value = a.styleJson});
  ImGui::EndDisabled();
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
    ImGui::SetTooltip(same ? "the render settings are A's" : "set the render settings back to A's (undoable); the painting is not changed");
  sameLineIfFits("Forget A");
  if (ImGui::Button("Forget A")) actions.push_back({ActionKind::DropSnapshot});
  tooltip("drop the kept snapshot A");
}

/// The style's error on the held-out validation frame, or how to get one.
void drawValidation(const StylePanelModel& m) {
  if (!m.validationFrame) return;
  const int frame = *m.validationFrame;
  if (!m.validation) {
    ImGui::TextDisabled("validation frame %d: checking...", frame);
  } else if (!m.validation->problem.empty()) {
    ImGui::TextColored(stateColor(LoopState::Failed), "validation frame %d: %s", frame,
                       displayText(m.validation->problem).c_str());
  } else if (const auto& e = m.validation->error) {
    ImGui::TextUnformatted("Validation frame (held out of training)");
    ImGui::Indent();
    ImGui::Text("frame %d: colour dE %.2f, width %.0f %%, length %.0f %%, orientation %.1f\u00b0 off", e->frame,
                e->colorDeltaE, 100.0 * e->widthRelative, 100.0 * e->lengthRelative, e->orientationDegrees);
    ImGui::TextDisabled("mean over its %ld painted pixels", e->pixels);
    ImGui::Unindent();
  } else {
    ImGui::TextDisabled("validation frame %d: paint it too (colour and strokes) to check the style there", frame);
  }
}

const char* kPaintStyles[] = {"oil", "pencil", "charcoal", "transparent"};

/// The render settings: painting style, every key of the strokes, paint and colour optimisation
/// tables. Returns the edited settings (not yet validated).
std::optional<json::Json> drawSettings(const StylePanelModel& m) {
  std::optional<json::Json> edited;
  const json::Json style = m.style ? *m.style : json::Json::object();
  int current = int(m.settings->paint.style);
  ImGui::SetNextItemWidth(140);
  if (ImGui::Combo("painting style", &current, kPaintStyles, 4))
    edited = styleWith(style, "paint", "style", std::string(kPaintStyles[current]));
  tooltip("how strokes are painted: oil, watercolour, pencil, pastel (one undoable edit)");
  auto group = [&](const char* name, const char* label, const auto& values, const auto& fields) {
    if (!ImGui::TreeNode(name, "%s", label)) return;
    if (auto e = settingsGroup(name, values, fields, style)) edited = e;
    ImGui::TreePop();
  };
  group("strokes", "strokes", m.settings->strokes, strokes::strokeSettingsFields());
  group("paint", "paint", m.settings->paint, paint::paintSettingsFields());
  group("color_optimization", "color_optimization", m.settings->colorOptimization,
        paint::colorOptimizationSettingsTable());
  group("relocation", "relocation (fluctuations)", m.settings->relocation, learn::relocationSettingsFields());
  group("smoothing", "smoothing (orientation, export only)", m.settings->smoothing,
        learn::orientationSmoothingSettingsFields());
  return edited;
}

}  // namespace

json::Json styleWith(json::Json style, const std::string& group, const std::string& key, const json::Json& value) {
  if (!style.is_object()) style = json::Json::object();
  if (!style.contains(group) || !style[group].is_object()) style[group] = json::Json::object();
  if (value.is_null())
    style[group].erase(key);
  else
    style[group][key] = value;
  if (style[group].empty()) style.erase(group);
  return style;
}

std::string styleProblem(const json::Json& style, double fps) {
  project::Project probe;
  probe.style = style;
  try {
    project::renderSettingsFor(probe, fps, {});
  } catch (const std::exception& e) {
    return displayText(e.what());
  }
  return {};
}

const char* previewModeName(PreviewMode mode) {
  switch (mode) {
    case PreviewMode::Off: return "off";
    case PreviewMode::Painted: return "painted";
    case PreviewMode::SideBySide: return "side by side";
    case PreviewMode::Compare: return "A | B";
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
  tooltip("no painted preview: the exemplar alone");
  ImGui::SameLine();
  ImGui::RadioButton("painted", &mode, int(PreviewMode::Painted));
  tooltip("the frame painted with the current style, in place of the exemplar");
  ImGui::SameLine();
  ImGui::RadioButton("side by side", &mode, int(PreviewMode::SideBySide));
  tooltip("the exemplar and its painted preview side by side");
  if (m.snapshot) {
    sameLineIfFits("A | B");
    ImGui::RadioButton("A | B", &mode, int(PreviewMode::Compare));
    tooltip("the kept snapshot A beside the current style B");
  } else if (mode == int(PreviewMode::Compare)) {
    mode = int(PreviewMode::SideBySide);
  }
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
  drawSnapshot(m, actions);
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
    drawValidation(m);
    for (const std::string& w : m.trained->warnings) ImGui::TextColored(stateColor(LoopState::Waiting), "%s", w.c_str());
  } else if (m.state == LoopState::Idle) {
    ImGui::TextWrapped("Paint a colour layer and draw strokes on an exemplar: the style trains as you paint.");
  }
  if (m.settings && ImGui::CollapsingHeader("Render settings")) {
    ImGui::TextDisabled("grey: the default; Enter commits a value (undoable)");
    if (auto e = drawSettings(m)) {
      ed.styleError = styleProblem(*e, m.fps);
      if (ed.styleError.empty()) actions.push_back({.kind = ActionKind::SetStyle, .path = "render settings", .value = *e});
    }
    if (!ed.styleError.empty()) {
      ImGui::PushStyleColor(ImGuiCol_Text, stateColor(LoopState::Failed));
      ImGui::TextWrapped("%s", ed.styleError.c_str());
      ImGui::PopStyleColor();
    }
    if (!m.command.empty()) {
      ImGui::TextDisabled("the same on the command line:");
      ImGui::TextWrapped("%s", m.command.c_str());
    }
  }
  ImGui::End();
}

}  // namespace plume::ui
