#include "ui/glfw_context.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <fmt/format.h>

namespace plume::ui {
namespace {

std::string lastGlfwError() {
  const char* description = nullptr;
  const int code = glfwGetError(&description);
  if (code == GLFW_NO_ERROR) return "no reason given";
  return fmt::format("{} (GLFW error 0x{:x})", description ? description : "unknown", code);
}

void* glfwProcAddress(const char* name) {
  return reinterpret_cast<void*>(glfwGetProcAddress(name));
}

}  // namespace

GlfwLibrary::GlfwLibrary() {
  if (!glfwInit()) throw gpu::GpuUnavailable("GLFW could not initialise: " + lastGlfwError());
}

GlfwLibrary::~GlfwLibrary() {
  glfwTerminate();
}

std::unique_ptr<GlfwWindowContext> GlfwWindowContext::create(const WindowOptions& options,
                                                             const GlfwWindowContext* share) {
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, options.visible ? GLFW_TRUE : GLFW_FALSE);
  GLFWwindow* window =
      glfwCreateWindow(options.width, options.height, options.title.c_str(), nullptr, share ? share->window_ : nullptr);
  if (!window)
    throw gpu::GpuUnavailable(fmt::format("could not open a {}x{} window with an OpenGL 4.5 core context: {}",
                                          options.width, options.height, lastGlfwError()));
  return std::unique_ptr<GlfwWindowContext>(new GlfwWindowContext(window));
}

GlfwWindowContext::~GlfwWindowContext() {
  if (glfwGetCurrentContext() == window_) glfwMakeContextCurrent(nullptr);
  glfwDestroyWindow(window_);
}

std::unique_ptr<GlfwWindowContext> GlfwWindowContext::createSharedContext() const {
  return create({.width = 1, .height = 1, .title = "Plume worker", .visible = false}, this);
}

void GlfwWindowContext::makeCurrent() {
  glfwMakeContextCurrent(window_);
  gpu::loadGl(procAddress());
  if (description_.empty()) description_ = fmt::format("GLFW {}, {}", glfwGetVersionString(), gpu::describeCurrentGl());
}

void GlfwWindowContext::doneCurrent() {
  if (glfwGetCurrentContext() == window_) glfwMakeContextCurrent(nullptr);
}

gpu::ProcAddressFn GlfwWindowContext::procAddress() const {
  return &glfwProcAddress;
}

std::string GlfwWindowContext::describe() const {
  return description_.empty() ? std::string("GLFW window (never made current)") : description_;
}

bool GlfwWindowContext::shouldClose() const {
  return glfwWindowShouldClose(window_) != 0;
}

void GlfwWindowContext::swapBuffers() {
  glfwSwapBuffers(window_);
}

glm::ivec2 GlfwWindowContext::framebufferSize() const {
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_, &w, &h);
  return {w, h};
}

}  // namespace plume::ui
