#include "gpu/context.h"

#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <glad/gl.h>

namespace plume::gpu {
namespace {

/// The loader glad calls back during gladLoadGL; set for the duration of one loadGl call.
thread_local ProcAddressFn tLoader = nullptr;

GLADapiproc loadThroughCurrent(const char* name) {
  return reinterpret_cast<GLADapiproc>(tLoader(name));
}

const char* glErrorName(GLenum code) {
  switch (code) {
    case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION: return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
    case GL_STACK_UNDERFLOW: return "GL_STACK_UNDERFLOW";
    case GL_STACK_OVERFLOW: return "GL_STACK_OVERFLOW";
    default: return "unknown GL error";
  }
}

std::string glString(GLenum name) {
  const GLubyte* s = glGetString(name);
  return s ? reinterpret_cast<const char*>(s) : "?";
}

}  // namespace

void loadGl(ProcAddressFn fn) {
  if (!fn) throw GpuUnavailable("no GL proc-address function was given");
  tLoader = fn;
  const int version = gladLoadGL(loadThroughCurrent);
  tLoader = nullptr;
  if (version == 0) throw GpuUnavailable("could not load OpenGL entry points from the current context");
  const int major = GLAD_VERSION_MAJOR(version);
  const int minor = GLAD_VERSION_MINOR(version);
  if (major < 4 || (major == 4 && minor < 5))
    throw GpuUnavailable(
        fmt::format("OpenGL 4.5 core is needed; the context offers {}.{} ({})", major, minor, glString(GL_VERSION)));
  GLint profile = 0;
  glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
  if (!(profile & GL_CONTEXT_CORE_PROFILE_BIT))
    throw GpuUnavailable(
        fmt::format("OpenGL 4.5 core is needed; the context is not a core profile ({})", glString(GL_VERSION)));
}

void checkGlError(const char* what) {
  std::vector<std::string> errors;
  for (GLenum code = glGetError(); code != GL_NO_ERROR && errors.size() < 8; code = glGetError())
    errors.emplace_back(glErrorName(code));
  if (!errors.empty()) throw InternalError(fmt::format("OpenGL error after {}: {}", what, fmt::join(errors, ", ")));
}

std::string describeCurrentGl() {
  return fmt::format("{}, OpenGL {}", glString(GL_RENDERER), glString(GL_VERSION));
}

}  // namespace plume::gpu
