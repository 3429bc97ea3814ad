#include "ui/density_preview.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ui/gpu_worker.h"
#include "ui/job.h"
#include "util/log.h"
#include "util/parallel.h"

namespace plume::ui {
namespace {

/// Ray parameter interval inside the box [lo, hi] (slab test); empty when t1 <= t0.
std::pair<double, double> clipRay(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& lo,
                                  const glm::dvec3& hi) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-300) {
      if (o[a] < lo[a] || o[a] > hi[a]) return {1.0, 0.0};
      continue;
    }
    double ta = (lo[a] - o[a]) / d[a];
    double tb = (hi[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return {t0, t1};
}

glm::ivec2 previewSize(const scene::Camera& camera, int maxSide) {
  const int w = std::max(camera.width, 1), h = std::max(camera.height, 1);
  maxSide = std::max(maxSide, 1);
  if (w >= h) return {maxSide, std::max(1, int(std::lround(double(maxSide) * h / w)))};
  return {std::max(1, int(std::lround(double(maxSide) * w / h))), maxSide};
}

/// Black → red → yellow → white as v goes 0 → 1.
glm::vec3 warmRamp(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  return {std::min(1.0f, 2.0f * v), std::clamp(2.0f * v - 0.5f, 0.0f, 1.0f), std::clamp(2.0f * v - 1.0f, 0.0f, 1.0f)};
}

}  // namespace

Image maxDensityProjection(const scene::DenseGrid& density, const scene::Camera& camera, int maxSide,
                           const RunContext& ctx) {
  const glm::ivec2 size = previewSize(camera, maxSide);
  Image out(size.x, size.y, 1, 0.0f);
  if (density.empty()) return out;
  const glm::dvec3 lo(-0.5);
  const glm::dvec3 hi = glm::dvec3(density.dims()) - 0.5;
  const glm::dmat4& toIndex = density.worldToIndex();
  parallelFor(ctx, 0, size.y, [&](std::int64_t row) {
    const int y = int(row);
    for (int x = 0; x < size.x; ++x) {
      const double px = (x + 0.5) * camera.width / size.x;
      const double py = (y + 0.5) * camera.height / size.y;
      const scene::Ray ray = camera.ray(px, py);
      const glm::dvec3 o = glm::dvec3(toIndex * glm::dvec4(ray.origin, 1.0));
      const glm::dvec3 d = glm::dvec3(toIndex * glm::dvec4(ray.dir, 0.0));
      const auto [t0, t1] = clipRay(o, d, lo, hi);
      const double speed = glm::length(d);
      if (!(t1 > t0) || speed <= 0.0) continue;
      const double dt = 0.5 / speed;
      float m = 0.0f;
      for (double t = t0 + 0.5 * dt; t < t1; t += dt) m = std::max(m, density.sampleTrilinear(o + t * d));
      out.at(x, y, 0) = m;
    }
  });
  return out;
}

std::pair<Image, FrameSummary> computeFramePreview(const scene::Scene& scene, int frame, int maxSide,
                                                   const RunContext& ctx) {
  FrameSummary summary;
  summary.frame = frame;
  const scene::Camera camera = scene.camera.at(frame);
  Image raw(previewSize(camera, maxSide).x, previewSize(camera, maxSide).y, 1, 0.0f);
  if (scene.volume) {
    const scene::VolumeFrame volume = scene.volume->load(frame, ctx);
    for (const auto& [name, grid] : volume.scalars) {
      const scene::ValueRange r = grid.range();
      summary.channels.push_back({name, grid.dims(), r.min, r.max});
    }
    if (volume.velocity) {
      const scene::ValueRange r = volume.velocity->x.range();
      summary.channels.push_back({scene::channel::kVelocity, volume.velocity->dims(), r.min, r.max});
    }
    if (const scene::DenseGrid* density = volume.find(scene::channel::kDensity)) {
      summary.volumeBounds = density->worldBounds();
      raw = maxDensityProjection(*density, camera, maxSide, ctx);
    }
  }
  for (const scene::Surface& surface : scene.surfaces)
    summary.surfaceBounds.push_back(surface.source ? surface.source->mesh(frame).bounds() : scene::Box3{});

  for (float v : raw.pixels) summary.maxDensity = std::max(summary.maxDensity, double(v));
  Image display(raw.width, raw.height, 4, 1.0f);
  const float scale = summary.maxDensity > 0.0 ? float(1.0 / summary.maxDensity) : 0.0f;
  for (int y = 0; y < raw.height; ++y)
    for (int x = 0; x < raw.width; ++x) {
      const glm::vec3 c = warmRamp(raw.at(x, y, 0) * scale);
      for (int k = 0; k < 3; ++k) display.at(x, y, k) = c[k];
    }
  return {std::move(display), std::move(summary)};
}

// === DensityPreview

DensityPreview::DensityPreview(GpuWorker* uploader, int maxSide)
    : uploader_(uploader), maxSide_(maxSide), thread_([this] { work(); }) {}

DensityPreview::~DensityPreview() {
  {
    std::lock_guard lock(shared_->mutex);
    shared_->stopping = true;
    shared_->pending.reset();
    shared_->running.cancel();
  }
  shared_->wake.notify_all();
  if (thread_.joinable()) thread_.join();
}

void DensityPreview::request(std::shared_ptr<const scene::Scene> scene, int frame) {
  if (!scene || (scene.get() == requestedScene_ && frame == requestedFrame_)) return;
  requestedScene_ = scene.get();
  requestedFrame_ = frame;
  {
    std::lock_guard lock(shared_->mutex);
    shared_->pending = Request{std::move(scene), frame, ++serial_};
    shared_->running.cancel();
  }
  shared_->wake.notify_one();
}

void DensityPreview::poll() {
  std::optional<Result> adopt;
  {
    std::lock_guard lock(shared_->mutex);
    if (!shared_->ready) return;
    if (!shared_->ready->image && !shared_->ready->fence.signalled()) return;
    adopt = std::move(shared_->ready);
    shared_->ready.reset();
  }
  if (adopt->image) {
    adopt->texture = gpu::Texture2D::fromImage(*adopt->image, gpu::TextureFormat::Rgba8);
    adopt->image.reset();
  }
  shown_ = std::move(*adopt);
}

bool DensityPreview::busy() const {
  std::lock_guard lock(shared_->mutex);
  return shared_->finished < serial_ || shared_->ready.has_value();
}

std::string DensityPreview::error() const {
  std::lock_guard lock(shared_->mutex);
  return shared_->error;
}

void DensityPreview::work() {
  setThisThreadNice(priority::kEdit);
  std::shared_ptr<Shared> shared = shared_;
  for (;;) {
    Request request;
    RunContext ctx;
    {
      std::unique_lock lock(shared->mutex);
      shared->wake.wait(lock, [&] { return shared->stopping || shared->pending.has_value(); });
      if (shared->stopping) return;
      request = std::move(*shared->pending);
      shared->pending.reset();
      shared->running = CancelToken();
      ctx.cancel = shared->running;
    }
    std::string error;
    try {
      auto [image, summary] = computeFramePreview(*request.scene, request.frame, maxSide_, ctx);
      if (uploader_) {
        auto payload = std::make_shared<std::pair<Image, FrameSummary>>(std::move(image), std::move(summary));
        const std::uint64_t serial = request.serial;
        uploader_->post([shared, payload, serial] {
          Result result;
          result.texture = gpu::Texture2D::fromImage(payload->first, gpu::TextureFormat::Rgba8);
          result.summary = std::move(payload->second);
          result.serial = serial;
          result.fence = gpu::Fence::insert();
          std::lock_guard lock(shared->mutex);
          shared->ready = std::move(result);
          shared->finished = std::max(shared->finished, serial);
          shared->error.clear();
        });
        continue;
      }
      Result result;
      result.image = std::move(image);
      result.summary = std::move(summary);
      result.serial = request.serial;
      std::lock_guard lock(shared->mutex);
      shared->ready = std::move(result);
      shared->finished = std::max(shared->finished, request.serial);
      shared->error.clear();
      continue;
    } catch (const Cancelled&) {
      std::lock_guard lock(shared->mutex);
      shared->finished = std::max(shared->finished, request.serial);
      continue;
    } catch (const std::exception& e) {
      error = e.what();
    }
    log::warn("preview of frame {} failed: {}", request.frame, error);
    std::lock_guard lock(shared->mutex);
    shared->error = fmt::format("frame {}: {}", request.frame, error);
    shared->finished = std::max(shared->finished, request.serial);
  }
}

}  // namespace plume::ui
