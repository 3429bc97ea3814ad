#pragma once
/// The GL context seam. Core never creates a context: a front end hands one in (OSMesa in the
/// CLI and tests via gpu/headless, a GLFW window or hidden shared window in the app). Core loads
/// GL entry points from the *current* context's proc-address function (glad), so plume_core
/// links neither libGL nor libOSMesa.
#include <memory>
#include <string>

#include "util/error.h"

namespace plume::gpu {

/// Returns the address of a GL function of the current context, or null.
using ProcAddressFn = void* (*)(const char* name);

/// No GL context could be created (e.g. OSMesa missing); callers may skip GL work.
class GpuUnavailable : public Error {
 public:
  using Error::Error;
  int exitCode() const override { return 4; }
};

/// An OpenGL 4.5 core context owned by a front end.
class Context {
 public:
  virtual ~Context() = default;
  /// Makes the context current on the calling thread and loads GL entry points for it.
  virtual void makeCurrent() = 0;
  virtual void doneCurrent() = 0;
  virtual ProcAddressFn procAddress() const = 0;
  /// "OSMesa 22.3.6, llvmpipe, OpenGL 4.5 core".
  virtual std::string describe() const = 0;
};

/// Loads GL entry points through `fn` for the current context. Throws GpuUnavailable when the
/// context does not offer OpenGL 4.5 core. Safe to call repeatedly.
void loadGl(ProcAddressFn fn);

/// Throws InternalError naming `what` and the GL error code when glGetError reports an error.
void checkGlError(const char* what);

/// "llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 (Core Profile) Mesa 22.3.6" for the current
/// context (GL_RENDERER and GL_VERSION). Needs loadGl() to have run on this thread's context.
std::string describeCurrentGl();

}  // namespace plume::gpu
