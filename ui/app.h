#pragma once
/// The desktop app's main loop: one GLFW window, Dear ImGui on the main thread, the scene
/// opened on a background thread, the viewport preview computed on another and uploaded by a
/// GL worker with a shared context. Errors from opening the scene are shown in a modal and the
/// app keeps running.
#include <filesystem>
#include <optional>
#include <string>

namespace plume::ui {

struct AppOptions {
  std::string scene = "builtin:sphere";  ///< what scene::openScene accepts
  std::optional<int> frame;              ///< frame shown first (clamped to the scene); default its first
  int width = 1280;                      ///< window size, screen coordinates
  int height = 800;
  /// When set: render `screenshotFrames` frames once the scene has opened (or failed to) and
  /// the preview of the current frame is shown (waiting at most `screenshotWaitSeconds`), save
  /// the window's framebuffer to this PNG and exit.
  std::filesystem::path screenshot;
  int screenshotFrames = 30;            ///< frames rendered before the capture, >= 1
  double screenshotWaitSeconds = 60.0;  ///< longest wait for the scene and its preview
};

/// Runs the app until the window closes (or the screenshot is written). Returns the exit code:
/// 0, or in screenshot mode the failing scene's Error::exitCode() when the scene did not open.
/// Throws GpuUnavailable when no window with an OpenGL 4.5 core context can be made.
int runApp(const AppOptions& options);

}  // namespace plume::ui
