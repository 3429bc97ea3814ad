#include "ui/app.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <future>
#include <memory>
#include <optional>
#include <thread>
#include <utility>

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
#include "ui/job.h"
#include "ui/editor.h"
#include "ui/frame_skip.h"
#include "ui/panels.h"
#include "ui/replay.h"
#include "util/error.h"
#include "util/fs.h"
#include "util/image.h"
#include "util/log.h"
#include "util/thread_priority.h"

namespace plume::ui {
namespace {

/// Dear ImGui's context and its GLFW + OpenGL3 backends for one window, shut down in order.
class ImGuiSession {
 public:
  explicit ImGuiSession(GLFWwindow* window) {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;  // the layout is tiled by computeEditorLayout, nothing to restore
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

  /// Scales the UI by `scale`: the font rebuilt at 13·scale pixels (crisp, not magnified) and
  /// every style size scaled. Call between frames.
  void setScale(float scale) {
    scale = std::clamp(scale, 0.5f, 4.0f);
    if (scale == scale_) return;
    scale_ = scale;
    ImGuiIO& io = ImGui::GetIO();
    io.Fonts->Clear();
    ImFontConfig font;
    font.SizePixels = std::round(13.0f * scale);
    io.Fonts->AddFontDefault(&font);
    ImGui_ImplOpenGL3_DestroyFontsTexture();
    ImGui_ImplOpenGL3_CreateFontsTexture();
    ImGuiStyle style;
    ImGui::StyleColorsDark(&style);
    style.WindowRounding = 0.0f;
    style.ScaleAllSizes(scale);
    ImGui::GetStyle() = style;
    log::info("UI scale {:.2f} (font {} px)", scale, font.SizePixels);
  }

 private:
  float scale_ = 1.0f;
};

/// Set when the window's content scale changes (moved to another monitor).
bool gScaleChanged = false;

/// The scale the UI should have: the option when given, else the window's content scale.
float wantedScale(GLFWwindow* window, float option) {
  if (option > 0.0f) return option;
  float x = 1.0f, y = 1.0f;
  glfwGetWindowContentScale(window, &x, &y);
  return std::max(x, y);
}

void saveScreenshot(const std::filesystem::path& path, glm::ivec2 size) {
  Image image = gpu::readPixels(0, 0, size.x, size.y);
  gpu::checkGlError("reading the window's framebuffer");
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) image.at(x, y, 3) = 1.0f;
  writeImage(path, image);
  log::info("screenshot {}x{} written to {}", size.x, size.y, path.string());
}

/// The replay of --screenshot: wait for the jobs, render some frames, capture, quit.
std::vector<ReplayStep> screenshotSteps(const AppOptions& o) {
  return {{.op = "wait_idle", .timeout = o.screenshotWaitSeconds},
          {.op = "frames", .count = std::max(1, o.screenshotFrames)},
          {.op = "screenshot", .text = o.screenshot.string()},
          {.op = "quit"}};
}

void writeReport(const json::Json& report, const std::filesystem::path& file) {
  std::printf("%s\n", report.dump().c_str());
  std::fflush(stdout);
  if (!file.empty()) fs::writeTextAtomically(file, report.dump(1));
}

double now() { return glfwGetTime(); }

/// Set by GLFW when the window's contents must be drawn again (exposed after being covered).
bool gRefresh = false;

}  // namespace

int runApp(const AppOptions& options) {
  // The UI thread first; every worker below it (ui/job.h), TBB's included.
  setThisThreadNice(priority::kUi);
  setWorkerNice(priority::kEdit);
  std::unique_ptr<Replay> replay;
  if (!options.replay.empty()) replay = std::make_unique<Replay>(readReplay(options.replay));
  else if (!options.screenshot.empty()) replay = std::make_unique<Replay>(screenshotSteps(options));

  GlfwLibrary glfw;
  AppConfig config = loadConfig(configPath());
  const int width = options.width > 0 ? options.width : config.windowWidth;
  const int height = options.height > 0 ? options.height : config.windowHeight;
  std::unique_ptr<GlfwWindowContext> window =
      GlfwWindowContext::create({.width = width, .height = height, .title = "Plume"});
  window->makeCurrent();
  log::info("window context: {}", window->describe());
  glfwSwapInterval(replay ? 0 : 1);

  std::unique_ptr<GpuWorker> worker;
  try {
    worker = std::make_unique<GpuWorker>(window->createSharedContext());
    log::info("GL worker context: {}", worker->description());
  } catch (const gpu::GpuUnavailable& e) {
    log::warn("no shared GL context for the worker ({}); previews upload on the UI thread", e.what());
  }
  ImGuiSession imgui(window->window());
  imgui.setScale(wantedScale(window->window(), options.uiScale));
  glfwSetWindowRefreshCallback(window->window(), [](GLFWwindow*) { gRefresh = true; });
  glfwSetWindowContentScaleCallback(window->window(), [](GLFWwindow*, float, float) { gScaleChanged = true; });
  FrameSkip skip;
  int exitCode = 0;
  {
    Editor editor(worker.get(), [] { glfwPostEmptyEvent(); }, std::move(config));
    if (!options.path.empty()) editor.open(options.path);
    std::string title;
    double previous = now();
    int eagerFrames = 3;  // frames drawn without waiting after input (ImGui settles hover, popups)
    std::size_t errorsSeen = 0;
    try {
      while (!editor.wantsQuit()) {
        if (replay && !replay->waitingForEvents()) {
          // Paced like a 60 Hz display with vsync, so the replay leaves the cores to the jobs as
          // the interactive app does.
          const double next = previous + 1.0 / 60.0;
          if (now() < next) std::this_thread::sleep_for(std::chrono::duration<double>(next - now()));
          glfwPollEvents();
        } else {
          const bool busy = editor.animating();
          const double timeout = eagerFrames > 0 ? 0.0 : busy ? 0.1 : ImGui::GetIO().WantTextInput ? 0.5 : 2.0;
          const double waitStart = now();
          if (timeout > 0.0) glfwWaitEventsTimeout(timeout); else glfwPollEvents();
          // Returning before the timeout means an event came: draw a few frames eagerly.
          eagerFrames = (timeout > 0.0 && now() - waitStart < timeout - 0.005) ? 3 : std::max(0, eagerFrames - 1);
        }
        if (window->shouldClose()) {
          glfwSetWindowShouldClose(window->window(), GLFW_FALSE);
          editor.requestQuit();
        }
        if (std::exchange(gScaleChanged, false)) imgui.setScale(wantedScale(window->window(), options.uiScale));
        const double t0 = now();
        editor.update(t0 - previous);
        previous = t0;
        ImGui_ImplOpenGL3_NewFrame();
        ImGui_ImplGlfw_NewFrame();
        if (replay && !replay->beforeFrame(editor, ImGui::GetIO()) && replay->finished() && !editor.wantsQuit())
          editor.dispatch({.kind = ActionKind::Quit, .confirmed = true});
        ImGui::NewFrame();
        editor.draw();
        ImGui::Render();
        const glm::ivec2 size = window->framebufferSize();
        const bool draw = skip.needsDraw(*ImGui::GetDrawData(), size, gpu::textureWriteSerial(),
                                         std::exchange(gRefresh, false) || editor.screenshotRequested());
        if (draw) {
          gpu::bindDefaultFramebuffer(size.x, size.y);
          glClearColor(0.08f, 0.08f, 0.09f, 1.0f);
          glClear(GL_COLOR_BUFFER_BIT);
          ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
        }
        const double uiSeconds = now() - t0;
        editor.act();
        if (replay) {
          replay->afterFrame(uiSeconds);
          if (!editor.state().errorMessage.empty() && errorsSeen == 0) {
            ++errorsSeen;
            log::error("replay: the app shows an error: {}", editor.state().errorMessage);
            exitCode = 3;
          }
        }
        if (auto shot = editor.takeScreenshotRequest()) saveScreenshot(*shot, size);
        if (const std::string t = editor.windowTitle(); t != title) {
          title = t;
          glfwSetWindowTitle(window->window(), title.c_str());
        }
        if (draw) window->swapBuffers();
      }
    } catch (const Error& e) {
      log::error("{}", e.what());
      exitCode = e.exitCode();
    }
    if (replay) {
      json::Json report = replay->report(editor);
      report["frames_drawn"] = skip.drawn();
      report["frames_skipped"] = skip.skipped();  // the same picture as the frame before
      writeReport(report, options.replayReport);
    }
    int w = 0, h = 0;
    glfwGetWindowSize(window->window(), &w, &h);
    editor.config().windowWidth = std::max(640, w);
    editor.config().windowHeight = std::max(400, h);
    saveConfig(configPath(), editor.config());
  }
  return exitCode;
}

}  // namespace plume::ui
