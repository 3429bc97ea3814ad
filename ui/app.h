#pragma once
/// The desktop app's main loop: one GLFW window, Dear ImGui on the main thread, the editor
/// (ui/editor.h) building each frame, background jobs waking the loop when they end. Idle, the
/// loop sleeps in glfwWaitEventsTimeout; errors are shown in a modal and the app keeps running.
#include <filesystem>
#include <optional>
#include <string>

namespace plume::ui {

struct AppOptions {
  /// A project folder, a scene file or folder, or builtin:NAME; empty: start with nothing open.
  std::string path;
  int width = 0;  ///< window size, screen coordinates (0: the remembered size)
  int height = 0;
  /// Drives the app from this replay file (ui/replay.h) and exits when it ends.
  std::filesystem::path replay;
  /// Where the replay's report (JSON) goes besides stdout; empty: stdout only.
  std::filesystem::path replayReport;
  /// When set: once the path has opened and the jobs are idle, render `screenshotFrames` more
  /// frames, save the window to this PNG and exit (a replay of those steps).
  std::filesystem::path screenshot;
  int screenshotFrames = 30;  ///< frames rendered before the capture, >= 1
  double screenshotWaitSeconds = 300.0;  ///< longest wait for the jobs
  /// The UI's scale, [0.5, 4]; 0: the monitor's content scale (HiDPI), followed when it changes.
  float uiScale = 0.0f;
};

/// Runs the app until the window closes (or the replay / screenshot ends). Returns the exit
/// code: 0; 3 when a replay or screenshot run met an error (a bad replay file, a wait that timed
/// out, an error shown to the user).
/// Throws GpuUnavailable when no window with an OpenGL 4.5 core context can be made.
int runApp(const AppOptions& options);

}  // namespace plume::ui
