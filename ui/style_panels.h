#pragma once
/// The Style window (issue 13): what the live loop is doing (idle, training, painting, the last
/// error), how the painted preview is shown, and the model inspector — per attribute the
/// features training chose, their importances and the held-out error against the constant
/// model's. A panel function over plain data, like the others.
#include <optional>
#include <vector>

#include "ui/editor_panels.h"
#include "ui/style_loop.h"

namespace plume::ui {

struct StylePanelModel {
  LoopState state = LoopState::Idle;
  std::string error;
  const TrainedStyle* trained = nullptr;
  const LoopTimings* timings = nullptr;
  std::optional<int> validationFrame;          ///< the project's (from exemplar selection)
  const ValidationCheck* validation = nullptr;  ///< the current style's check there, null while none
  const StyleSnapshot* snapshot = nullptr;      ///< A, kept for comparison (null: none)
  bool projectOpen = false;
  const json::Json* style = nullptr;                  ///< the project's render settings as saved (Project::style)
  const project::RenderSettings* settings = nullptr;  ///< in effect (defaults filled in)
  double fps = 24.0;                                  ///< the scene's, to validate edits
  std::string command;                                ///< the equivalent `plume-cli render` line
};

/// `style` (Project::style) with `group.key` set to `value`, or removed when `value` is null.
json::Json styleWith(json::Json style, const std::string& group, const std::string& key, const json::Json& value);

/// Validates `style` as a project's render settings; "" when valid, else the reason.
std::string styleProblem(const json::Json& style, double fps);

void drawStylePanel(const StylePanelModel& model, EditorState& editor, std::vector<Action>& actions,
                    const PanelRect& rect);

}  // namespace plume::ui
