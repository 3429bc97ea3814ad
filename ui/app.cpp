#include "ui/app.h"

#include <chrono>
#include <cstdint>
#include <future>
#include <memory>
#include <optional>
#include <thread>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <glad/gl.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include "gpu/gl_objects.h"
#include "scene/scene.h"
#include "ui/app_state.h"
#include "ui/density_preview.h"
#include "ui/glfw_context.h"
#include "ui/gpu_worker.h"
#include "ui/panels.h"
#include "util/error.h"
#include "util/image.h"
#include "util/log.h"

namespace plume::ui {
namespace {

/// Dear ImGui's context and its GLFW + OpenGL3 backends for one window, shut down in order.
class ImGuiSession {
 public:
  explicit ImGuiSession(GLFWwindow* window) {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;  // the layout is tiled by computeLayout, nothing to restore
    ImGui::StyleColorsDark();
    ImGui::GetStyle().WindowRounding = 0.0f;
    if (!ImGui_ImplGlfw_InitForOpenGL(window, true)) {
      ImGui::DestroyContext();
      throw InternalError("Dear ImGui's GLFW backend failed to initialise");
    }
    if (!ImGui_ImplOpenGL3_Init("#version 450 core")) {
      ImGui_ImplGlfw_Shutdown();
      ImGui::DestroyContext();
      throw InternalError("Dear ImGui's OpenGL3 backend failed to initialise");
    }
  }
  ~ImGuiSession() {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
  ImGuiSession(const ImGuiSession&) = delete;
  ImGuiSession& operator=(const ImGuiSession&) = delete;
};

/// Stands in for the scene while it opens, or after it failed to: one frame, no medium, a
/// default camera, named `name`.
std::shared_ptr<const scene::Scene> emptyScene(const std::string& spec, std::string name) {
  auto s = std::make_shared<scene::Scene>();
  s->name = std::move(name);
  s->origin = spec;
  return s;
}

/// Frames are paced to at most 60 per second.
constexpr double kMinFrameSeconds = 1.0 / 60.0;

ImTextureID textureId(const gpu::Texture2D* texture) {
  return texture ? reinterpret_cast<ImTextureID>(static_cast<std::uintptr_t>(texture->id())) : nullptr;
}

void saveScreenshot(const std::filesystem::path& path, glm::ivec2 size) {
  Image image = gpu::readPixels(0, 0, size.x, size.y);
  gpu::checkGlError("reading the window's framebuffer");
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) image.at(x, y, 3) = 1.0f;
  writeImage(path, image);
  log::info("screenshot {}x{} written to {}", size.x, size.y, path.string());
}

}  // namespace

int runApp(const AppOptions& options) {
  GlfwLibrary glfw;
  std::unique_ptr<GlfwWindowContext> window =
      GlfwWindowContext::create({.width = options.width, .height = options.height, .title = "Plume"});
  window->makeCurrent();
  log::info("window context: {}", window->describe());
  glfwSwapInterval(options.screenshot.empty() ? 1 : 0);

  std::unique_ptr<GpuWorker> worker;
  try {
    worker = std::make_unique<GpuWorker>(window->createSharedContext());
    log::info("GL worker context: {}", worker->description());
  } catch (const gpu::GpuUnavailable& e) {
    log::warn("no shared GL context for the worker ({}); previews upload on the UI thread", e.what());
  }
  ImGuiSession imgui(window->window());
  DensityPreview preview(worker.get());

  AppState state;
  std::shared_ptr<const scene::Scene> current = emptyScene(options.scene, "opening " + options.scene + " ...");
  RunContext openContext;
  std::future<scene::Scene> opening = std::async(
      std::launch::async, [spec = options.scene, openContext] { return scene::openScene(spec, openContext); });
  bool sceneResolved = false;
  int sceneExitCode = 0;
  state.status = "opening " + options.scene;

  const double started = glfwGetTime();
  double previous = started;
  int capturedFrames = 0;
  while (!window->shouldClose()) {
    glfwPollEvents();
    const double now = glfwGetTime();
    const double dt = now - previous;
    previous = now;

    if (!sceneResolved && opening.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
      sceneResolved = true;
      try {
        current = std::make_shared<const scene::Scene>(opening.get());
        state.frame = options.frame.value_or(current->frameStart);
        clampToScene(*current, state);
        state.status = "opened " + options.scene;
        glfwSetWindowTitle(window->window(), ("Plume - " + current->name).c_str());
      } catch (const Error& e) {
        sceneExitCode = e.exitCode();
        current = emptyScene(options.scene, "(no scene open)");
        reportError(state, "Could not open the scene", e.what());
        state.status = "could not open " + options.scene;
        log::error("{}", e.what());
      } catch (const std::exception& e) {
        sceneExitCode = 4;
        current = emptyScene(options.scene, "(no scene open)");
        reportError(state, "Could not open the scene", e.what());
        log::error("{}", e.what());
      }
    }

    advancePlayback(*current, state, dt);
    if (sceneResolved) preview.request(current, state.frame);
    preview.poll();

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    const Layout layout = computeLayout(ImGui::GetIO().DisplaySize);
    drawScenePanel(*current, state, preview.summary(), layout.scene);
    const ViewportView view{.densityTexture = textureId(preview.texture()),
                            .summary = preview.summary(),
                            .busy = preview.busy(),
                            .error = preview.error()};
    drawViewportPanel(*current, state, view, layout.viewport);
    drawTimelinePanel(*current, state, layout.timeline);
    drawErrorModal(state);
    ImGui::Render();

    const glm::ivec2 size = window->framebufferSize();
    gpu::bindDefaultFramebuffer(size.x, size.y);
    glClearColor(0.08f, 0.08f, 0.09f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());

    if (!options.screenshot.empty()) {
      const bool settled = sceneResolved && !preview.busy();
      if (settled || now - started > options.screenshotWaitSeconds) ++capturedFrames;
      if (capturedFrames >= std::max(options.screenshotFrames, 1)) {
        saveScreenshot(options.screenshot, size);
        openContext.cancel.cancel();
        return sceneExitCode;
      }
    }
    window->swapBuffers();
    // Without vsync (e.g. under Xvfb) the loop would spin a core that the jobs need.
    const double frameEnd = previous + kMinFrameSeconds;
    if (glfwGetTime() < frameEnd) std::this_thread::sleep_for(std::chrono::duration<double>(frameEnd - glfwGetTime()));
  }
  openContext.cancel.cancel();
  return 0;
}

}  // namespace plume::ui
