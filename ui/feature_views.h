#pragma once
/// The feature views the artist paints over: for each exemplar frame, its feature channels from
/// the project's feature cache (`PROJECT/features`, computed in the background when missing),
/// turned into pictures — scalar channels through a perceptual colour map with its range, the
/// intensity tone-mapped, L*a*b* as colour, basis fields as line-integral views — and kept in
/// memory once loaded.
///
/// A store of *draft* frames (FeatureSet::Draft) reads `PROJECT/features/draft` instead
/// (project::ensureDraftFeatures) and makes only the first view: the quick previews of frames
/// that are not exemplars read those.
///
/// One worker thread loads frames in request order. For a frame it first makes the view the
/// canvas asked for and publishes it, then makes the frame's other views one by one, so switching
/// to a view that is already made shows it in the next drawn frame. The UI thread calls poll()
/// each frame to take what the worker published; nothing here touches GL.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "features/feature_io.h"
#include "features/frame_features.h"
#include "features/standardize.h"
#include "project/project.h"
#include "scene/scene.h"
#include "ui/job.h"
#include "util/memory_budget.h"

namespace plume::ui {

enum class ViewKind { Scalar, Intensity, Lab, Basis };

/// One view of one frame: an RGBA8 picture (top row first), ready to upload.
struct FeatureView {
  std::string name;  ///< the channel, "intensity", "lab", or the basis name
  ViewKind kind = ViewKind::Scalar;
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;
  std::optional<features::PreviewRange> range;  ///< scalar views: what the colour map spans
  double seconds = 0.0;                         ///< time it took to make
};

/// The views a frame's channels allow, in menu order: intensity, L*a*b* (when the frame has
/// intensity_l/_astar/_bstar), every scalar channel by name, then every basis field.
std::vector<std::string> viewNames(const features::FrameFeatures& features);
ViewKind viewKind(const features::FrameFeatures& features, const std::string& name);

/// Makes one view. Throws InputError for a name the frame has no channel for.
FeatureView makeView(const features::FrameFeatures& features, const std::string& name);

/// CIE L*a*b* (D65) to sRGB-encoded RGB clamped to [0, 1].
void labToSrgb(double L, double a, double b, float rgb[3]);

/// What is loaded of one frame, as the UI thread sees it.
struct LoadedFrame {
  int frame = 0;
  std::shared_ptr<const features::FrameFeatures> features;
  /// The shot's standardisation statistics from the frame's sidecar (for transfer and training).
  std::shared_ptr<const features::StandardizationStats> stats;
  std::vector<std::string> names;  ///< every view of the frame, viewNames()
  std::map<std::string, std::shared_ptr<const FeatureView>> views;  ///< those made so far
  double loadSeconds = 0.0;  ///< request → first view published
  bool complete() const { return !names.empty() && views.size() == names.size(); }
};

enum class FeatureSet { Project, Draft };

class FeatureViewStore {
 public:
  /// `wake` is called (from the worker) whenever something new is published.
  explicit FeatureViewStore(std::function<void()> wake = {}, FeatureSet set = FeatureSet::Project);
  ~FeatureViewStore();
  FeatureViewStore(const FeatureViewStore&) = delete;
  FeatureViewStore& operator=(const FeatureViewStore&) = delete;

  /// The project whose frames to load: forgets every loaded frame and cancels the work in
  /// progress. `scene` may be null until the scene has opened; frames whose features are
  /// missing from the cache wait for it.
  void setProject(std::filesystem::path dir, std::shared_ptr<const project::Project> project,
                  std::shared_ptr<const scene::Scene> scene);
  /// The scene, once it has opened.
  void setScene(std::shared_ptr<const scene::Scene> scene);

  /// Asks for `frame` (made first: the view `view`, when given). Repeated requests are cheap.
  void request(int frame, const std::string& view = {});
  /// Takes what the worker published since the last call; true when anything changed.
  bool poll();

  /// The frame as loaded so far, or null.
  const LoadedFrame* frame(int frame) const;
  /// The last error of a frame ("" when none).
  std::string error(int frame) const;
  /// Work under way: the frame and what it is doing (features computed, views made).
  bool busy() const;
  std::optional<int> busyFrame() const;
  JobProgress progress() const;
  /// The features of `frame` are computing (not just being read): the cache had none.
  bool computing() const;

  /// Loaded frames are kept within `budgetBytes` (their channels and views): beyond it the least
  /// recently asked for are forgotten (asked for again, they are read again from the cache),
  /// except the pinned ones (the exemplar frames, the current frame).
  void pin(std::set<int> frames);
  std::size_t bytes() const { return bytes_; }
  /// Its share of the process's memory budget (util/memory_budget.h), at most 1.5 GiB; what it
  /// holds is counted against the budget, so jobs are checked against what is left beside it.
  std::size_t budgetBytes = memory::share(0.3, std::uint64_t(1536) << 20);

 private:
  struct Published {
    int frame = 0;
    std::shared_ptr<const features::FrameFeatures> features;
    std::shared_ptr<const features::StandardizationStats> stats;
    std::vector<std::string> names;
    std::shared_ptr<const FeatureView> view;
    std::string error;
    double seconds = 0.0;
  };
  void run();
  void loadFrame(int frame, const std::filesystem::path& dir, const std::shared_ptr<const project::Project>& project,
                 const std::shared_ptr<const scene::Scene>& scene, std::uint64_t generation);
  void publish(Published p, std::uint64_t generation);
  bool stale(std::uint64_t generation) const;

  void trim();
  memory::Account account_;

  std::function<void()> wake_;
  FeatureSet set_ = FeatureSet::Project;
  std::map<int, LoadedFrame> frames_;        // UI thread only
  std::map<int, std::uint64_t> lastAsked_;   // UI thread only: frame → request serial
  std::uint64_t asked_ = 0;
  std::set<int> pinned_;
  std::size_t bytes_ = 0;
  std::map<int, std::string> errors_;        // UI thread only
  std::map<int, double> requestedAt_;        // UI thread only

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<int> queue_;
  std::map<int, std::string> wanted_;  // frame → view to make first
  std::vector<Published> published_;
  std::filesystem::path dir_;
  std::shared_ptr<const project::Project> project_;
  std::shared_ptr<const scene::Scene> scene_;
  std::uint64_t generation_ = 0;
  CancelToken cancel_;
  std::optional<int> busyFrame_;
  JobProgress progress_;
  bool computing_ = false;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace plume::ui
