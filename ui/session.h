#pragma once
/// What the app has open and the jobs that open, make and save it: a project (as a Document),
/// its scene, its feature views, or a bare scene waiting to become a project. Everything slow —
/// reading the project, opening (or simulating) the scene, making a project with exemplar
/// selection, saving — runs as a background Job; poll() takes their results on the UI thread.
/// No window and no GL: tests and replays drive a Session directly.
#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "project/new_project.h"
#include "scene/scene.h"
#include "ui/document.h"
#include "ui/feature_views.h"
#include "ui/job.h"

namespace plume::ui {

/// True when `path` is a folder holding a project manifest.
bool isProjectFolder(const std::filesystem::path& path);

/// Where a Save As may write: a new or empty folder, or one holding a Plume project (which the
/// caller confirms first). Returns the reason when it may not ("" when it may).
std::string saveAsRefusal(const std::filesystem::path& dir);

/// A project made ready for editing: colour layers as RGBA (an RGB layer gets alpha 1, which is
/// how training reads it) and masks as one channel, so every tool sees one layout.
void normalizeLayers(project::Project& project);

/// The scene spec of `project` (saved in `from`) rewritten for a project saved in `to`: builtin
/// specs unchanged, absolute paths unchanged, relative paths re-based.
std::string rebasedScene(const std::string& scene, const std::filesystem::path& from, const std::filesystem::path& to);

/// The recovery copy of a project's unsaved work: `PROJECT/.recovery` (a complete project, saved
/// crash-safely like the project itself; the project's own saves never touch it).
std::filesystem::path recoveryFolder(const std::filesystem::path& projectDir);

/// True when the recovery copy holds edits of a project state other than the one saved now (its
/// `based_on` stamp, a hash of the manifest it started from, differs): the project was saved after
/// the copy was made, and the process died before removing it. Opening removes such a copy
/// instead of offering it. A copy without a stamp is never stale.
bool recoveryIsStale(const std::filesystem::path& projectDir);

/// A message for the artist: shown in the error modal (errors) or the status line.
struct SessionMessage {
  bool error = false;
  std::string title;
  std::string text;
};

class Session {
 public:
  /// `wake` is called from job threads when a job ends (the app posts an empty event).
  explicit Session(std::function<void()> wake = {});
  ~Session();

  /// Opens a project folder, or a scene (a scene file, a scene folder or builtin:NAME) that
  /// then waits for createProject. Replaces what was open; the caller asks about unsaved
  /// changes first.
  void open(const std::string& path);
  /// Makes a project for `sceneSpec` in `dir` (exemplar selection in the background, with
  /// progress and cancel), then opens it.
  void createProject(const std::string& sceneSpec, const std::filesystem::path& dir,
                     const project::NewProjectOptions& options);
  /// Saves the open project into its folder (or, with `dir`, into that folder: Save As).
  void save(std::optional<std::filesystem::path> dir = std::nullopt);
  /// Closes what is open (cancelling its jobs).
  void close();
  /// Cancels the project creation or opening in progress.
  void cancelOpening();

  /// Takes finished jobs' results; returns what to tell the artist.
  std::vector<SessionMessage> poll();

  Document* document() { return document_.get(); }
  const Document* document() const { return document_.get(); }
  /// The scene once it has opened (the project's, or the bare scene), else null.
  const std::shared_ptr<const scene::Scene>& scene() const { return scene_; }
  /// The spec of the scene that is open or opening ("" when none).
  const std::string& sceneSpec() const { return sceneSpec_; }
  /// A bare scene is open (no project): the app offers to make a project for it.
  bool bareScene() const { return !document_ && !sceneSpec_.empty() && !creating(); }
  FeatureViewStore& features() { return features_; }
  const FeatureViewStore& features() const { return features_; }
  /// Draft frames, for the quick previews of frames that are not exemplars.
  FeatureViewStore& draftFeatures() { return draft_; }
  const FeatureViewStore& draftFeatures() const { return draft_; }

  bool opening() const { return loadJob_ != nullptr || sceneJob_ != nullptr || deferredScene_.has_value(); }
  bool creating() const { return createJob_ != nullptr; }
  bool saving() const { return saveJob_ != nullptr; }

  /// Autosave: call once per UI frame. Once the project has had unsaved changes for
  /// `autosaveSeconds` (counted from the first change since the last copy), writes a recovery
  /// copy of a snapshot on a job (not while `interacting`: a drag in progress). A save, closing
  /// the project or quitting removes the copy; a crash leaves it, and the next open offers it.
  void autosave(bool interacting);
  double autosaveSeconds = 30.0;
  /// The document revision the last recovery copy holds (0: none written).
  std::uint64_t recoveredRevision() const { return recoveredRevision_; }
  /// Opening a project found a recovery copy: when it was written (for the prompt).
  std::optional<std::string> recoveryOffer() const { return recoveryOffer_; }
  /// Replaces the open document with the recovery copy (modified, to be saved), or drops the copy.
  void restoreRecovery();
  void discardRecovery();
  /// Any job running (features included).
  bool busy() const;
  /// One line per running job: what it does and how far it is.
  std::vector<std::string> activity() const;
  /// Seconds from the end of each job taken so far to the poll() that took it (how soon the UI
  /// shows a finished job), oldest first.
  const std::vector<double>& jobLatencies() const { return latencies_; }
  /// The last successful save's folder and time (seconds since epoch), for the status line.
  std::optional<std::filesystem::path> lastSaved() const { return lastSaved_; }

 private:
  struct Loaded {
    std::filesystem::path dir;
    project::Project project;
  };
  struct Saved {
    std::filesystem::path dir;
    std::uint64_t state = 0;
    std::filesystem::path from;  ///< the folder the document was in (Save As: another one)
  };
  void startScene(const std::string& spec);
  template <class T>
  void noteLatency(const Job<T>& job) {
    latencies_.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - job.finishedAt()).count());
  }
  void pollLoad(std::vector<SessionMessage>& out);
  void pollScene(std::vector<SessionMessage>& out);
  void pollCreate(std::vector<SessionMessage>& out);
  void pollSave(std::vector<SessionMessage>& out);
  void pollRecovery(std::vector<SessionMessage>& out);
  void removeRecovery(const std::filesystem::path& dir);

  std::function<void()> wake_;
  std::unique_ptr<Document> document_;
  std::shared_ptr<const scene::Scene> scene_;
  std::string sceneSpec_;
  /// The project's scene waits until the first exemplar's view is up (or the features need it),
  /// so opening it does not compete with reading the cached features.
  std::optional<std::string> deferredScene_;
  std::chrono::steady_clock::time_point deferredSince_;
  FeatureViewStore features_;
  FeatureViewStore draft_;
  std::unique_ptr<Job<std::uint64_t>> recoveryJob_;  ///< writing a recovery copy (its revision)
  std::uint64_t recoveredRevision_ = 0;
  std::optional<std::chrono::steady_clock::time_point> unsavedSince_;
  std::optional<std::string> recoveryOffer_;
  std::unique_ptr<Job<Loaded>> loadJob_;
  std::unique_ptr<Job<scene::Scene>> sceneJob_;
  std::unique_ptr<Job<std::filesystem::path>> createJob_;
  std::unique_ptr<Job<Saved>> saveJob_;
  std::optional<std::filesystem::path> lastSaved_;
  std::vector<double> latencies_;
};

}  // namespace plume::ui
