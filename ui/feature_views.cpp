#include "ui/feature_views.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "project/train.h"
#include "ui/job.h"
#include "util/error.h"
#include "util/image.h"
#include "util/log.h"

namespace plume::ui {
namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

bool isBasis(const features::FrameFeatures& f, const std::string& name) {
  return f.has(name + ".x") && f.has(name + ".y");
}

std::uint8_t toByte(float v) { return std::uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); }

std::vector<std::uint8_t> toRgba8(const Image& img) {
  std::vector<std::uint8_t> out(std::size_t(img.width) * img.height * 4, 255);
  for (std::size_t i = 0; i < std::size_t(img.width) * img.height; ++i)
    for (int k = 0; k < std::min(3, img.channels); ++k) out[i * 4 + k] = toByte(img.pixels[i * img.channels + k]);
  return out;
}

Image labImage(const features::FrameFeatures& f) {
  const auto& L = f.channel("intensity_l");
  const auto& a = f.channel("intensity_astar");
  const auto& b = f.channel("intensity_bstar");
  Image img(f.width, f.height, 3);
  for (std::size_t i = 0; i < L.size(); ++i) labToSrgb(L[i], a[i], b[i], &img.pixels[i * 3]);
  return img;
}

/// A view's kind from its name alone (before the frame's channels are read).
ViewKind kindFromName(const std::string& name) {
  if (name == "intensity") return ViewKind::Intensity;
  if (name == "lab") return ViewKind::Lab;
  const auto ends = [&](const char* s) {
    const std::string t(s);
    return name.size() > t.size() && name.compare(name.size() - t.size(), t.size(), t) == 0;
  };
  return ends("_para") || ends("_perp") ? ViewKind::Basis : ViewKind::Scalar;
}

/// True when `preview` exists and is at least as new as the frame's features.
bool freshPreview(const std::filesystem::path& preview, const std::filesystem::path& exr) {
  std::error_code ec1, ec2;
  const auto tp = std::filesystem::last_write_time(preview, ec1);
  const auto te = std::filesystem::last_write_time(exr, ec2);
  return !ec1 && !ec2 && tp >= te;
}

/// The view as the cache's preview picture (no range: the legend follows from the features).
FeatureView viewFromPreview(const std::filesystem::path& preview, const std::string& name) {
  const auto t0 = Clock::now();
  const Image img = readImage(preview);
  FeatureView v{.name = name, .kind = kindFromName(name), .width = img.width, .height = img.height};
  v.rgba = toRgba8(img);
  v.seconds = seconds(t0);
  return v;
}

/// Keeps a made view in the cache for the next time the frame is opened; a read-only project
/// folder only loses that speed-up.
void cachePreview(const std::filesystem::path& preview, const std::filesystem::path& exr, const FeatureView& v) {
  if (freshPreview(preview, exr)) return;
  try {
    Image img(v.width, v.height, 3);
    for (std::size_t i = 0; i < std::size_t(v.width) * v.height; ++i)
      for (int k = 0; k < 3; ++k) img.pixels[i * 3 + k] = float(v.rgba[i * 4 + k]) / 255.0f;
    writeImage(preview, img);
  } catch (const std::exception& e) {
    log::debug("feature view not cached: {}", e.what());
  }
}

}  // namespace

void labToSrgb(double L, double a, double b, float rgb[3]) {
  if (!std::isfinite(L) || !std::isfinite(a) || !std::isfinite(b)) L = a = b = 0.0;
  const double fy = (L + 16.0) / 116.0, fx = fy + a / 500.0, fz = fy - b / 200.0;
  auto inv = [](double t) { return t > 6.0 / 29.0 ? t * t * t : 3.0 * (6.0 / 29.0) * (6.0 / 29.0) * (t - 4.0 / 29.0); };
  const double X = 0.95047 * inv(fx), Y = inv(fy), Z = 1.08883 * inv(fz);
  const double lin[3] = {3.2404542 * X - 1.5371385 * Y - 0.4985314 * Z, -0.9692660 * X + 1.8760108 * Y + 0.0415560 * Z,
                         0.0556434 * X - 0.2040259 * Y + 1.0572252 * Z};
  for (int k = 0; k < 3; ++k) rgb[k] = std::clamp(linearToSrgb(float(std::max(0.0, lin[k]))), 0.0f, 1.0f);
}

std::vector<std::string> viewNames(const features::FrameFeatures& f) {
  std::vector<std::string> names, bases;
  if (f.has("intensity_r") && f.has("intensity_g") && f.has("intensity_b")) names.push_back("intensity");
  if (f.has("intensity_l") && f.has("intensity_astar") && f.has("intensity_bstar")) names.push_back("lab");
  for (const auto& [name, values] : f.channels) {
    const auto dot = name.rfind('.');
    if (dot == std::string::npos) {
      names.push_back(name);
    } else if (name.substr(dot) == ".x" && isBasis(f, name.substr(0, dot))) {
      bases.push_back(name.substr(0, dot));
    }
  }
  names.insert(names.end(), bases.begin(), bases.end());
  return names;
}

ViewKind viewKind(const features::FrameFeatures& f, const std::string& name) {
  if (name == "intensity") return ViewKind::Intensity;
  if (name == "lab") return ViewKind::Lab;
  return isBasis(f, name) ? ViewKind::Basis : ViewKind::Scalar;
}

FeatureView makeView(const features::FrameFeatures& f, const std::string& name) {
  const auto t0 = Clock::now();
  FeatureView v;
  v.name = name;
  v.kind = viewKind(f, name);
  v.width = f.width;
  v.height = f.height;
  Image img;
  switch (v.kind) {
    case ViewKind::Intensity: img = features::previewIntensity(f); break;
    case ViewKind::Lab: img = labImage(f); break;
    case ViewKind::Basis: img = features::previewBasis(f, name); break;
    case ViewKind::Scalar:
      if (!f.has(name)) throw InputError(fmt::format("frame {} has no feature channel '{}'", f.frame, name));
      img = features::previewChannel(f, name);
      v.range = features::previewRange(f, name);
      break;
  }
  v.rgba = toRgba8(img);
  v.seconds = seconds(t0);
  return v;
}

// ---- FeatureViewStore ----------------------------------------------------------------------

FeatureViewStore::FeatureViewStore(std::function<void()> wake, FeatureSet set) : wake_(std::move(wake)), set_(set) {
  thread_ = std::thread([this] { run(); });
}

FeatureViewStore::~FeatureViewStore() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    cancel_.cancel();
  }
  cv_.notify_all();
  thread_.join();
}

void FeatureViewStore::setProject(std::filesystem::path dir, std::shared_ptr<const project::Project> project,
                                  std::shared_ptr<const scene::Scene> scene) {
  {
    std::lock_guard lock(mutex_);
    cancel_.cancel();
    cancel_ = CancelToken();
    ++generation_;
    dir_ = std::move(dir);
    project_ = std::move(project);
    scene_ = std::move(scene);
    queue_.clear();
    wanted_.clear();
    published_.clear();
  }
  frames_.clear();
  errors_.clear();
  requestedAt_.clear();
}

void FeatureViewStore::setScene(std::shared_ptr<const scene::Scene> scene) {
  {
    std::lock_guard lock(mutex_);
    scene_ = std::move(scene);
  }
  // Frames that failed for want of the scene are asked for again.
  for (auto it = errors_.begin(); it != errors_.end();) {
    const int f = it->first;
    it = errors_.erase(it);
    requestedAt_.erase(f);
    request(f);
  }
}

void FeatureViewStore::request(int frame, const std::string& view) {
  lastAsked_[frame] = ++asked_;
  const auto loaded = frames_.find(frame);
  if (loaded != frames_.end() && (view.empty() || loaded->second.views.count(view) || loaded->second.complete()))
    return;
  if (errors_.count(frame)) return;
  std::lock_guard lock(mutex_);
  if (!view.empty()) wanted_[frame] = view;
  if (requestedAt_.count(frame) && loaded == frames_.end()) return;  // queued or loading already
  if (!requestedAt_.count(frame)) {
    requestedAt_[frame] = std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
    queue_.push_back(frame);
    cv_.notify_all();
  }
}

bool FeatureViewStore::poll() {
  std::vector<Published> got;
  {
    std::lock_guard lock(mutex_);
    got.swap(published_);
  }
  for (Published& p : got) {
    if (!p.error.empty()) {
      errors_[p.frame] = p.error;
      frames_.erase(p.frame);
      continue;
    }
    LoadedFrame& f = frames_[p.frame];
    f.frame = p.frame;
    if (p.features) f.features = std::move(p.features);
    if (p.stats) f.stats = std::move(p.stats);
    if (!p.names.empty()) f.names = std::move(p.names);
    if (p.view) {
      if (f.views.empty() && requestedAt_.count(p.frame))
        f.loadSeconds = std::chrono::duration<double>(Clock::now().time_since_epoch()).count() - requestedAt_[p.frame];
      f.views[p.view->name] = std::move(p.view);
    }
  }
  if (!got.empty()) trim();
  return !got.empty();
}

namespace {

std::size_t frameBytes(const LoadedFrame& f) {
  std::size_t n = 0;
  if (f.features)
    for (const auto& [name, values] : f.features->channels) n += values.size() * sizeof(float);
  for (const auto& [name, view] : f.views) n += view->rgba.size();
  return n;
}

}  // namespace

void FeatureViewStore::pin(std::set<int> frames) { pinned_ = std::move(frames); }

void FeatureViewStore::trim() {
  bytes_ = 0;
  for (const auto& [frame, f] : frames_) bytes_ += frameBytes(f);
  while (bytes_ > budgetBytes) {
    // The least recently asked for frame that is not pinned, nor still loading.
    std::optional<int> victim;
    for (const auto& [frame, f] : frames_) {
      if (pinned_.count(frame) || busyFrame() == frame) continue;
      if (!victim || lastAsked_[frame] < lastAsked_[*victim]) victim = frame;
    }
    if (!victim) break;
    bytes_ -= frameBytes(frames_.at(*victim));
    frames_.erase(*victim);
    std::lock_guard lock(mutex_);
    requestedAt_.erase(*victim);
    wanted_.erase(*victim);
  }
  account_.set(bytes_);
}

const LoadedFrame* FeatureViewStore::frame(int frame) const {
  auto it = frames_.find(frame);
  return it == frames_.end() || it->second.views.empty() ? nullptr : &it->second;
}

std::string FeatureViewStore::error(int frame) const {
  auto it = errors_.find(frame);
  return it == errors_.end() ? std::string() : it->second;
}

bool FeatureViewStore::busy() const {
  std::lock_guard lock(mutex_);
  return busyFrame_.has_value() || !queue_.empty();
}

std::optional<int> FeatureViewStore::busyFrame() const {
  std::lock_guard lock(mutex_);
  return busyFrame_;
}

JobProgress FeatureViewStore::progress() const {
  std::lock_guard lock(mutex_);
  return progress_;
}

bool FeatureViewStore::computing() const {
  std::lock_guard lock(mutex_);
  return computing_;
}

bool FeatureViewStore::stale(std::uint64_t generation) const {
  std::lock_guard lock(mutex_);
  return generation != generation_ || stopping_;
}

void FeatureViewStore::publish(Published p, std::uint64_t generation) {
  {
    std::lock_guard lock(mutex_);
    if (generation != generation_) return;
    published_.push_back(std::move(p));
  }
  if (wake_) wake_();
}

void FeatureViewStore::run() {
  setThisThreadNice(priority::kEdit);  // what the canvas waits for, below the UI thread
  for (;;) {
    int frame = 0;
    std::filesystem::path dir;
    std::shared_ptr<const project::Project> project;
    std::shared_ptr<const scene::Scene> scene;
    std::uint64_t generation = 0;
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      frame = queue_.front();
      queue_.pop_front();
      dir = dir_;
      project = project_;
      scene = scene_;
      generation = generation_;
      busyFrame_ = frame;
      progress_ = {0.0, "reading features"};
    }
    try {
      loadFrame(frame, dir, project, scene, generation);
    } catch (const Cancelled&) {
    } catch (const std::exception& e) {
      log::warn("features of frame {}: {}", frame, e.what());
      publish({.frame = frame, .error = e.what()}, generation);
    }
    std::lock_guard lock(mutex_);
    busyFrame_.reset();
    computing_ = false;
    progress_ = {};
  }
}

void FeatureViewStore::loadFrame(int frame, const std::filesystem::path& dir,
                                 const std::shared_ptr<const project::Project>& project,
                                 const std::shared_ptr<const scene::Scene>& scene, std::uint64_t generation) {
  RunContext ctx;
  {
    std::lock_guard lock(mutex_);
    ctx.cancel = cancel_;
  }
  ctx.progress = [this](double fraction, std::string_view stage) {
    std::lock_guard lock(mutex_);
    progress_ = {fraction, std::string(stage)};
  };
  const bool draft = set_ == FeatureSet::Draft;
  const std::filesystem::path folder = draft ? project::draftFeatureFolder(dir) : project::featureFolder(dir);
  const bool stored = std::filesystem::exists(features::featureMetadataPath(folder, frame));
  // A project frame a transfer computed only the style's layers of gets the rest for the views.
  const bool partial =
      stored && !draft && scene && !project::missingFeatures(dir, *project, *scene, frame).empty();
  if (!stored || partial) {
    if (!scene) throw InputError("the scene is still opening; the features follow once it has", {.frame = frame});
    {
      std::lock_guard lock(mutex_);
      computing_ = true;
    }
    if (draft) {  // standardised with the project's statistics: a frame of its own features makes them
      if (!std::filesystem::exists(project::featureFolder(dir) / "shot_stats.json"))
        project::ensureFeatures(dir, *project, *scene, {frame}, ctx);
      project::ensureDraftFeatures(dir, *project, *scene, {frame}, ctx);
    } else {
      project::ensureFeatures(dir, *project, *scene, {frame}, ctx);
    }
  }
  const std::filesystem::path exr = features::featureImagePath(folder, frame);
  std::string wanted;
  {
    std::lock_guard lock(mutex_);
    if (auto it = wanted_.find(frame); it != wanted_.end()) wanted = it->second;
  }
  // The view asked for, from the cache's preview picture when it has a fresh one: shown before
  // the frame's channels are decoded.
  if (!wanted.empty() && freshPreview(features::featurePreviewPath(folder, wanted, frame), exr)) {
    try {
      publish({.frame = frame,
               .view = std::make_shared<const FeatureView>(
                   viewFromPreview(features::featurePreviewPath(folder, wanted, frame), wanted))},
              generation);
    } catch (const std::exception& e) {
      log::debug("cached feature view unreadable: {}", e.what());
    }
  }
  ctx.report(0.0, "reading features");
  const auto t0 = Clock::now();
  json::Json meta;
  auto f = std::make_shared<const features::FrameFeatures>(features::readFeatureFrame(folder, frame, &meta));
  std::shared_ptr<const features::StandardizationStats> stats;
  if (meta.contains("standardization"))
    stats = std::make_shared<const features::StandardizationStats>(
        meta.at("standardization").get<features::StandardizationStats>());
  const double readSeconds = seconds(t0);
  std::vector<std::string> names = viewNames(*f);
  std::string first = std::find(names.begin(), names.end(), wanted) != names.end() ? wanted : std::string();
  if (first.empty()) first = names.empty() ? std::string() : names.front();
  if (first.empty()) throw InputError(fmt::format("frame {} has no feature channels", frame), {.frame = frame});
  auto view = std::make_shared<const FeatureView>(makeView(*f, first));
  log::info("features of frame {}: read in {:.2f} s, view '{}' made in {:.2f} s", frame, readSeconds, first,
            view->seconds);
  publish({.frame = frame, .features = f, .stats = stats, .names = names, .view = view}, generation);
  cachePreview(features::featurePreviewPath(folder, first, frame), exr, *view);
  if (draft) return;  // draft frames are for previews: the first view is all they show
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == first) continue;
    ctx.cancel.check();
    if (stale(generation)) return;
    ctx.report(double(i) / double(names.size()), "making feature views");
    auto made = std::make_shared<const FeatureView>(makeView(*f, names[i]));
    publish({.frame = frame, .view = made}, generation);
    cachePreview(features::featurePreviewPath(folder, names[i], frame), exr, *made);
  }
}

}  // namespace plume::ui
