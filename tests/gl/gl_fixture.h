#pragma once
/// The GL test tier's shared context. The first test that needs GL calls glContext(), which
/// makes a headless OSMesa context current on the test thread once for the whole run. When
/// none can be made the run is reported as skipped: the reason is printed and the process exits
/// with 77 (CTest's SKIP_RETURN_CODE) before any test can fail for want of a context. Under
/// CI=true a missing context is a failure instead, so a broken CI image cannot pass silently.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "gpu/context.h"
#include "gpu/headless/headless_context.h"

namespace plume::test {

inline gpu::Context& glContext() {
  static std::unique_ptr<gpu::Context> context = [] {
    try {
      return gpu::createHeadlessContext();
    } catch (const gpu::GpuUnavailable& e) {
      const char* ci = std::getenv("CI");
      if (ci && std::strcmp(ci, "true") == 0) {
        std::fprintf(stderr, "FAIL: no headless GL context under CI=true: %s\n", e.what());
        std::exit(1);
      }
      std::fprintf(stderr, "SKIP: GL tests skipped, no headless OpenGL 4.5 core context: %s\n", e.what());
      std::exit(77);
    }
  }();
  return *context;
}

}  // namespace plume::test
