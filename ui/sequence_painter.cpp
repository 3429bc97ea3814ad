#include "ui/sequence_painter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>

#include <fmt/format.h>

#include "features/feature_io.h"
#include "features/feature_run.h"
#include "paint/painter.h"
#include "project/frame_render.h"
#include "project/train.h"
#include "ui/gpu_worker.h"
#include "util/log.h"

namespace plume::ui {
namespace {

using Clock = std::chrono::steady_clock;

std::uint8_t toByte(float v) { return std::uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); }

}  // namespace

struct SequencePainter::PaintResult {
  int frame = 0;
  std::uint64_t serial = 0;
  std::uint64_t generation = 0;  ///< of the shot it was painted for (reset() starts a new one)
  gpu::Texture2D texture;
  gpu::Fence fence;
  std::string error;
  double seconds = 0.0;
};

struct SequencePainter::Shared {
  // Worker thread only.
  std::unique_ptr<paint::Painter> painter;
  std::uint64_t painterSerial = ~std::uint64_t(0);
  // Under the mutex.
  std::mutex mutex;
  std::deque<PaintResult> ready;
  CancelToken cancel;
};

SequencePainter::SequencePainter(GpuWorker* worker, std::function<void()> wake)
    : worker_(worker), wake_(std::move(wake)), shared_(std::make_shared<Shared>()) {}

SequencePainter::~SequencePainter() {
  reset();
  // The painter and its GL objects belong to the worker's context.
  if (worker_) worker_->post([s = std::move(shared_)] { s->painter.reset(); });
}

void SequencePainter::reset() {
  featureJob_.reset();
  featuresTaken_ = false;
  shared_->cancel.cancel();
  {
    std::lock_guard lock(shared_->mutex);
    shared_->ready.clear();
    shared_->cancel = CancelToken();
  }
  // A frame in flight still ends; its result is ignored (serial 0 matches nothing).
  if (prepareJob_) {
    prepareJob_->cancel();
    retired_.push_back(std::move(prepareJob_));
  }
  serial_ = 0;
  ++generation_;
  shot_.reset();
  next_.reset();
  paintsInFlight_ = 0;
  inFlight_ = false;
  painted_.clear();
  recent_.clear();
  bytes_ = 0;
  account_.set(0);
  adoptedAt_.clear();
  error_.clear();
}

void SequencePainter::update(Document& doc, const std::shared_ptr<const scene::Scene>& scene,
                             std::shared_ptr<const learn::Style> style, const project::RenderSettings* settings,
                             std::uint64_t styleSerial, bool enabled) {
  const std::filesystem::path& dir = doc.dir();
  adopt();
  if (featureJob_ && featureJob_->done() && !featuresTaken_) {
    featuresTaken_ = true;
    try {
      featureJob_->take();
    } catch (const std::exception& e) {
      error_ = std::string("features of the shot: ") + e.what();
      log::warn("painted timeline: {}", error_);
    }
  }
  if (!enabled || !style || !settings || !scene || !worker_) return;
  first_ = scene->frameStart;
  last_ = scene->frameEnd;
  if (!featureJob_) startFeatures(dir, doc.snapshot(), scene);
  if (styleSerial != serial_) {  // a new style or settings: everything painted is stale; start over
    serial_ = styleSerial;
    next_ = first_;
    adoptedAt_.clear();
    if (prepareJob_) {
      prepareJob_->cancel();
      retired_.push_back(std::move(prepareJob_));
    }
    shot_.reset();
  }
  pollPrepare();
  if (!shot_) {
    shot_ = std::make_shared<project::ShotPainter>(style, *settings);
    if (next_ && *next_ != first_) next_ = first_;  // stroke history starts at the shot's first frame
  }
  settings_ = *settings;
  inFlight_ = prepareJob_ != nullptr || paintsInFlight_ > 0;
  if (prepareJob_ || paintsInFlight_ >= 2 || !next_ || *next_ > last_) return;
  if (!std::filesystem::exists(features::featureMetadataPath(project::draftFeatureFolder(dir), *next_))) return;
  startPrepare(*next_, dir);
  inFlight_ = true;
}

void SequencePainter::startPrepare(int frame, const std::filesystem::path& dir) {
  prepareJob_ = std::make_unique<Job<Prepared>>(
      "timeline frame",
      [shot = shot_, frame, dir](const RunContext& ctx) {
        ctx.cancel.check();
        json::Json meta;
        const features::FrameFeatures raw = features::readFeatureFrame(project::draftFeatureFolder(dir), frame, &meta);
        ctx.cancel.check();
        const auto stats = meta.at("standardization").get<features::StandardizationStats>();
        const learn::FeatureStack stack = learn::featureStackFromChannels(features::standardizedFrame(raw, stats),
                                                                          raw.width, raw.height, {.frame = frame});
        return std::make_shared<project::ShotPainter::Prepared>(shot->prepareNext(frame, stack, raw, ctx));
      },
      wake_, priority::kSequence);
  prepareStarted_ = Clock::now();
}

void SequencePainter::pollPrepare() {
  std::erase_if(retired_, [](const auto& j) { return j->done(); });
  if (!prepareJob_ || !prepareJob_->done()) return;
  Prepared prepared;
  try {
    prepared = prepareJob_->take();
  } catch (const Cancelled&) {
  } catch (const std::exception& e) {
    error_ = e.what();
    log::warn("painted timeline: {}", error_);
    next_.reset();  // stops until the style or settings change
    shot_.reset();
  }
  prepareJob_.reset();
  if (!prepared) return;
  next_ = prepared->frame + 1;
  postFrame(std::move(prepared), shot_);
}

void SequencePainter::startFeatures(const std::filesystem::path& dir,
                                    const std::shared_ptr<const project::Project>& project,
                                    const std::shared_ptr<const scene::Scene>& scene) {
  featureJob_ = std::make_unique<Job<bool>>(
      "features of the shot",
      [dir, project, scene](const RunContext& ctx) {
        // Behind everything the artist waits for: one thread, the lowest priority (the job's).
        RunContext one = ctx;
        one.threads = 1;
        std::vector<int> frames;
        for (int f = scene->frameStart; f <= scene->frameEnd; ++f) frames.push_back(f);
        // Draft features, standardised with the project's statistics (computed with a first frame
        // of the project's own features when none is yet).
        if (!std::filesystem::exists(project::featureFolder(dir) / "shot_stats.json"))
          project::ensureFeatures(dir, *project, *scene, {scene->frameStart}, one);
        project::ensureDraftFeatures(dir, *project, *scene, frames, one);
        return true;
      },
      wake_, priority::kBackground);
}

void SequencePainter::interrupt() {
  if (!prepareJob_) return;
  // The frame being prepared is dropped; the edit's new style restarts the sequence anyway.
  prepareJob_->cancel();
  retired_.push_back(std::move(prepareJob_));
  shot_.reset();
}

void SequencePainter::postFrame(Prepared prepared, std::shared_ptr<const project::ShotPainter> shot) {
  ++paintsInFlight_;
  CancelToken cancel;
  {
    std::lock_guard lock(shared_->mutex);
    cancel = shared_->cancel;
  }
  const double prepareSeconds = std::chrono::duration<double>(Clock::now() - prepareStarted_).count();
  worker_->post([s = shared_, prepared = std::move(prepared), shot = std::move(shot), settings = *settings_,
                 serial = serial_, generation = generation_, cancel, prepareSeconds, wake = wake_] {
    PaintResult r{.frame = prepared->frame, .serial = serial, .generation = generation};
    const auto t0 = Clock::now();
    try {
      RunContext ctx;
      ctx.cancel = cancel;
      ctx.cancel.check();
      if (!s->painter || s->painterSerial != serial) {
        paint::PaintSettings ps = settings.paint;
        ps.canvasHeight = prepared->canvas.height;
        s->painter = std::make_unique<paint::Painter>(ps);
        s->painterSerial = serial;
      }
      const project::FramePreview p = shot->paint(std::move(*prepared), *s->painter, ctx);
      const Image straight = paint::unpremultiply(p.painted);
      std::vector<std::uint8_t> texels(straight.pixels.size());
      for (std::size_t i = 0; i < texels.size(); ++i)
        texels[i] = toByte(i % 4 == 3 ? straight.pixels[i] : linearToSrgb(std::clamp(straight.pixels[i], 0.0f, 1.0f)));
      r.texture = gpu::Texture2D::create(p.painted.width, p.painted.height, gpu::TextureFormat::Rgba8);
      r.texture.uploadRgba8(texels.data(), 0, 0, p.painted.width, p.painted.height);
      r.fence = gpu::Fence::insert();
    } catch (const Cancelled&) {
      r.error = "cancelled";
    } catch (const std::exception& e) {
      r.error = e.what();
    }
    r.seconds = prepareSeconds + std::chrono::duration<double>(Clock::now() - t0).count();
    {
      std::lock_guard lock(s->mutex);
      s->ready.push_back(std::move(r));
    }
    if (wake) wake();
  });
}

void SequencePainter::adopt() {
  for (;;) {
    std::optional<PaintResult> r;
    {
      std::lock_guard lock(shared_->mutex);
      if (shared_->ready.empty() || (shared_->ready.front().error.empty() && !shared_->ready.front().fence.signalled()))
        return;
      r = std::move(shared_->ready.front());
      shared_->ready.pop_front();
    }
    if (r->generation != generation_) continue;  // painted for the shot before reset()
    paintsInFlight_ = std::max(0, paintsInFlight_ - 1);
    adoptOne(*r);
  }
}

void SequencePainter::adoptOne(PaintResult& result) {
  PaintResult* r = &result;
  if (r->serial != serial_) return;  // painted with a style since replaced
  if (!r->error.empty()) {
    if (r->error != "cancelled") {
      error_ = fmt::format("frame {}: {}", r->frame, r->error);
      log::warn("painted timeline: {}", error_);
      next_.reset();  // stops until the style or settings change
      shot_.reset();
    }
    return;
  }
  error_.clear();
  auto it = painted_.find(r->frame);
  if (it != painted_.end()) bytes_ -= std::size_t(it->second.texture.width()) * it->second.texture.height() * 4;
  bytes_ += std::size_t(r->texture.width()) * r->texture.height() * 4;
  painted_[r->frame] = Painted{std::move(r->texture), r->serial};
  recent_.remove(r->frame);
  recent_.push_front(r->frame);
  adoptedAt_.push_back(Clock::now());
  trim();
}

void SequencePainter::trim() {
  while (bytes_ > budgetBytes && recent_.size() > 1) {  // least recently painted or shown first
    const int victim = recent_.back();
    recent_.pop_back();
    auto it = painted_.find(victim);
    if (it == painted_.end()) continue;
    bytes_ -= std::size_t(it->second.texture.width()) * it->second.texture.height() * 4;
    painted_.erase(it);
  }
  account_.set(bytes_);
}

const gpu::Texture2D* SequencePainter::frame(int f) {
  auto it = painted_.find(f);
  if (it == painted_.end()) return nullptr;
  recent_.remove(f);
  recent_.push_front(f);
  return &it->second.texture;
}

bool SequencePainter::current(int f) const {
  auto it = painted_.find(f);
  return it != painted_.end() && it->second.serial == serial_;
}

FrameState SequencePainter::state(int f) const {
  auto it = painted_.find(f);
  if (it == painted_.end()) return FrameState::None;
  return it->second.serial == serial_ ? FrameState::Coherent : FrameState::Stale;
}

double SequencePainter::framesPerSecond() const {
  // Throughput between the first frame adopted (which also made the painter) and the last.
  if (adoptedAt_.size() < 2) return 0.0;
  const double s = std::chrono::duration<double>(adoptedAt_.back() - adoptedAt_.front()).count();
  return s > 0.0 ? double(adoptedAt_.size() - 1) / s : 0.0;
}

std::string SequencePainter::activity() const {
  std::string out;
  if (featureJob_ && !featureJob_->done()) {
    const JobProgress p = featureJob_->progress();
    out = fmt::format("draft features of the shot {:.0f}%", 100.0 * p.fraction);
  }
  if (inFlight_ && next_) out += fmt::format("{}painting frame {} of the timeline", out.empty() ? "" : ", ", *next_);
  if (!error_.empty()) out += (out.empty() ? "" : ", ") + std::string("timeline stopped: ") + error_;
  return out;
}

bool SequencePainter::busy() const {
  return prepareJob_ || paintsInFlight_ > 0 || (featureJob_ && !featureJob_->done());
}

}  // namespace plume::ui
