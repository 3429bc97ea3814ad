#pragma once
/// What the user is looking at and doing, as plain data: the current frame, playback, the
/// selected exemplar, viewport toggles, the pending error message. Panels read and edit it;
/// nothing in it owns GL objects, threads or scene data, so a test can build one by hand.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "scene/scene.h"

namespace plume::ui {

struct AppState {
  int frame = 1;                    ///< current frame, kept within the scene's [frameStart, frameEnd]
  bool playing = false;             ///< playback running
  bool loop = true;                 ///< playback wraps to frameStart after frameEnd (else stops)
  float playbackSpeed = 1.0f;       ///< multiple of the scene's fps, (0, 8]
  double playbackClock = 0.0;       ///< seconds of playback not yet turned into frames, [0, 1/fps)
  std::vector<int> exemplarFrames;  ///< frames chosen as exemplars, ascending
  std::optional<int> validationFrame;  ///< the frame exemplar selection kept aside, if any
  /// Per frame of the shot (from its first): what the painted timeline holds — 0 nothing, 1 a
  /// quick preview, 2 painted in the coherent sequence, 3 stale (an older style).
  std::vector<std::uint8_t> frameStates;
  int selectedExemplar = -1;        ///< index into exemplarFrames; -1: none
  bool showBounds = true;           ///< viewport: draw the volume's world bounding box
  bool showDensity = true;          ///< viewport: draw the max-density projection
  std::string status;               ///< one line for the status bar
  std::string errorTitle;           ///< title of the error modal
  std::string errorMessage;         ///< shown in a modal while non-empty; cleared when dismissed
};

/// Clamps the frame into the scene's range (and the selection into the exemplar list).
void clampToScene(const scene::Scene& scene, AppState& state);

/// Moves the current frame by `delta` frames, clamped to the scene's range; stops playback.
void stepFrame(const scene::Scene& scene, AppState& state, int delta);

/// Jumps to the first or last frame; stops playback.
void jumpToStart(const scene::Scene& scene, AppState& state);
void jumpToEnd(const scene::Scene& scene, AppState& state);

/// Advances playback by `seconds` of wall time at fps × playbackSpeed: whole frames move the
/// current frame, the remainder stays in playbackClock. At the end it wraps (loop) or stops.
/// Returns true when the frame changed. Does nothing while not playing.
bool advancePlayback(const scene::Scene& scene, AppState& state, double seconds);

/// `text` with the typographic marks Dear ImGui's built-in font lacks (dashes, ellipsis,
/// arrows, ≤ ≥, curly quotes) replaced by ASCII, for display.
std::string displayText(std::string_view text);

/// Shows `message` in the error modal under `title`.
void reportError(AppState& state, std::string title, std::string message);

}  // namespace plume::ui
