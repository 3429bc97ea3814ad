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

void reportError(AppState& state, std::string title, std::string message) {
  state.errorTitle = std::move(title);
  state.errorMessage = std::move(message);
}

}  // namespace plume::ui
