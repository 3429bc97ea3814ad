#pragma once
/// The viewport's preview of one frame: the maximum extinction density along each camera ray
/// (a max-intensity projection of the density grid seen through the scene camera) plus a
/// summary of the loaded frame (channels, bounds). Computed on a background thread so the UI
/// thread never waits for a volume to load; the image reaches the GPU through the GpuWorker's
/// shared context and is adopted by the UI thread once its fence has signalled.
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "gpu/gl_objects.h"
#include "scene/scene.h"
#include "util/image.h"
#include "util/run_context.h"

namespace plume::ui {

class GpuWorker;

/// One loaded channel of a frame.
struct ChannelSummary {
  std::string name;    ///< canonical channel name ("density", "velocity", ...)
  glm::ivec3 dims{0};  ///< cells per axis
  double min = 0.0;    ///< finite value range (vector channels: of the x component)
  double max = 0.0;
};

/// What the preview learned about a frame while computing it.
struct FrameSummary {
  int frame = 0;
  std::vector<ChannelSummary> channels;
  scene::Box3 volumeBounds;                ///< world bounds of the density grid (empty: none)
  std::vector<scene::Box3> surfaceBounds;  ///< per scene surface, world space, this frame
  double maxDensity = 0.0;                 ///< largest density met by a preview ray
};

/// Max density along camera rays through `density`: an image of `camera`'s aspect whose larger
/// side has `maxSide` pixels, one channel, raw density values (0 where rays miss the grid).
/// Rays march in steps of half a cell, sampling trilinearly. Parallel over rows; polls
/// `ctx.cancel`.
Image maxDensityProjection(const scene::DenseGrid& density, const scene::Camera& camera, int maxSide,
                           const RunContext& ctx);

/// Loads `frame` of `scene` and computes its preview image (RGBA, density / maxDensity shown
/// as a warm ramp over black, alpha 1) and summary. Throws what the volume source throws.
std::pair<Image, FrameSummary> computeFramePreview(const scene::Scene& scene, int frame, int maxSide,
                                                   const RunContext& ctx);

/// Keeps the preview of the most recently requested frame: requests are served latest-first on
/// one background thread (a newer request cancels the one running), and poll() on the UI
/// thread adopts finished textures. All member functions are for the UI thread.
class DensityPreview {
 public:
  /// Uploads through `uploader` (its shared context) when given, else on the UI thread in
  /// poll(). `maxSide` is the preview's larger side in pixels.
  explicit DensityPreview(GpuWorker* uploader, int maxSide = 320);
  /// Cancels and joins the background thread. Call with the UI context current.
  ~DensityPreview();
  DensityPreview(const DensityPreview&) = delete;
  DensityPreview& operator=(const DensityPreview&) = delete;

  /// Asks for the preview of `frame`; returns at once. Repeated requests for the frame being
  /// computed or shown are ignored.
  void request(std::shared_ptr<const scene::Scene> scene, int frame);
  /// Adopts a finished result whose upload fence has signalled. Needs the UI context current.
  void poll();

  /// The texture shown (null before the first result); it stays valid until the next poll().
  const gpu::Texture2D* texture() const { return shown_.texture ? &shown_.texture : nullptr; }
  /// Summary of the shown frame (null before the first result).
  const FrameSummary* summary() const { return shown_.summary ? &*shown_.summary : nullptr; }
  /// True while a requested frame is not shown yet.
  bool busy() const;
  /// The last failure's message ("" when the last request succeeded).
  std::string error() const;

 private:
  struct Request {
    std::shared_ptr<const scene::Scene> scene;
    int frame = 0;
    std::uint64_t serial = 0;
  };
  struct Result {
    gpu::Texture2D texture;
    gpu::Fence fence;
    std::optional<Image> image;  ///< set when the UI thread still has to upload it
    std::optional<FrameSummary> summary;
    std::uint64_t serial = 0;
  };
  /// State shared with the background thread and upload jobs (which may outlive this object).
  struct Shared {
    std::mutex mutex;
    std::condition_variable wake;
    std::optional<Request> pending;
    std::optional<Result> ready;
    CancelToken running;
    std::string error;
    std::uint64_t finished = 0;  ///< serial of the last request finished (result or error)
    bool stopping = false;
  };

  void work();

  GpuWorker* uploader_;
  int maxSide_;
  std::shared_ptr<Shared> shared_ = std::make_shared<Shared>();
  Result shown_;
  const scene::Scene* requestedScene_ = nullptr;
  int requestedFrame_ = 0;
  std::uint64_t serial_ = 0;
  std::thread thread_;
};

}  // namespace plume::ui
