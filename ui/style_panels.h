#pragma once
/// The Style window (issue 13): what the live loop is doing (idle, training, painting, the last
/// error), how the painted preview is shown, and the model inspector — per attribute the
/// features training chose, their importances and the held-out error against the constant
/// model's. A panel function over plain data, like the others.
#include <vector>

#include "ui/editor_panels.h"
#include "ui/style_loop.h"

namespace plume::ui {

struct StylePanelModel {
  LoopState state = LoopState::Idle;
  std::string error;
  const TrainedStyle* trained = nullptr;
  const LoopTimings* timings = nullptr;
  bool projectOpen = false;
};

void drawStylePanel(const StylePanelModel& model, EditorState& editor, std::vector<Action>& actions,
                    const PanelRect& rect);

}  // namespace plume::ui
