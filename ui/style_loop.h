#pragma once
/// The live loop of painting (issue 13): every edit retrains the style in the background and
/// repaints the current frame with it.
///
/// - Retraining: an edit starts a retrain once the document has been quiet for `debounce`
///   seconds (a newer edit cancels a run in progress). It trains on the exemplars' features as
///   the feature store loaded them (standardised once per frame and kept), with the previous
///   feature selection reused while the set of painted exemplars stays the same; the first
///   training, a changed set, or a request selects again (project::trainingFrame +
///   learn::trainStyle, as `plume-cli train`).
/// - Quick preview: the current frame, transferred, filled with fresh strokes (no history) and
///   painted (project::previewFrame) at the preview canvas, on the GL worker's context; the
///   texture is published with a fence and adopted by the UI thread once it has signalled.
///
/// Everything runs off the UI thread; update() and the accessors are for the UI thread only.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "gpu/gl_objects.h"
#include "learn/densify.h"
#include "learn/style.h"
#include "learn/transfer.h"
#include "project/render.h"
#include "project/validation.h"
#include "ui/document.h"
#include "ui/feature_views.h"
#include "ui/job.h"

namespace plume::ui {

class GpuWorker;

enum class LoopState {
  Idle,       ///< the style and the preview are up to date (or there is nothing to train)
  Waiting,    ///< an edit is waiting for the debounce, or for exemplar features
  Training,
  Painting,
  Failed,     ///< the last retrain or preview failed: error() says why
};
const char* loopStateName(LoopState state);

/// A retrained style and what it took.
struct TrainedStyle {
  std::shared_ptr<const learn::Style> style;
  learn::StyleTimings timings;
  std::vector<std::string> warnings;
  std::vector<int> frames;  ///< the exemplar frames it was trained on
  std::uint64_t revision = 0;  ///< the document's annotation revision it was trained from
  bool selected = false;       ///< features were selected (not reused)
  double seconds = 0.0;        ///< the whole job: stacks, densification, training
  double densifySeconds = 0.0, targetSeconds = 0.0;  ///< parts of it (with the training's timings)
  std::chrono::steady_clock::time_point editedAt;  ///< the last edit it includes
  std::chrono::steady_clock::time_point startedAt, finishedAt;  ///< of the retrain job
  std::shared_ptr<const project::Project> project;  ///< the snapshot it was trained from
  bool previewTimed = false;   ///< its edit → preview time was recorded
};

/// The painted preview of one frame, as the UI thread holds it.
struct PaintedPreview {
  gpu::Texture2D texture;  ///< RGBA8, sRGB straight alpha over the paper, row 0 at the top
  int frame = 0;
  std::uint64_t revision = 0;  ///< of the style it was painted with
  std::uint64_t settings = 0;  ///< serial of the render settings it was painted with
  int strokes = 0;
  std::uint64_t checksum = 0;  ///< hash of the RGBA8 pixels
  /// The frame's transferred attributes under that style (for the model views).
  std::shared_ptr<const learn::TransferredFields> attributes;
  double transferSeconds = 0.0, strokeSeconds = 0.0, paintSeconds = 0.0;
};

/// Where the time of one edit → preview went, s (each part in order; they add up to `total`).
struct EditBreakdown {
  double total = 0.0;
  double toRetrain = 0.0;  ///< the last edit → the retrain job starts (the debounce, features)
  double retrain = 0.0;    ///< the retrain job
  double toPreview = 0.0;  ///< the retrain ends → its preview is posted to the GL worker
  double queued = 0.0;     ///< posted → the GL worker starts it (work ahead of it)
  double transfer = 0.0, strokes = 0.0, paint = 0.0;
  double toScreen = 0.0;   ///< painted → adopted by the UI thread (the fence, the next frame)
};

/// The style's check on the painted validation frame (project/validation.h), held out of training.
struct ValidationCheck {
  std::uint64_t revision = 0;  ///< of the style checked
  std::optional<project::ValidationError> error;  ///< none: nothing to check (not painted, or trained on)
  std::string problem;         ///< why the check failed, or ""
};

/// A style kept for comparison (A/B): the trained style and the render settings of a moment.
struct StyleSnapshot {
  std::shared_ptr<const learn::Style> style;
  project::RenderSettings settings;  ///< the previews' (the preview canvas width)
  json::Json styleJson;              ///< the project's `style` then (to restore it)
  std::uint64_t revision = 0;        ///< the annotation revision it was trained from
  std::vector<int> frames;           ///< the exemplar frames it was trained on
};

struct LoopTimings {
  std::vector<double> retrainSeconds;   ///< each finished retrain job
  /// The last edit of a burst (a drag's release, a key) → the preview retrained and repainted
  /// with it adopted by the UI, s (the debounce included).
  std::vector<double> editToPreview;
  std::vector<EditBreakdown> editBreakdown;  ///< one per editToPreview
  /// Every preview adopted, in order: its frame and a hash of its pixels (tests compare them).
  std::vector<std::pair<int, std::uint64_t>> previews;
  std::vector<std::pair<int, std::uint64_t>> snapshotPreviews;  ///< likewise, of the snapshot (A)
};

class StyleLoop {
 public:
  /// Previews need the GL worker (null: retraining only). `wake` is called when a job ends.
  StyleLoop(GpuWorker* worker, std::function<void()> wake);
  ~StyleLoop();
  StyleLoop(const StyleLoop&) = delete;
  StyleLoop& operator=(const StyleLoop&) = delete;

  /// Forgets everything (another project, or none).
  void reset(std::filesystem::path projectDir = {});

  /// Call once per UI frame: notes edits, starts retrains and previews, adopts finished ones.
  /// `frame` is the frame to preview when `previewWanted`; `fps` the scene's frame rate.
  /// Frames that are not exemplars are previewed from `draft` when given (else from `features`).
  void update(Document& document, const FeatureViewStore& features, int frame, bool previewWanted, double fps = 24.0,
              const FeatureViewStore* draft = nullptr);

  /// The render settings the previews use: the project's (its `style`), the preview canvas width
  /// (null until the first update, or when the project's settings are invalid: see error()).
  const project::RenderSettings* settings() const { return settings_ ? &*settings_ : nullptr; }

  /// The next retrain selects features again (the model inspector's button; before export).
  void requestSelection() { selectNext_ = true; dirty_ = true; }

  LoopState state() const;
  const std::string& error() const { return error_; }
  const TrainedStyle* trained() const { return trained_ ? &*trained_ : nullptr; }
  /// The check of the current style on the held-out validation frame, or null while none is done.
  const ValidationCheck* validation() const {
    return validation_ && trained_ && validation_->revision == trained_->revision ? &*validation_ : nullptr;
  }
  /// The latest preview of `frame`, or null (it may be of an older style: see revision).
  const PaintedPreview* preview(int frame) const;
  /// The preview of the current style is being painted for some frame.
  bool painting() const { return previewInFlight_.has_value(); }
  const LoopTimings& timings() const { return timings_; }
  /// Changes whenever the trained style or the preview's render settings do (0: no style yet).
  std::uint64_t styleSerial() const {
    return trained_ ? (trained_->revision << 20) ^ settingsSerial_ ^ (trained_->selected ? 1u << 19 : 0u) : 0;
  }
  /// Keeps the current style and render settings as snapshot A (false: no style yet).
  bool takeSnapshot(const Document& document);
  void dropSnapshot();
  const StyleSnapshot* snapshot() const { return snapshot_ ? &*snapshot_ : nullptr; }
  /// The snapshot's preview of `frame`, or null; painted (after the current style's) while
  /// `compareWanted` is given to update().
  const PaintedPreview* snapshotPreview(int frame) const;
  void setCompare(bool wanted) { compareWanted_ = wanted; }

  /// The preview canvas width in pixels (default 512).
  void setPreviewWidth(int width);

  double debounce = 0.15;  ///< seconds of quiet after an edit before retraining

 private:
  struct GlSide;
  struct PaintResult;
  struct TrainInputs;
  void noteEdit(const Document& document);
  bool startRetrain(Document& document, const FeatureViewStore& features);
  void pollRetrain();
  void startPreview(int frame, const FeatureViewStore& features, bool ofSnapshot = false);
  void startValidation(const FeatureViewStore& features);
  void pollValidation();
  void pollPreview();
  void updateSettings(const Document& document, double fps);

  GpuWorker* worker_;
  std::function<void()> wake_;
  std::filesystem::path dir_;
  std::shared_ptr<GlSide> gl_;
  std::optional<project::RenderSettings> settings_;
  std::string settingsStyle_ = "\x01";  ///< the Project::style text the settings were made from
  std::uint64_t settingsSerial_ = 0;      ///< grows when the settings change (previews repaint)
  std::unique_ptr<Job<TrainedStyle>> trainJob_;
  std::vector<std::unique_ptr<Job<TrainedStyle>>> retired_;  ///< cancelled, waiting to end
  std::uint64_t trainRevision_ = 0;                          ///< revision of the running retrain
  std::uint64_t generation_ = 0;  ///< grows with reset(): previews of an earlier project are ignored
  std::shared_ptr<TrainInputs> stacksPending_;  ///< the running retrain's inputs (its new stacks)
  std::optional<TrainedStyle> trained_;
  std::map<int, std::shared_ptr<const learn::FeatureStack>> stacks_;
  /// Densified strokes per exemplar frame, with the hash of the strokes they were made from.
  std::map<int, std::pair<std::uint64_t, std::shared_ptr<const learn::DenseAnnotation>>> dense_;
  std::uint64_t seenRevision_ = ~std::uint64_t(0);
  std::chrono::steady_clock::time_point lastEdit_;
  bool dirty_ = false;
  bool selectNext_ = true;
  std::string error_;
  bool failed_ = false;
  struct ValidationResult;
  std::unique_ptr<Job<ValidationResult>> validationJob_;
  std::optional<ValidationCheck> validation_;
  std::optional<int> previewInFlight_;
  std::map<int, PaintedPreview> previews_;
  std::optional<StyleSnapshot> snapshot_;
  std::uint64_t snapshotSerial_ = 0;  ///< grows with each snapshot (its previews' settings serial)
  std::map<int, PaintedPreview> snapshotPreviews_;
  bool compareWanted_ = false;
  int previewWidth_ = 512;
  LoopTimings timings_;
};

}  // namespace plume::ui
