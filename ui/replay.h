#pragma once
/// `plume --replay FILE`: drives the app from a JSON list of input events and commands, for
/// tests, benchmarks and screenshots (docs/app.md lists the steps). Input events (drags, clicks,
/// keys) are injected into Dear ImGui's input state after the platform backend's NewFrame, so
/// they take the path real input takes: canvas → tool → command. Commands (open, save, wait until
/// the jobs are idle, screenshot, quit) go to the app through ReplayHost.
///
/// The replay ends with a report of the UI thread's frame timings (NewFrame → RenderDrawData,
/// the swap's wait excluded) and the feature-view timings.
#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <imgui.h>

#include "ui/editor_panels.h"
#include "util/json_reader.h"

namespace plume::ui {

/// One step of a replay.
struct ReplayStep {
  std::string op;                 ///< open, wait_idle, tool, brush, view, basis, layer, preview, set, frame, drag, click, key,
                                  ///< save, save_as, add_exemplar, remove_exemplar, frames, idle, scrub, wait_sequence, screenshot, close_window, quit, fit
  std::string text;               ///< path, tool or view name, key
  glm::vec2 from{0.0f}, to{0.0f};  ///< drag / click positions
  bool screen = false;            ///< positions in window pixels (default: layer pixels of the canvas)
  bool shift = false, alt = false;
  int button = 0;                 ///< 0 left, 2 middle
  int count = 1;                  ///< drag: intermediate moves; frames: frames to render; frame: the frame
  double timeout = 300.0;         ///< wait_idle: seconds before the replay fails
  double seconds = 10.0;          ///< idle: seconds the app waits for events as it does interactively
  json::Json brush;               ///< brush: size, hardness, opacity, color; layer: visible, opacity
  int line = 0;                   ///< index in the file, for messages
};

/// Reads a replay file: a JSON array of objects {"do": OP, …} (or {"steps": [...]}). Throws
/// InputError naming the file and the step's index for an unknown op or a bad field.
std::vector<ReplayStep> readReplay(const std::filesystem::path& file);

/// What a replay needs of the app.
class ReplayHost {
 public:
  virtual ~ReplayHost() = default;
  virtual void dispatch(const Action& action) = 0;
  /// No job runs and the project (when one is opening) is open.
  virtual bool idle() const = 0;
  virtual EditorState& editor() = 0;
  virtual AppState& state() = 0;
  /// Saves the window's picture after the current frame is drawn.
  virtual void screenshot(const std::filesystem::path& path) = 0;
  /// The canvas shows the feature view `name` of the current exemplar.
  virtual bool viewShown(const std::string& name) const = 0;
  /// The painted timeline holds the shot's first `frames` frames (0: all), painted with the
  /// current style.
  virtual bool sequenceDone(int frames) const = 0;
  /// The open project's render settings (Project::style; null when none is open).
  virtual json::Json projectStyle() const = 0;
  /// The app's own timings: the first-view load time of each exemplar frame seen so far, and
  /// how soon each finished job was taken up by the UI.
  virtual json::Json timings() const = 0;
};

/// Percentiles of frame times (seconds) as a JSON object in milliseconds.
json::Json timingSummary(std::vector<double> seconds);

class Replay {
 public:
  explicit Replay(std::vector<ReplayStep> steps) : steps_(std::move(steps)) {}

  /// Runs this frame's part of the replay: call after the platform backend's NewFrame and before
  /// ImGui::NewFrame. Returns false once the replay has finished (quit or the end of the list).
  /// Throws InputError when a wait times out.
  bool beforeFrame(ReplayHost& host, ImGuiIO& io);
  /// Call once per drawn frame with the UI thread's time for it (NewFrame → RenderDrawData).
  void afterFrame(double uiSeconds);
  /// The report: frames, UI time percentiles, view switches, feature timings.
  json::Json report(const ReplayHost& host) const;
  bool finished() const { return finished_; }
  /// An `idle` step runs: the app should wait for events as it does interactively.
  bool waitingForEvents() const { return idleStart_.has_value(); }

 private:
  bool stepMouse(ReplayHost& host, const ReplayStep& s);
  bool stepKey(const ReplayStep& s, ImGuiIO& io);
  bool stepCommand(ReplayHost& host, const ReplayStep& s);
  void paletteStep(ReplayHost& host, const ReplayStep& s);
  glm::vec2 toScreen(ReplayHost& host, const ReplayStep& s, glm::vec2 p) const;
  void applyInput(ImGuiIO& io) const;

  std::vector<ReplayStep> steps_;
  std::size_t next_ = 0;
  int phase_ = 0;  ///< progress within the current step
  std::chrono::steady_clock::time_point waitStart_;
  glm::vec2 mouse_{-1.0f, -1.0f};
  bool buttons_[3] = {false, false, false};
  bool shift_ = false, alt_ = false, ctrl_ = false;
  std::vector<int> keysDown_;
  std::vector<double> uiSeconds_;
  std::vector<double> inputSeconds_;  ///< frames of drags, clicks and keys (the artist's edits)
  std::vector<double> scrubSeconds_;  ///< frames of scrub steps
  bool inputFrame_ = false, scrubFrame_ = false;
  std::vector<int> viewSwitchFrames_;
  std::optional<std::string> pendingView_;
  int pendingViewFrames_ = 0;
  bool finished_ = false;
  std::optional<std::chrono::steady_clock::time_point> idleStart_;
  double idleCpuStart_ = 0.0;
  int idleFrames_ = 0;
  json::Json idle_ = json::Json::array();
};

}  // namespace plume::ui
