#pragma once
/// The exemplar-selection report as a plot beside the gallery (issue 14): the criterion E after
/// each greedy step (paper §6: the mixture's fit of the whole shot, lower is better) for the frame
/// chosen at that step, the runner-up frame of the step beside it, and the last, rejected step —
/// the validation frame. Hovering a point names its frame and E; clicking it goes to the frame.
/// A panel function over plain data, built window-less in the tests.
#include <optional>
#include <string>
#include <vector>

#include "ui/app_state.h"
#include "util/json_reader.h"

namespace plume::ui {

struct SelectionStepPoint {
  int step = 0;  ///< 1, 2, …
  int frame = 0;
  double criterion = 0.0;
  bool accepted = false;  ///< became an exemplar (false: the rejected step, the validation frame)
  std::optional<int> runnerUp;
  double runnerUpCriterion = 0.0;
};

struct SelectionPlotModel {
  std::vector<SelectionStepPoint> steps;
  std::optional<int> validation;
  std::string stopReason;
};

/// The plot's data from a project's `selection` report; empty when there is none or it is not a
/// report (a project made without selection).
SelectionPlotModel selectionPlotModel(const json::Json& selection);

/// A point of the plot: where it is drawn in a plot at `origin` of `size` (screen pixels).
struct SelectionMark {
  float x = 0.0f, y = 0.0f;
  int frame = 0;
  bool chosen = false;    ///< the frame chosen at its step (else the runner-up)
  bool accepted = false;  ///< of a chosen frame: it became an exemplar (false: the validation frame)
  std::string text;       ///< the tooltip
};
std::vector<SelectionMark> selectionPlotMarks(const SelectionPlotModel& model, float originX, float originY,
                                              float width, float height);

/// Draws the plot `height` pixels tall across the window's width. Returns true when a click
/// changed state.frame.
bool drawSelectionPlot(const SelectionPlotModel& model, AppState& state, float height = 150.0f);

}  // namespace plume::ui
