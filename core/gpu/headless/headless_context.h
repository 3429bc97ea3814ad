#pragma once
/// The headless implementation of the context seam (OSMesa today; EGL surfaceless can replace
/// it here without touching core). Lives in the plume_headless library, which links libOSMesa;
/// only the CLI and GL tests link it.
#include <memory>

#include "gpu/context.h"

namespace plume::gpu {

/// Creates an offscreen OpenGL 4.5 core context (render into FBOs; the default framebuffer is a
/// small dummy). Throws GpuUnavailable with the reason when none can be made.
std::unique_ptr<Context> createHeadlessContext();

}  // namespace plume::gpu
