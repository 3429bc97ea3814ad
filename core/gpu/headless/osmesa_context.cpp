// The OSMesa implementation of createHeadlessContext: the one file in Plume that talks to
// libOSMesa. Rendering goes into framebuffer objects; the OSMesa colour buffer bound by
// OSMesaMakeCurrent is a small fixed surface that only exists because the call needs one.
#include <GL/osmesa.h>

#include <array>
#include <vector>

#include <fmt/format.h>

#include "gpu/headless/headless_context.h"

namespace plume::gpu {
namespace {

constexpr int kSurfaceSize = 16;  ///< pixels per side of the OSMesa colour buffer

void* osmesaProcAddress(const char* name) {
  return reinterpret_cast<void*>(OSMesaGetProcAddress(name));
}

class OsMesaContext final : public Context {
 public:
  OsMesaContext() : surface_(std::size_t(kSurfaceSize) * kSurfaceSize * 4) {
    const std::array<int, 13> attribs = {OSMESA_FORMAT,
                                         OSMESA_RGBA,
                                         OSMESA_DEPTH_BITS,
                                         24,
                                         OSMESA_STENCIL_BITS,
                                         8,
                                         OSMESA_PROFILE,
                                         OSMESA_CORE_PROFILE,
                                         OSMESA_CONTEXT_MAJOR_VERSION,
                                         4,
                                         OSMESA_CONTEXT_MINOR_VERSION,
                                         5,
                                         0};
    context_ = OSMesaCreateContextAttribs(attribs.data(), nullptr);
    if (!context_)
      throw GpuUnavailable(
          "OSMesaCreateContextAttribs could not create an OpenGL 4.5 core context (libOSMesa too old or "
          "built without a core-profile driver such as llvmpipe)");
  }

  ~OsMesaContext() override {
    if (OSMesaGetCurrentContext() == context_) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    OSMesaDestroyContext(context_);
  }

  OsMesaContext(const OsMesaContext&) = delete;
  OsMesaContext& operator=(const OsMesaContext&) = delete;

  void makeCurrent() override {
    if (!OSMesaMakeCurrent(context_, surface_.data(), GL_UNSIGNED_BYTE, kSurfaceSize, kSurfaceSize))
      throw GpuUnavailable("OSMesaMakeCurrent failed");
    loadGl(procAddress());
  }

  void doneCurrent() override { OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0); }

  ProcAddressFn procAddress() const override { return &osmesaProcAddress; }

  std::string describe() const override {
    if (OSMesaGetCurrentContext() != context_) return "OSMesa (not current)";
    return fmt::format("OSMesa, {}", describeCurrentGl());
  }

 private:
  OSMesaContext context_ = nullptr;
  std::vector<unsigned char> surface_;
};

}  // namespace

std::unique_ptr<Context> createHeadlessContext() {
  auto context = std::make_unique<OsMesaContext>();
  context->makeCurrent();
  return context;
}

}  // namespace plume::gpu
