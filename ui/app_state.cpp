#include "ui/app_state.h"

#include <algorithm>
#include <cmath>

namespace plume::ui {

void clampToScene(const scene::Scene& scene, AppState& state) {
  state.frame = std::clamp(state.frame, scene.frameStart, std::max(scene.frameStart, scene.frameEnd));
  if (state.selectedExemplar >= int(state.exemplarFrames.size())) state.selectedExemplar = -1;
}

void stepFrame(const scene::Scene& scene, AppState& state, int delta) {
  state.playing = false;
  state.playbackClock = 0.0;
  state.frame += delta;
  clampToScene(scene, state);
}

void jumpToStart(const scene::Scene& scene, AppState& state) {
  state.playing = false;
  state.playbackClock = 0.0;
  state.frame = scene.frameStart;
  clampToScene(scene, state);
}

void jumpToEnd(const scene::Scene& scene, AppState& state) {
  state.playing = false;
  state.playbackClock = 0.0;
  state.frame = scene.frameEnd;
  clampToScene(scene, state);
}

bool advancePlayback(const scene::Scene& scene, AppState& state, double seconds) {
  if (!state.playing || scene.frameCount() <= 1 || scene.fps <= 0.0 || seconds <= 0.0) return false;
  clampToScene(scene, state);
  const double rate = scene.fps * std::clamp(double(state.playbackSpeed), 1e-3, 8.0);
  state.playbackClock += seconds;
  const double frames = std::floor(state.playbackClock * rate);
  if (frames < 1.0) return false;
  state.playbackClock -= frames / rate;
  const int before = state.frame;
  const long long next = (long long)state.frame + (long long)frames;
  if (next <= scene.frameEnd) {
    state.frame = int(next);
  } else if (state.loop) {
    const long long span = scene.frameCount();
    state.frame = scene.frameStart + int((next - scene.frameStart) % span);
  } else {
    state.frame = scene.frameEnd;
    state.playing = false;
    state.playbackClock = 0.0;
  }
  return state.frame != before;
}

std::string displayText(std::string_view text) {
  // Dear ImGui's built-in font covers Latin-1 only; core messages use a few typographic marks.
  static const std::pair<std::string_view, std::string_view> kMarks[] = {
      {"\u2013", "-"},  {"\u2014", " - "}, {"\u2026", "..."}, {"\u2192", "->"}, {"\u2190", "<-"},
      {"\u2264", "<="}, {"\u2265", ">="},  {"\u2212", "-"},   {"\u2018", "'"},  {"\u2019", "'"},
      {"\u201c", "\""}, {"\u201d", "\""}, {"\u2248", "~"},   {"\u221e", "inf"}, {"\u0394", "d"}};
  std::string out(text);
  for (const auto& [from, to] : kMarks)
    for (std::size_t at = out.find(from); at != std::string::npos; at = out.find(from, at + to.size()))
      out.replace(at, from.size(), to);
  return out;
}

void reportError(AppState& state, std::string title, std::string message) {
  state.errorTitle = displayText(title);
  state.errorMessage = displayText(message);
}

}  // namespace plume::ui
