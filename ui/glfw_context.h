#pragma once
/// The app's implementation of the GL context seam: GLFW windows with OpenGL 4.5 core
/// contexts. The main window's context belongs to the UI thread (Dear ImGui draws there); a
/// hidden window sharing its objects gives a worker thread a context of the same share group
/// (see GpuWorker). GLFW requires window creation, destruction and event polling on the main
/// thread; making a context current works from any thread.
#include <memory>
#include <string>

#include <glm/glm.hpp>

#include "gpu/context.h"

struct GLFWwindow;

namespace plume::ui {

/// Initialises GLFW for its lifetime (one per process, on the main thread).
class GlfwLibrary {
 public:
  /// Throws GpuUnavailable with GLFW's reason (e.g. no display) when glfwInit fails.
  GlfwLibrary();
  ~GlfwLibrary();
  GlfwLibrary(const GlfwLibrary&) = delete;
  GlfwLibrary& operator=(const GlfwLibrary&) = delete;
};

struct WindowOptions {
  int width = 1280;  ///< window size in screen coordinates
  int height = 800;
  std::string title = "Plume";
  bool visible = true;  ///< false: a hidden window, used for shared worker contexts
};

/// A GLFW window and its OpenGL 4.5 core context.
class GlfwWindowContext final : public gpu::Context {
 public:
  /// Creates the window (main thread only). With `share`, the new context shares objects
  /// (textures, buffers, sync objects...) with share's. Throws GpuUnavailable with GLFW's
  /// reason when no 4.5 core context can be made.
  static std::unique_ptr<GlfwWindowContext> create(const WindowOptions& options,
                                                   const GlfwWindowContext* share = nullptr);
  ~GlfwWindowContext() override;
  GlfwWindowContext(const GlfwWindowContext&) = delete;
  GlfwWindowContext& operator=(const GlfwWindowContext&) = delete;

  /// A hidden 1×1 window whose context shares this one's objects, for a worker thread.
  std::unique_ptr<GlfwWindowContext> createSharedContext() const;

  void makeCurrent() override;
  void doneCurrent() override;
  gpu::ProcAddressFn procAddress() const override;
  std::string describe() const override;

  GLFWwindow* window() const { return window_; }
  bool shouldClose() const;
  void swapBuffers();
  /// Size of the default framebuffer in pixels.
  glm::ivec2 framebufferSize() const;

 private:
  explicit GlfwWindowContext(GLFWwindow* window) : window_(window) {}
  GLFWwindow* window_ = nullptr;
  std::string description_;
};

}  // namespace plume::ui
