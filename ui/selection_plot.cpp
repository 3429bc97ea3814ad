#include "ui/selection_plot.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <imgui.h>

namespace plume::ui {
namespace {

constexpr ImU32 kChosen = IM_COL32(240, 170, 60, 255), kValidation = IM_COL32(90, 200, 230, 255),
                kRunnerUp = IM_COL32(150, 150, 160, 255), kAxis = IM_COL32(90, 90, 100, 255);
// Room for the E labels (top left, bottom right), the frame labels above the points and the
// runner-ups 7 px right of their step.
constexpr float kLeft = 12.0f, kRight = 18.0f, kTop = 34.0f, kBottom = 10.0f;

/// The criteria's range over every step and runner-up.
std::pair<double, double> criterionRange(const SelectionPlotModel& m) {
  double lo = m.steps.front().criterion, hi = lo;
  for (const SelectionStepPoint& p : m.steps) {
    lo = std::min({lo, p.criterion, p.runnerUp ? p.runnerUpCriterion : p.criterion});
    hi = std::max({hi, p.criterion, p.runnerUp ? p.runnerUpCriterion : p.criterion});
  }
  return {lo, hi > lo ? hi : lo + 1.0};
}

}  // namespace

SelectionPlotModel selectionPlotModel(const json::Json& s) {
  SelectionPlotModel m;
  if (!s.is_object() || !s.contains("steps") || !s["steps"].is_array()) return m;
  int step = 0;
  for (const json::Json& j : s["steps"]) {
    if (!j.is_object() || !j.contains("frame") || !j.contains("criterion") || !j["criterion"].is_number()) continue;
    SelectionStepPoint p{.step = ++step,
                         .frame = j["frame"].get<int>(),
                         .criterion = j["criterion"].get<double>(),
                         .accepted = j.value("accepted", false)};
    if (j.contains("runner_up") && j["runner_up"].is_object() && j["runner_up"].contains("frame")) {
      p.runnerUp = j["runner_up"]["frame"].get<int>();
      p.runnerUpCriterion = j["runner_up"].value("criterion", p.criterion);
    }
    m.steps.push_back(p);
  }
  if (s.contains("validation_frame") && s["validation_frame"].is_number_integer())
    m.validation = s["validation_frame"].get<int>();
  m.stopReason = s.value("stop_reason", std::string());
  return m;
}

std::vector<SelectionMark> selectionPlotMarks(const SelectionPlotModel& m, float ox, float oy, float width,
                                              float height) {
  std::vector<SelectionMark> marks;
  if (m.steps.empty()) return marks;
  const auto range = criterionRange(m);
  const double lo = range.first, hi = range.second;  // named: clang 14 cannot capture bindings
  const float left = ox + kLeft, right = ox + width - kRight, top = oy + kTop, bottom = oy + height - kBottom;
  const std::size_t n = m.steps.size();
  for (std::size_t i = 0; i < n; ++i) {
    const SelectionStepPoint& p = m.steps[i];
    const float x = n == 1 ? 0.5f * (left + right) : left + (right - left) * float(i) / float(n - 1);
    auto y = [&](double e) { return bottom - float((e - lo) / (hi - lo)) * (bottom - top); };
    marks.push_back({.x = x,
                     .y = y(p.criterion),
                     .frame = p.frame,
                     .chosen = true,
                     .accepted = p.accepted,
                     .text = fmt::format("step {}: frame {}, E {:.6g} ({})", p.step, p.frame, p.criterion,
                                         p.accepted ? "chosen" : "rejected: the validation frame")});
    if (p.runnerUp)
      marks.push_back({.x = x + 7.0f,
                       .y = y(p.runnerUpCriterion),
                       .frame = *p.runnerUp,
                       .text = fmt::format("step {}: runner-up frame {}, E {:.6g}", p.step, *p.runnerUp,
                                           p.runnerUpCriterion)});
  }
  return marks;
}

bool drawSelectionPlot(const SelectionPlotModel& m, AppState& state, float height) {
  if (m.steps.empty()) return false;
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const float width = std::max(60.0f, ImGui::GetContentRegionAvail().x);
  ImGui::InvisibleButton("##selection_plot", ImVec2(width, height));
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const auto [lo, hi] = criterionRange(m);
  draw->AddRect(origin, {origin.x + width, origin.y + height}, kAxis);
  draw->AddText({origin.x + 4.0f, origin.y + 1.0f}, kRunnerUp, fmt::format("E {:.4g}", hi).c_str());
  const std::string low = fmt::format("E {:.4g}", lo);
  draw->AddText({origin.x + width - 4.0f - ImGui::CalcTextSize(low.c_str()).x, origin.y + height - 17.0f}, kRunnerUp,
                low.c_str());
  const std::vector<SelectionMark> marks = selectionPlotMarks(m, origin.x, origin.y, width, height);
  const SelectionMark* previous = nullptr;  // the last chosen frame, joined to the next accepted one
  for (const SelectionMark& k : marks) {
    if (!k.chosen) {
      draw->AddCircleFilled({k.x, k.y}, 3.0f, kRunnerUp);
      continue;
    }
    if (previous && k.accepted) draw->AddLine({previous->x, previous->y}, {k.x, k.y}, kChosen, 1.5f);
    if (k.accepted)
      draw->AddCircleFilled({k.x, k.y}, 5.0f, kChosen);
    else
      draw->AddCircle({k.x, k.y}, 5.0f, kValidation, 0, 2.0f);
    draw->AddText({k.x - 8.0f, k.y - 20.0f}, k.accepted ? kChosen : kValidation, std::to_string(k.frame).c_str());
    previous = &k;
  }
  // The point under the mouse (the nearest within 7 px): its tooltip, and a click goes there.
  const ImVec2 mouse = ImGui::GetIO().MousePos;
  const SelectionMark* hovered = nullptr;
  float best = 49.0f;
  for (const SelectionMark& k : marks) {
    const float d = (k.x - mouse.x) * (k.x - mouse.x) + (k.y - mouse.y) * (k.y - mouse.y);
    if (d <= best) {
      best = d;
      hovered = &k;
    }
  }
  if (!hovered || !ImGui::IsItemHovered()) return false;
  ImGui::SetTooltip("%s\nclick: go to frame %d", hovered->text.c_str(), hovered->frame);
  if (!ImGui::IsItemClicked(ImGuiMouseButton_Left) || state.frame == hovered->frame) return false;
  state.frame = hovered->frame;
  state.playing = false;
  return true;
}

}  // namespace plume::ui
