#pragma once
/// The painted timeline (issue 13): in the background the temporally coherent sequence of the
/// shot is painted from its first frame on at preview quality — strokes carried over from frame to
/// frame as `plume-cli render` does (project::ShotPainter) — while the artist keeps working.
///
/// - Features: a low-priority job (one thread, nice 19) computes the shot's missing draft features
///   (project::ensureDraftFeatures: the draft preset at half the project's width, standardised
///   with the project's statistics; about 8× faster than the project's own) in frame order, so the
///   sequence can follow right behind it. The export renders from the project's own features.
/// - Painting: a frame's features are read, transferred and given strokes on a CPU job (cancelled
///   when the artist edits), then painted on the GL worker — one frame per job, so a quick
///   preview posted meanwhile runs before the next sequence frame — while the CPU job prepares the
///   next frame.
/// - A new style (a retrain) or new render settings make every painted frame stale (still shown,
///   marked) and restart the sequence from the first frame.
/// - Painted frames are kept as textures under a memory budget (least recently shown dropped
///   first), so scrubbing shows them at once.
/// UI thread only, except what the jobs share under the mutex.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "gpu/gl_objects.h"
#include "learn/style.h"
#include "project/project.h"
#include "project/frame_render.h"
#include "project/render.h"
#include "scene/scene.h"
#include "ui/document.h"
#include "ui/job.h"
#include "util/memory_budget.h"

namespace plume::ui {

class GpuWorker;

/// What the timeline shows of a frame.
enum class FrameState : std::uint8_t {
  None,      ///< not painted
  Quick,     ///< a quick preview of the current style (the frame alone)
  Coherent,  ///< painted in the coherent sequence with the current style
  Stale,     ///< painted with an older style or settings
};

class SequencePainter {
 public:
  SequencePainter(GpuWorker* worker, std::function<void()> wake);
  ~SequencePainter();
  SequencePainter(const SequencePainter&) = delete;
  SequencePainter& operator=(const SequencePainter&) = delete;

  /// Forgets the shot (another project, or none).
  void reset();

  /// Call once per UI frame. `style` and `settings` (the preview's) are current; `styleSerial`
  /// changes whenever either does. Starts the feature job and the next frame's painting, adopts
  /// finished frames. Does nothing while `enabled` is false or without a style.
  void update(Document& document, const std::shared_ptr<const scene::Scene>& scene,
              std::shared_ptr<const learn::Style> style, const project::RenderSettings* settings,
              std::uint64_t styleSerial, bool enabled);

  /// Cancels the frame being painted (an edit's preview comes first; its new style restarts the
  /// sequence anyway).
  void interrupt();

  /// The painted texture of `frame` (coherent or stale), or null; marks it recently shown.
  const gpu::Texture2D* frame(int frame);
  bool current(int frame) const;  ///< painted with the current style
  FrameState state(int frame) const;
  /// Frames painted per second over the current style's sequence so far, from the first frame
  /// adopted to the last (0 before two frames).
  double framesPerSecond() const;
  /// What runs: "features 40/120", "painting frame 12"; "" when idle.
  std::string activity() const;
  bool busy() const;
  std::size_t textureBytes() const { return bytes_; }
  /// Painted frames kept, bytes of RGBA8: a share of the process's memory budget, at most 256 MiB,
  /// counted against it while held.
  std::size_t budgetBytes = memory::share(0.05, std::uint64_t(256) << 20);

 private:
  struct Shared;
  struct Painted {
    gpu::Texture2D texture;
    std::uint64_t serial = 0;
  };
  void startFeatures(const std::filesystem::path& dir, const std::shared_ptr<const project::Project>& project,
                     const std::shared_ptr<const scene::Scene>& scene);
  void postFrame(std::shared_ptr<project::ShotPainter::Prepared> prepared,
                 std::shared_ptr<const project::ShotPainter> shot);
  void adopt();
  struct PaintResult;
  void adoptOne(PaintResult& result);
  void trim();

  GpuWorker* worker_;
  std::function<void()> wake_;
  std::shared_ptr<Shared> shared_;
  using Prepared = std::shared_ptr<project::ShotPainter::Prepared>;
  void startPrepare(int frame, const std::filesystem::path& dir);
  void pollPrepare();

  std::unique_ptr<Job<bool>> featureJob_;
  bool featuresTaken_ = false;
  std::uint64_t serial_ = 0;       ///< the style the sequence paints with
  std::uint64_t generation_ = 0;   ///< grows with reset(): results of an earlier shot are ignored
  std::shared_ptr<project::ShotPainter> shot_;  ///< its stroke history (prepare jobs only touch it)
  std::optional<int> next_;        ///< the next frame to prepare
  std::unique_ptr<Job<Prepared>> prepareJob_;
  std::vector<std::unique_ptr<Job<Prepared>>> retired_;  ///< cancelled prepare jobs ending
  int paintsInFlight_ = 0;         ///< frames posted to the GL worker, not adopted yet
  std::optional<project::RenderSettings> settings_;  ///< the preview's, for the painter
  std::chrono::steady_clock::time_point prepareStarted_;
  bool inFlight_ = false;          ///< a prepare or paint is under way
  int first_ = 1, last_ = 1;
  std::map<int, Painted> painted_;
  std::list<int> recent_;          ///< most recently shown first
  std::size_t bytes_ = 0;
  memory::Account account_;  ///< bytes_, counted against the memory budget
  std::vector<std::chrono::steady_clock::time_point> adoptedAt_;  ///< of the current style's frames
  std::string error_;
};

}  // namespace plume::ui
