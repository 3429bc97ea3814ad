#include "ui/session.h"

#include <chrono>

#include <fmt/chrono.h>
#include <fmt/format.h>

#include "util/error.h"
#include "util/fs.h"
#include "util/hash.h"
#include "util/log.h"

namespace plume::ui {
namespace {

std::string percent(const JobProgress& p) {
  return p.stage.empty() ? std::string() : fmt::format(": {} {:.0f}%", p.stage, 100.0 * p.fraction);
}

SessionMessage errorMessage(std::string title, const std::exception& e) {
  log::error("{}: {}", title, e.what());
  return {.error = true, .title = std::move(title), .text = e.what()};
}

}  // namespace

bool isProjectFolder(const std::filesystem::path& path) {
  std::error_code ec;
  return std::filesystem::is_directory(path, ec) && std::filesystem::exists(project::manifestPath(path), ec);
}

std::string saveAsRefusal(const std::filesystem::path& dir) {
  std::error_code ec;
  if (dir.empty()) return "no folder given";
  if (!std::filesystem::exists(dir, ec)) return {};
  if (!std::filesystem::is_directory(dir, ec)) return fmt::format("'{}' is a file, not a folder", dir.string());
  if (isProjectFolder(dir)) return {};
  if (std::filesystem::directory_iterator(dir, ec) != std::filesystem::directory_iterator())
    return fmt::format("'{}' is not empty and holds no Plume project: choose a new or empty folder", dir.string());
  return {};
}

void normalizeLayers(project::Project& p) {
  for (auto& e : p.exemplars) {
    if (!e.color.empty() && e.color.channels != 4) {
      Image rgba(e.color.width, e.color.height, 4, 1.0f);
      for (std::size_t i = 0; i < std::size_t(e.color.width) * e.color.height; ++i)
        for (int k = 0; k < std::min(e.color.channels, 4); ++k)
          rgba.pixels[i * 4 + k] = e.color.pixels[i * e.color.channels + k];
      if (e.color.channels == 1)  // grey: the one channel is the colour
        for (std::size_t i = 0; i < std::size_t(e.color.width) * e.color.height; ++i)
          rgba.pixels[i * 4 + 1] = rgba.pixels[i * 4 + 2] = rgba.pixels[i * 4];
      e.color = std::move(rgba);
    }
    if (!e.mask.empty() && e.mask.channels != 1) {
      Image m(e.mask.width, e.mask.height, 1);
      for (std::size_t i = 0; i < m.pixels.size(); ++i) m.pixels[i] = e.mask.pixels[i * e.mask.channels];
      e.mask = std::move(m);
    }
  }
}

std::string rebasedScene(const std::string& scene, const std::filesystem::path& from, const std::filesystem::path& to) {
  if (scene.rfind("builtin:", 0) == 0 || std::filesystem::path(scene).is_absolute()) return scene;
  const std::filesystem::path target = std::filesystem::absolute(from / scene).lexically_normal();
  std::error_code ec;
  const auto rel = std::filesystem::relative(target, std::filesystem::absolute(to), ec);
  return !ec && !rel.empty() ? rel.string() : target.string();
}

Session::Session(std::function<void()> wake) : wake_(wake), features_(wake), draft_(wake, FeatureSet::Draft) {}

Session::~Session() { close(); }

void Session::close() {
  recoveryJob_.reset();  // a copy in flight finishes first (the job's destructor joins it)
  // Closing normally (or quitting) drops this session's recovery copy; an offer not answered
  // yet stays for the next open.
  if (document_ && !recoveryOffer_) removeRecovery(document_->dir());
  recoveryOffer_.reset();
  recoveredRevision_ = 0;
  unsavedSince_.reset();
  loadJob_.reset();
  sceneJob_.reset();
  deferredScene_.reset();
  createJob_.reset();
  saveJob_.reset();  // a save in flight finishes first: the job's destructor joins it
  document_.reset();
  scene_.reset();
  sceneSpec_.clear();
  features_.setProject({}, nullptr, nullptr);
  draft_.setProject({}, nullptr, nullptr);
}

void Session::cancelOpening() {
  if (createJob_) createJob_->cancel();
  if (loadJob_) loadJob_->cancel();
  if (sceneJob_) sceneJob_->cancel();
}

void Session::startScene(const std::string& spec) {
  sceneSpec_ = spec;
  sceneJob_ = std::make_unique<Job<scene::Scene>>(
      "opening the scene", [spec](const RunContext& ctx) { return scene::openScene(spec, ctx); }, wake_);
}

void Session::open(const std::string& path) {
  close();
  if (isProjectFolder(path)) {
    const std::filesystem::path dir = std::filesystem::absolute(path).lexically_normal();
    loadJob_ = std::make_unique<Job<Loaded>>(
        "reading the project",
        [dir](const RunContext&) {
          Loaded l{dir, project::loadProject(dir)};
          normalizeLayers(l.project);
          return l;
        },
        wake_);
    return;
  }
  startScene(path);
}

void Session::createProject(const std::string& spec, const std::filesystem::path& dir,
                            const project::NewProjectOptions& options) {
  const std::string sceneSpec = spec;  // `spec` may be sceneSpec_, which close() clears
  close();
  createJob_ = std::make_unique<Job<std::filesystem::path>>(
      "making the project (exemplar selection)",
      [sceneSpec, dir, options](const RunContext& ctx) {
        project::createProject(sceneSpec, dir, options, ctx);
        return dir;
      },
      wake_);
}

void Session::save(std::optional<std::filesystem::path> dir) {
  if (!document_ || saveJob_) return;
  const std::filesystem::path target = dir ? std::filesystem::absolute(*dir).lexically_normal() : document_->dir();
  std::shared_ptr<const project::Project> snapshot = document_->snapshot();
  if (target != document_->dir()) {
    auto moved = std::make_shared<project::Project>(*snapshot);
    moved->scene = rebasedScene(snapshot->scene, document_->dir(), target);
    snapshot = std::move(moved);
  }
  const std::uint64_t state = document_->history().stateId();
  saveJob_ = std::make_unique<Job<Saved>>(
      "saving",
      [snapshot, target, state, from = document_->dir()](const RunContext&) {
        if (const std::string why = saveAsRefusal(target); !why.empty()) throw InputError(why, {.file = target.string()});
        project::saveProject(target, *snapshot);
        return Saved{target, state, from};
      },
      wake_);
}

bool Session::busy() const { return opening() || creating() || saving() || features_.busy() || draft_.busy(); }

std::vector<std::string> Session::activity() const {
  std::vector<std::string> out;
  if (loadJob_) out.push_back(loadJob_->name() + percent(loadJob_->progress()));
  if (sceneJob_ || deferredScene_)
    out.push_back(fmt::format("opening {}{}", sceneSpec_, sceneJob_ ? percent(sceneJob_->progress()) : ""));
  if (createJob_) out.push_back(createJob_->name() + percent(createJob_->progress()));
  if (saveJob_) out.push_back("saving");
  if (auto f = features_.busyFrame())
    out.push_back(fmt::format("features of frame {}{}{}", *f, features_.computing() ? " (computing)" : "",
                              percent(features_.progress())));
  if (auto f = draft_.busyFrame())
    out.push_back(fmt::format("draft features of frame {}{}{}", *f, draft_.computing() ? " (computing)" : "",
                              percent(draft_.progress())));
  return out;
}

std::vector<SessionMessage> Session::poll() {
  std::vector<SessionMessage> out;
  pollLoad(out);
  if (deferredScene_) {
    const bool firstViewUp = document_ && !document_->project().exemplars.empty() &&
                             features_.frame(document_->project().exemplars.front().frame);
    const bool waitingForScene = document_ && !document_->project().exemplars.empty() &&
                                 !features_.error(document_->project().exemplars.front().frame).empty();
    if (!document_ || document_->project().exemplars.empty() || firstViewUp || waitingForScene ||
        std::chrono::steady_clock::now() - deferredSince_ > std::chrono::seconds(3)) {
      startScene(*deferredScene_);
      deferredScene_.reset();
    }
  }
  pollScene(out);
  pollCreate(out);
  pollSave(out);
  pollRecovery(out);
  features_.poll();
  draft_.poll();
  return out;
}

void Session::pollLoad(std::vector<SessionMessage>& out) {
  if (!loadJob_ || !loadJob_->done()) return;
  noteLatency(*loadJob_);
  try {
    Loaded l = loadJob_->take();
    loadJob_.reset();
    const std::string spec = project::resolvedScene(l.dir, l.project);
    document_ = std::make_unique<Document>(l.dir, std::move(l.project));
    features_.setProject(document_->dir(), document_->snapshot(), nullptr);
    draft_.setProject(document_->dir(), document_->snapshot(), nullptr);
    out.push_back({.text = "opened " + document_->dir().string()});
    const std::filesystem::path recovery = project::manifestPath(recoveryFolder(l.dir));
    if (std::filesystem::exists(recovery) && recoveryIsStale(l.dir)) {
      // Killed between a save and the copy's removal: the project is newer than the copy.
      log::info("removed the recovery copy {}: the project was saved after it", recoveryFolder(l.dir).string());
      removeRecovery(l.dir);
    }
    if (std::filesystem::exists(recovery)) {
      const auto written = std::chrono::file_clock::to_sys(std::filesystem::last_write_time(recovery));
      recoveryOffer_ = fmt::format("{:%Y-%m-%d %H:%M}", fmt::localtime(std::chrono::system_clock::to_time_t(written)));
    }
    sceneSpec_ = spec;
    deferredScene_ = spec;
    deferredSince_ = std::chrono::steady_clock::now();
  } catch (const Cancelled&) {
    loadJob_.reset();
  } catch (const std::exception& e) {
    loadJob_.reset();
    out.push_back(errorMessage("Could not open the project", e));
  }
}

void Session::pollScene(std::vector<SessionMessage>& out) {
  if (!sceneJob_ || !sceneJob_->done()) return;
  noteLatency(*sceneJob_);
  try {
    scene_ = std::make_shared<const scene::Scene>(sceneJob_->take());
    sceneJob_.reset();
    features_.setScene(scene_);
    draft_.setScene(scene_);
    out.push_back({.text = fmt::format("scene {}: frames {}–{}", sceneSpec_, scene_->frameStart, scene_->frameEnd)});
  } catch (const Cancelled&) {
    sceneJob_.reset();
  } catch (const std::exception& e) {
    sceneJob_.reset();
    if (!document_) sceneSpec_.clear();
    out.push_back(errorMessage(document_ ? "Could not open the project's scene" : "Could not open the scene", e));
  }
}

void Session::pollCreate(std::vector<SessionMessage>& out) {
  if (!createJob_ || !createJob_->done()) return;
  noteLatency(*createJob_);
  try {
    const std::filesystem::path dir = createJob_->take();
    createJob_.reset();
    open(dir.string());
  } catch (const Cancelled&) {
    createJob_.reset();
    out.push_back({.text = "making the project was cancelled"});
  } catch (const std::exception& e) {
    createJob_.reset();
    out.push_back(errorMessage("Could not make the project", e));
  }
}

void Session::pollSave(std::vector<SessionMessage>& out) {
  if (!saveJob_ || !saveJob_->done()) return;
  noteLatency(*saveJob_);
  try {
    const Saved s = saveJob_->take();
    saveJob_.reset();
    if (document_) {
      if (s.dir != document_->dir()) {
        document_->moveTo(s.dir);
        features_.setProject(s.dir, document_->snapshot(), scene_);
        draft_.setProject(s.dir, document_->snapshot(), scene_);
      }
      document_->markSaved(s.state);
    }
    lastSaved_ = s.dir;
    removeRecovery(s.dir);  // the project holds the work now
    if (s.from != s.dir) removeRecovery(s.from);
    recoveredRevision_ = 0;
    unsavedSince_.reset();
    out.push_back({.text = "saved " + s.dir.string()});
  } catch (const std::exception& e) {
    saveJob_.reset();
    out.push_back(errorMessage("Could not save the project", e));
  }
}

std::filesystem::path recoveryFolder(const std::filesystem::path& projectDir) { return projectDir / ".recovery"; }

namespace {

/// The recovery copy's record of the saved project it holds edits of: a hash of that project's
/// manifest ("none" before the first save).
std::filesystem::path basedOnFile(const std::filesystem::path& projectDir) {
  return recoveryFolder(projectDir) / "based_on";
}

std::string manifestStamp(const std::filesystem::path& projectDir) {
  const std::filesystem::path manifest = project::manifestPath(projectDir);
  if (!std::filesystem::exists(manifest)) return "none";
  const std::string text = fs::readText(manifest);
  return fmt::format("{:016x}", hashBytes(text.data(), text.size()));
}

}  // namespace

bool recoveryIsStale(const std::filesystem::path& projectDir) {
  const std::filesystem::path stamp = basedOnFile(projectDir);
  if (!std::filesystem::exists(stamp)) return false;  // a copy from before the stamp: offered
  try {
    return fs::readText(stamp) != manifestStamp(projectDir);
  } catch (const InputError&) {
    return false;  // unreadable: offer it, the artist decides
  }
}

void Session::removeRecovery(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::remove_all(recoveryFolder(dir), ec);
  if (ec) log::warn("could not remove the recovery copy {}: {}", recoveryFolder(dir).string(), ec.message());
}

void Session::autosave(bool interacting) {
  if (!document_ || recoveryOffer_ || !document_->modified()) {
    if (document_ && !document_->modified()) unsavedSince_.reset();
    return;
  }
  const auto now = std::chrono::steady_clock::now();
  if (document_->revision() == recoveredRevision_) return;  // the copy holds this state
  if (!unsavedSince_) unsavedSince_ = now;
  if (recoveryJob_ || saveJob_ || interacting) return;
  if (std::chrono::duration<double>(now - *unsavedSince_).count() < autosaveSeconds) return;
  auto snapshot = std::make_shared<project::Project>(*document_->snapshot());
  const std::filesystem::path dir = document_->dir(), target = recoveryFolder(dir);
  snapshot->scene = rebasedScene(snapshot->scene, dir, target);
  const std::uint64_t revision = document_->revision();
  recoveryJob_ = std::make_unique<Job<std::uint64_t>>(
      "autosave",
      [snapshot, dir, target, revision](const RunContext&) {
        // The stamp first: a copy is never newer than its stamp says it is based on.
        fs::writeTextAtomically(basedOnFile(dir), manifestStamp(dir));
        project::saveProject(target, *snapshot);
        return revision;
      },
      wake_, priority::kSequence);
}

void Session::pollRecovery(std::vector<SessionMessage>& out) {
  if (!recoveryJob_ || !recoveryJob_->done()) return;
  try {
    recoveredRevision_ = recoveryJob_->take();
    unsavedSince_.reset();  // the next copy follows the next change
    if (document_ && !document_->modified()) removeRecovery(document_->dir());  // saved meanwhile
    log::info("autosaved a recovery copy into {}", document_ ? recoveryFolder(document_->dir()).string() : "?");
  } catch (const std::exception& e) {
    out.push_back({.text = std::string("autosave failed: ") + e.what()});
    unsavedSince_ = std::chrono::steady_clock::now();  // tried again later
    log::warn("autosave failed: {}", e.what());
  }
  recoveryJob_.reset();
}

void Session::restoreRecovery() {
  if (!document_ || !recoveryOffer_) return;
  const std::filesystem::path dir = document_->dir(), from = recoveryFolder(dir);
  project::Project recovered = project::loadProject(from);  // InputError names the file
  recovered.scene = rebasedScene(recovered.scene, from, dir);
  normalizeLayers(recovered);
  document_ = std::make_unique<Document>(dir, std::move(recovered));
  document_->markModified();
  features_.setProject(dir, document_->snapshot(), scene_);
  draft_.setProject(dir, document_->snapshot(), scene_);
  recoveryOffer_.reset();  // the copy stays until the work is saved (or the app quits)
  recoveredRevision_ = document_->revision();
}

void Session::discardRecovery() {
  if (!document_ || !recoveryOffer_) return;
  removeRecovery(document_->dir());
  recoveryOffer_.reset();
}

}  // namespace plume::ui
