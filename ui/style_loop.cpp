#include "ui/style_loop.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "features/feature_run.h"
#include "paint/painter.h"
#include "project/frame_render.h"
#include "project/train.h"
#include "ui/gpu_worker.h"
#include "util/error.h"
#include "util/hash.h"
#include "util/log.h"

namespace plume::ui {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::uint8_t toByte(float v) { return std::uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); }

/// A painted frame (linear premultiplied) as RGBA8: sRGB-encoded straight colour and alpha.
std::vector<std::uint8_t> displayTexels(const Image& premultiplied) {
  const Image straight = paint::unpremultiply(premultiplied);
  std::vector<std::uint8_t> out(straight.pixels.size());
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = toByte(i % 4 == 3 ? straight.pixels[i] : linearToSrgb(std::clamp(straight.pixels[i], 0.0f, 1.0f)));
  return out;
}

std::shared_ptr<const learn::FeatureStack> stackFrom(const features::FrameFeatures& raw,
                                                     const features::StandardizationStats& stats) {
  return std::make_shared<const learn::FeatureStack>(learn::featureStackFromChannels(
      features::standardizedFrame(raw, stats), raw.width, raw.height, {.frame = raw.frame}));
}

/// A hash of a frame's strokes (points and widths), to know when its densification is stale.
std::uint64_t strokesHash(const std::vector<learn::StrokeAnnotation>& strokes) {
  std::uint64_t h = hashValues({strokes.size()});
  for (const auto& s : strokes) {
    h = hashBytes(s.points.data(), s.points.size() * sizeof(glm::dvec2), h);
    h = hashBytes(&s.width, sizeof(s.width), h);
  }
  return h;
}

/// The frame's features as the store loaded them, with their statistics; null while loading.
const LoadedFrame* readyFrame(const FeatureViewStore& features, int frame) {
  const LoadedFrame* f = features.frame(frame);
  return f && f->features && f->stats ? f : nullptr;
}

}  // namespace

const char* loopStateName(LoopState state) {
  switch (state) {
    case LoopState::Idle: return "idle";
    case LoopState::Waiting: return "waiting";
    case LoopState::Training: return "training";
    case LoopState::Painting: return "painting the preview";
    case LoopState::Failed: return "failed";
  }
  return "?";
}

/// What the GL worker's preview jobs share with the UI thread.
struct StyleLoop::PaintResult {
  bool snapshot = false;  ///< painted with the snapshot (A), not the current style
  gpu::Texture2D texture;
  gpu::Fence fence;
  std::uint64_t generation = 0;  ///< of the project it was painted for (reset() starts a new one)
  int frame = 0;
  std::uint64_t revision = 0;
  std::uint64_t settings = 0;
  int strokes = 0;
  std::uint64_t checksum = 0;
  std::shared_ptr<const learn::TransferredFields> attributes;
  double transferSeconds = 0.0, strokeSeconds = 0.0, paintSeconds = 0.0;
  std::chrono::steady_clock::time_point postedAt, startedAt, finishedAt;
  std::string error;
};

struct StyleLoop::GlSide {
  // Worker thread only: a painter for the current settings and one for the snapshot's, each with
  // the canvas and the settings serial it was made for.
  struct Slot {
    std::unique_ptr<paint::Painter> painter;
    int width = 0, height = 0;
    std::uint64_t serial = 0;
    project::RelocationCache relocations;
  };
  Slot current, snapshot;
  // Shared, under the mutex.
  std::mutex mutex;
  std::optional<PaintResult> ready;
  CancelToken cancel;
};

/// What a retrain job takes: a snapshot and the exemplars' features, all immutable.
struct StyleLoop::TrainInputs {
  std::shared_ptr<const project::Project> project;
  std::map<int, std::shared_ptr<const features::FrameFeatures>> raw;
  std::map<int, std::shared_ptr<const learn::FeatureStack>> stacks;  ///< cached ones
  std::map<int, std::pair<std::uint64_t, std::shared_ptr<const learn::DenseAnnotation>>> dense;  ///< likewise
  std::shared_ptr<const features::StandardizationStats> stats;
  std::optional<learn::FeatureSelection> reuse;
  std::uint64_t revision = 0;
  std::filesystem::path dir;
};

/// A validation job's result: the check, and the stack and densification it made (kept).
struct StyleLoop::ValidationResult {
  ValidationCheck check;
  int frame = 0;
  std::shared_ptr<const learn::FeatureStack> stack;
  std::pair<std::uint64_t, std::shared_ptr<const learn::DenseAnnotation>> dense;
};

StyleLoop::StyleLoop(GpuWorker* worker, std::function<void()> wake)
    : worker_(worker), wake_(std::move(wake)), gl_(std::make_shared<GlSide>()) {}

StyleLoop::~StyleLoop() {
  reset();
  // The painter's GL objects belong to the worker's context: let them go there.
  if (worker_)
    worker_->post([gl = std::move(gl_)] {
      gl->current.painter.reset();
      gl->snapshot.painter.reset();
    });
}

void StyleLoop::reset(std::filesystem::path projectDir) {
  if (trainJob_) trainJob_->cancel();
  trainJob_.reset();
  if (validationJob_) validationJob_->cancel();
  validationJob_.reset();
  validation_.reset();
  retired_.clear();
  settings_.reset();
  settingsStyle_ = "\x01";
  gl_->cancel.cancel();
  {
    std::lock_guard lock(gl_->mutex);
    gl_->ready.reset();
    gl_->cancel = CancelToken();
  }
  dir_ = std::move(projectDir);
  ++generation_;
  trained_.reset();
  stacks_.clear();
  dense_.clear();
  previews_.clear();
  snapshot_.reset();
  snapshotPreviews_.clear();
  previewInFlight_.reset();
  seenRevision_ = ~std::uint64_t(0);
  dirty_ = false;
  selectNext_ = true;
  failed_ = false;
  error_.clear();
}

void StyleLoop::updateSettings(const Document& doc, double fps) {
  const std::string style = doc.project().style.dump();
  if (style == settingsStyle_) return;
  settingsStyle_ = style;
  try {
    settings_ = project::renderSettingsFor(doc.project(), fps, {fmt::format("paint.canvas_width={}", previewWidth_)},
                                           project::manifestPath(dir_).string());
    ++settingsSerial_;
    if (failed_ && error_.rfind("render settings", 0) == 0) {
      failed_ = false;
      error_.clear();
    }
  } catch (const std::exception& e) {
    settings_.reset();
    failed_ = true;
    error_ = std::string("render settings: ") + e.what();
  }
}

void StyleLoop::setPreviewWidth(int width) {
  if (width == previewWidth_) return;
  previewWidth_ = width;
  settingsStyle_ = "\x01";  // remade at the next update
  previews_.clear();
}

LoopState StyleLoop::state() const {
  if (failed_) return LoopState::Failed;
  if (trainJob_) return LoopState::Training;
  if (previewInFlight_) return LoopState::Painting;
  if (dirty_) return LoopState::Waiting;
  return LoopState::Idle;
}

const PaintedPreview* StyleLoop::preview(int frame) const {
  auto it = previews_.find(frame);
  return it == previews_.end() ? nullptr : &it->second;
}

void StyleLoop::update(Document& doc, const FeatureViewStore& features, int frame, bool previewWanted, double fps,
                       const FeatureViewStore* draft) {
  updateSettings(doc, fps);
  std::erase_if(retired_, [](const auto& j) { return j->done(); });
  pollRetrain();
  pollPreview();
  pollValidation();
  noteEdit(doc);
  if (dirty_ && !trainJob_ && secondsSince(lastEdit_) >= debounce && startRetrain(doc, features)) dirty_ = false;
  // The check on the validation frame follows the retrain (off the edit → preview path).
  if (trained_ && !trainJob_ && !dirty_ && !validationJob_ && (!validation_ || validation_->revision != trained_->revision))
    startValidation(features);
  if (!previewWanted || !trained_ || !settings_ || previewInFlight_ || !worker_) return;
  const FeatureViewStore& source = draft && !doc.project().exemplar(frame) ? *draft : features;
  const PaintedPreview* shown = preview(frame);
  if (!shown || shown->revision != trained_->revision || shown->settings != settingsSerial_)
    startPreview(frame, source);
  else if (compareWanted_ && snapshot_ && !snapshotPreview(frame))
    startPreview(frame, source, true);
}

bool StyleLoop::takeSnapshot(const Document& doc) {
  if (!trained_ || !settings_) return false;
  snapshot_ = StyleSnapshot{.style = trained_->style,
                            .settings = *settings_,
                            .styleJson = doc.project().style,
                            .revision = trained_->revision,
                            .frames = trained_->frames};
  ++snapshotSerial_;
  snapshotPreviews_.clear();
  return true;
}

void StyleLoop::dropSnapshot() {
  snapshot_.reset();
  snapshotPreviews_.clear();
}

const PaintedPreview* StyleLoop::snapshotPreview(int frame) const {
  auto it = snapshotPreviews_.find(frame);
  return it == snapshotPreviews_.end() || it->second.settings != snapshotSerial_ ? nullptr : &it->second;
}

void StyleLoop::noteEdit(const Document& doc) {
  if (doc.annotationRevision() == seenRevision_) return;  // render settings repaint, not retrain
  seenRevision_ = doc.annotationRevision();
  lastEdit_ = Clock::now();
  dirty_ = true;
  if (validationJob_) validationJob_->cancel();  // its style is about to be replaced
  if (trainJob_) {  // a newer edit cancels the run in progress; it ends on its own thread
    trainJob_->cancel();
    retired_.push_back(std::move(trainJob_));
  }
}

bool StyleLoop::startRetrain(Document& doc, const FeatureViewStore& features) {
  auto in = std::make_shared<TrainInputs>();
  in->project = doc.snapshot();
  in->revision = doc.annotationRevision();
  in->dir = dir_;
  const auto usable = project::usableExemplars(*in->project);
  if (usable.empty()) {
    trained_.reset();
    return true;  // nothing to train: not an error, nothing to wait for
  }
  std::vector<int> frames;
  for (const auto* e : usable) {
    const LoadedFrame* f = readyFrame(features, e->frame);
    if (!f) return false;  // its features are still loading: retrain once they are
    in->raw[e->frame] = f->features;
    in->stats = f->stats;
    if (auto s = stacks_.find(e->frame); s != stacks_.end()) in->stacks[e->frame] = s->second;
    if (auto d = dense_.find(e->frame); d != dense_.end()) in->dense[e->frame] = d->second;
    frames.push_back(e->frame);
  }
  if (trained_ && trained_->frames == frames && !selectNext_) in->reuse = trained_->style->selection;
  selectNext_ = false;
  trainRevision_ = in->revision;
  const auto editedAt = lastEdit_;
  trainJob_ = std::make_unique<Job<TrainedStyle>>(
      "retraining",
      [in, editedAt](const RunContext& ctx) {
        const auto t0 = Clock::now();
        TrainedStyle t;
        t.startedAt = t0;
        std::vector<learn::TrainingFrame> training;
        const std::map<project::LabelColor, int> labelIds = project::regionLabelIds(*in->project);
        if (std::string w = project::partialRegionsWarning(project::usableExemplars(*in->project)); !w.empty())
          t.warnings.push_back(std::move(w));
        for (const auto* e : project::usableExemplars(*in->project)) {
          std::shared_ptr<const learn::FeatureStack>& stack = in->stacks[e->frame];
          if (!stack) stack = stackFrom(*in->raw.at(e->frame), *in->stats);
          const ErrorContext where{.file = project::manifestPath(in->dir).string(), .frame = e->frame};
          // The strokes' densification is kept while only the colour layer changes.
          auto& [hash, dense] = in->dense[e->frame];
          if (!dense || hash != strokesHash(e->strokes)) {
            const auto d0 = Clock::now();
            dense = std::make_shared<const learn::DenseAnnotation>(
                learn::densifyAnnotations(e->strokes, stack->width, stack->height, {}, ctx, where));
            hash = strokesHash(e->strokes);
            t.densifySeconds += secondsSince(d0);
          }
          const auto f0 = Clock::now();
          training.push_back(project::trainingFrame(*e, *stack, labelIds, where, t.warnings, ctx, dense.get()));
          t.targetSeconds += secondsSince(f0);
          t.frames.push_back(e->frame);
        }
        t.style = std::make_shared<const learn::Style>(learn::trainStyle(
            training, {}, *in->stats, ctx, in->reuse ? &*in->reuse : nullptr, &t.timings));
        t.revision = in->revision;
        t.project = in->project;
        t.selected = !in->reuse;
        t.editedAt = editedAt;
        t.seconds = secondsSince(t0);
        t.finishedAt = Clock::now();
        return t;
      },
      wake_);
  stacksPending_ = in;
  return true;
}

void StyleLoop::pollRetrain() {
  if (!trainJob_ || !trainJob_->done()) return;
  try {
    trained_ = trainJob_->take();
    timings_.retrainSeconds.push_back(trained_->seconds);
    for (const auto& [frame, stack] : stacksPending_->stacks) stacks_[frame] = stack;
    for (const auto& [frame, dense] : stacksPending_->dense) dense_[frame] = dense;
    failed_ = false;
    error_.clear();
    log::info("retrained on frame(s) {} in {:.2f} s ({}; densification {:.2f} s, targets {:.2f} s, training {:.2f} s: sums {:.2f}, selection {:.2f}, fits {:.2f}, "
              "colour {:.2f})",
              fmt::join(trained_->frames, ", "), trained_->seconds,
              trained_->selected ? "features selected" : "selection reused", trained_->densifySeconds,
              trained_->targetSeconds, trained_->timings.total,
              trained_->timings.sums, trained_->timings.selection, trained_->timings.fits, trained_->timings.color);
  } catch (const Cancelled&) {
  } catch (const std::exception& e) {
    failed_ = true;
    error_ = e.what();
    log::warn("retraining failed: {}", e.what());
  }
  trainJob_.reset();
  stacksPending_.reset();
}

void StyleLoop::startPreview(int frame, const FeatureViewStore& features, bool ofSnapshot) {
  const LoadedFrame* f = readyFrame(features, frame);
  if (!f) return;
  std::shared_ptr<const learn::FeatureStack> stack;  // the exemplars' (draft frames have another size)
  if (auto s = stacks_.find(frame); s != stacks_.end() && s->second->width == f->features->width) stack = s->second;
  previewInFlight_ = frame;
  CancelToken cancel;
  {
    std::lock_guard lock(gl_->mutex);
    cancel = gl_->cancel;
  }
  const StyleSnapshot* a = ofSnapshot ? &*snapshot_ : nullptr;
  worker_->post([gl = gl_, style = a ? a->style : trained_->style, stack, raw = f->features, stats = f->stats,
                 settings = a ? a->settings : *settings_, serial = a ? snapshotSerial_ : settingsSerial_, frame,
                 revision = a ? a->revision : trained_->revision, ofSnapshot, cancel, generation = generation_,
                 wake = wake_, postedAt = Clock::now()] {
    PaintResult r{.snapshot = ofSnapshot, .generation = generation, .frame = frame, .revision = revision,
                  .settings = serial};
    r.postedAt = postedAt;
    r.startedAt = Clock::now();
    try {
      RunContext ctx;
      ctx.cancel = cancel;
      const auto s = stack ? stack : stackFrom(*raw, *stats);
      const strokes::Canvas canvas = project::renderCanvas(settings.paint, raw->width, raw->height);
      GlSide::Slot& slot = ofSnapshot ? gl->snapshot : gl->current;
      if (!slot.painter || slot.width != canvas.width || slot.height != canvas.height || slot.serial != serial) {
        paint::PaintSettings ps = settings.paint;
        ps.canvasHeight = canvas.height;
        slot.painter = std::make_unique<paint::Painter>(ps);
        slot.width = canvas.width;
        slot.height = canvas.height;
        slot.serial = serial;
      }
      project::FramePreview p = project::previewFrame(*style, *s, *raw, settings, *slot.painter, ctx, &slot.relocations);
      r.attributes = std::make_shared<const learn::TransferredFields>(std::move(p.attributes));
      const std::vector<std::uint8_t> texels = displayTexels(p.painted);
      r.texture = gpu::Texture2D::create(p.painted.width, p.painted.height, gpu::TextureFormat::Rgba8);
      r.texture.uploadRgba8(texels.data(), 0, 0, p.painted.width, p.painted.height);
      r.fence = gpu::Fence::insert();
      r.checksum = hashBytes(texels.data(), texels.size());
      r.strokes = p.strokes.stats.strokes;
      r.transferSeconds = p.transferSeconds;
      r.strokeSeconds = p.strokeSeconds;
      r.paintSeconds = p.optimizeSeconds + p.paintSeconds;
      r.finishedAt = Clock::now();
    } catch (const Cancelled&) {
      r.error = "cancelled";
    } catch (const std::exception& e) {
      r.error = e.what();
    }
    {
      std::lock_guard lock(gl->mutex);
      gl->ready = std::move(r);
    }
    if (wake) wake();
  });
}

void StyleLoop::pollPreview() {
  std::optional<PaintResult> r;
  {
    std::lock_guard lock(gl_->mutex);
    if (!gl_->ready || (gl_->ready->error.empty() && !gl_->ready->fence.signalled())) return;
    r = std::move(gl_->ready);
    gl_->ready.reset();
  }
  if (r->generation != generation_) return;  // painted for the project before reset()
  previewInFlight_.reset();
  if (!r->error.empty()) {
    if (r->error != "cancelled") {
      failed_ = true;
      error_ = "preview of frame " + std::to_string(r->frame) + ": " + r->error;
      log::warn("{}", error_);
    }
    return;
  }
  PaintedPreview& p = (r->snapshot ? snapshotPreviews_ : previews_)[r->frame];
  p = PaintedPreview{.texture = std::move(r->texture),
                     .frame = r->frame,
                     .revision = r->revision,
                     .settings = r->settings,
                     .strokes = r->strokes,
                     .checksum = r->checksum,
                     .attributes = std::move(r->attributes),
                     .transferSeconds = r->transferSeconds,
                     .strokeSeconds = r->strokeSeconds,
                     .paintSeconds = r->paintSeconds};
  if (r->snapshot) {
    timings_.snapshotPreviews.emplace_back(p.frame, p.checksum);
    return;
  }
  timings_.previews.emplace_back(p.frame, p.checksum);
  if (trained_ && r->revision == trained_->revision && !trained_->previewTimed && !dirty_ && !trainJob_) {
    const auto now = Clock::now();
    const auto span = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
    timings_.editToPreview.push_back(span(trained_->editedAt, now));
    timings_.editBreakdown.push_back({.total = span(trained_->editedAt, now),
                                      .toRetrain = span(trained_->editedAt, trained_->startedAt),
                                      .retrain = span(trained_->startedAt, trained_->finishedAt),
                                      .toPreview = span(trained_->finishedAt, r->postedAt),
                                      .queued = span(r->postedAt, r->startedAt),
                                      .transfer = r->transferSeconds,
                                      .strokes = r->strokeSeconds,
                                      .paint = span(r->startedAt, r->finishedAt) - r->transferSeconds - r->strokeSeconds,
                                      .toScreen = span(r->finishedAt, now)});
    trained_->previewTimed = true;
  }
}

void StyleLoop::startValidation(const FeatureViewStore& features) {
  const learn::ExemplarAnnotation* v = project::paintedValidationExemplar(*trained_->project);
  const std::uint64_t revision = trained_->revision;
  if (!v || std::find(trained_->frames.begin(), trained_->frames.end(), v->frame) != trained_->frames.end()) {
    validation_ = ValidationCheck{.revision = revision};  // nothing held out to check
    return;
  }
  const LoadedFrame* f = readyFrame(features, v->frame);
  if (!f) return;  // its features are still loading: checked once they are
  std::shared_ptr<const learn::FeatureStack> stack;
  if (auto it = stacks_.find(v->frame); it != stacks_.end()) stack = it->second;
  std::pair<std::uint64_t, std::shared_ptr<const learn::DenseAnnotation>> dense;
  if (auto it = dense_.find(v->frame); it != dense_.end() && it->second.first == strokesHash(v->strokes)) dense = it->second;
  validationJob_ = std::make_unique<Job<ValidationResult>>(
      "checking the validation frame",
      [project = trained_->project, style = trained_->style, frame = v->frame, raw = f->features, stats = f->stats,
       stack, dense, revision](const RunContext& ctx) {
        ValidationResult r{.check = {.revision = revision}, .frame = frame, .stack = stack, .dense = dense};
        const learn::ExemplarAnnotation& e = *project->exemplar(frame);
        if (!r.stack) r.stack = stackFrom(*raw, *stats);
        if (!r.dense.second) {
          r.dense = {strokesHash(e.strokes), std::make_shared<const learn::DenseAnnotation>(learn::densifyAnnotations(
                                                 e.strokes, r.stack->width, r.stack->height, {}, ctx,
                                                 {.frame = frame}))};
        }
        try {
          r.check.error = project::validationError(*style, *r.stack, e, ctx, r.dense.second.get());
        } catch (const InputError& err) {
          r.check.problem = err.what();
        }
        return r;
      },
      wake_, priority::kSequence);
}

void StyleLoop::pollValidation() {
  if (!validationJob_ || !validationJob_->done()) return;
  try {
    ValidationResult r = validationJob_->take();
    stacks_[r.frame] = r.stack;
    dense_[r.frame] = r.dense;
    validation_ = std::move(r.check);
  } catch (const Cancelled&) {
  } catch (const std::exception& e) {
    validation_ = ValidationCheck{.revision = trained_ ? trained_->revision : 0, .problem = e.what()};
  }
  validationJob_.reset();
}

}  // namespace plume::ui
