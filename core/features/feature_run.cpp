#include "features/feature_run.h"

#include <chrono>
#include <cmath>
#include <deque>
#include <optional>
#include <set>

#include "features/feature_catalog.h"
#include "features/feature_io.h"
#include "features/settings_table.h"
#include "features/spectral_smoother.h"
#include "util/fs.h"
#include "util/hash.h"
#include "util/log.h"

namespace plume::features {
namespace {

using json::Json;

/// Bump when the engine's output changes for the same input and settings.
constexpr int kFeatureEngineVersion = 3;

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// A key for the shot statistics: scene, frame range, settings and engine version (not the
/// volume content, which is unknown before the frames are computed; the per-frame sidecars
/// carry content hashes).
std::string shotKey(const scene::Scene& scene, const FeatureRunOptions& o) {
  const Json j = {{"scene", scene.origin},
                  {"frames", {scene.frameStart, scene.frameEnd}},
                  {"fps", scene.fps},
                  {"settings", settingsJson(o.settings)},
                  {"standardization", settingsToJson(o.standardization, standardizationSettingsFields())},
                  {"smoothing", o.bases ? settingsToJson(o.smoothing, smoothingSettingsFields()) : Json()},
                  {"stats_step", o.statsStep},
                  {"engine", kFeatureEngineVersion}};
  const std::string text = j.dump();
  return fmt::format("{:016x}", hashBytes(text.data(), text.size()));
}

template <typename T>
std::uint64_t hashVector(const std::vector<T>& v, std::uint64_t seed) {
  return v.empty() ? seed : hashBytes(v.data(), v.size() * sizeof(T), seed);
}

/// Content hash of a frame's inputs: the prepared extinction, albedo, emission and temperature
/// (the camera and lights enter through the scene key and settings).
std::string frameInputHash(const FrameFeatures& f, const std::string& shot) {
  std::uint64_t h = hashBytes(shot.data(), shot.size(), std::uint64_t(f.frame));
  if (f.volume) {
    h = hashVector(f.volume->sigma, h);
    h = hashVector(f.volume->albedo, h);
    h = hashVector(f.volume->emission, h);
    h = hashVector(f.volume->temperature, h);
    h = hashVector(f.volume->blackbodyTemperature, h);
  }
  return fmt::format("{:016x}", h);
}

/// Per-channel [min, max] and non-finite counts, merged over frames.
struct RangeTable {
  Json table = Json::object();
  std::int64_t nonFinite = 0;

  void add(const std::map<std::string, std::vector<float>>& channels) {
    for (const auto& [name, values] : channels) {
      double lo = 1e300, hi = -1e300;
      std::int64_t bad = 0;
      for (float v : values) {
        if (!std::isfinite(v)) {
          ++bad;
          continue;
        }
        lo = std::min(lo, double(v));
        hi = std::max(hi, double(v));
      }
      nonFinite += bad;
      Json& c = table[name];
      if (c.is_null()) c = {{"min", lo}, {"max", hi}, {"non_finite", std::int64_t(0)}};
      c["min"] = std::min(c["min"].get<double>(), lo);
      c["max"] = std::max(c["max"].get<double>(), hi);
      c["non_finite"] = c["non_finite"].get<std::int64_t>() + bad;
    }
  }
};

/// Wall seconds per engine stage, summed over the computed frames.
struct StageSums {
  StageTimings sum;
  double bases = 0.0;      ///< raw basis fields and their spectra
  double smoothing = 0.0;  ///< space-time smoothing of the output frames' bases
  double summary = 0.0;    ///< ranges of the raw and standardised channels
  double write = 0.0;      ///< EXR, sidecar, previews and the sink

  void add(const StageTimings& t) {
    for (auto [to, from] : {std::pair{&sum.load, t.load}, {&sum.prepare, t.prepare}, {&sum.cameraDepth, t.cameraDepth},
                            {&sum.shadows, t.shadows}, {&sum.ambient, t.ambient}, {&sum.sources, t.sources},
                            {&sum.surfaces, t.surfaces}, {&sum.geometry, t.geometry}, {&sum.velocity, t.velocity},
                            {&sum.march, t.march}, {&sum.screen, t.screen}, {&sum.contextMarch, t.contextMarch},
                            {&sum.total, t.total}})
      *to += from;
  }
  Json toJson() const {
    return {{"load", sum.load},         {"prepare", sum.prepare},   {"camera_depth", sum.cameraDepth},
            {"shadows", sum.shadows},   {"ambient", sum.ambient},   {"sources", sum.sources},
            {"surfaces", sum.surfaces}, {"geometry", sum.geometry}, {"velocity", sum.velocity},
            {"march", sum.march},       {"screen", sum.screen},     {"context_march", sum.contextMarch},
            {"bases", bases},           {"basis_smoothing", smoothing},
            {"summary", summary},       {"write", write},
            {"frames_total", sum.total}};
  }
};

/// Into `feat`, the layers of the folder's frame that it lacks, when that frame was computed
/// for the same shot and inputs (a later request adds to a frame; it never drops what is there);
/// into `absent`, the layers that frame was asked for and its data does not yield.
void keepStoredLayers(const std::filesystem::path& dir, FrameFeatures& feat, const std::string& inputHash,
                      const std::string& shotKey, std::set<std::string>& absent) {
  const std::set<std::string> have = storedLayers(dir, feat.frame);
  if (std::all_of(have.begin(), have.end(), [&](const std::string& n) { return feat.has(n) || absent.count(n); }))
    return;
  Json meta;
  FrameFeatures stored;
  try {
    stored = readFeatureFrame(dir, feat.frame, &meta);
  } catch (const InputError&) {
    return;  // unreadable: replaced
  }
  if (meta.value("input_hash", std::string()) != inputHash || meta.value("shot_key", std::string()) != shotKey ||
      stored.width != feat.width || stored.height != feat.height)
    return;
  for (auto& [name, values] : stored.channels)
    if (!feat.has(name)) feat.channels.emplace(name, std::move(values));
  if (const auto it = meta.find("absent"); it != meta.end() && it->is_array())
    for (const Json& a : *it)
      if (a.is_string()) absent.insert(a.get<std::string>());
}

/// One computed frame, stripped of its volume once hashed.
struct Computed {
  FrameFeatures features;
  std::string inputHash;
  double seconds = 0.0;
};

}  // namespace

json::Json settingsJson(const FeatureSettings& s) {
  return settingsToJson(s, featureSettingsFields());
}

json::Json smoothingJson(const BasisSmoothingSettings& s) {
  json::Json j = settingsToJson(s, smoothingSettingsFields());
  j["window_radius"] = temporalWindowRadius(s);
  j["frames_per_second"] = s.framesPerSecond;
  j["frame_step"] = s.frameStep;
  j["solver"] = "dct (exact, unit data weight)";
  return j;
}

BasisSources basisSources(const FrameFeatures& f) {
  auto get = [&](const char* name) { return f.has(name) ? &f.channel(name) : nullptr; };
  BasisSources s;
  s.width = f.width;
  s.height = f.height;
  s.lightness = get("intensity_l_tonemapped");
  s.silhouetteDistance = get("silhouette_distance");
  s.normalX = get("apparent_normal_x");
  s.normalY = get("apparent_normal_y");
  if (!s.normalX || !s.normalY) s.normalX = s.normalY = nullptr;
  s.velocityU = get("apparent_relative_velocity_u");
  s.velocityV = get("apparent_relative_velocity_v");
  if (!s.velocityU || !s.velocityV) s.velocityU = s.velocityV = nullptr;
  s.meanFreePath = get("mean_free_path");
  return s;
}

BasisSources basisSources(const FrameFeatures& f, const std::set<std::string>& pairs) {
  BasisSources s = basisSources(f);
  auto keep = [&](const char* pair) { return pairs.count(pair) != 0; };
  if (!keep("intensity_gradient")) s.lightness = nullptr;
  if (!keep("silhouette_guided")) s.silhouetteDistance = nullptr;
  if (!keep("apparent_normal")) s.normalX = s.normalY = nullptr;
  if (!keep("apparent_relative_velocity")) s.velocityU = s.velocityV = nullptr;
  if (!keep("mean_free_path_gradient")) s.meanFreePath = nullptr;
  return s;
}

std::set<std::string> storedLayers(const std::filesystem::path& dir, int frame) {
  const std::filesystem::path meta = featureMetadataPath(dir, frame);
  if (!std::filesystem::exists(meta) || !std::filesystem::exists(featureImagePath(dir, frame))) return {};
  std::set<std::string> out;
  try {
    const Json j = json::parseFile(meta, json::kFeatureMetadata);
    for (const Json& c : j.at("channels")) out.insert(c.get<std::string>());
    // Asked for before and not yielded by the frame's data: covered, not computed again.
    if (const auto it = j.find("absent"); it != j.end())
      for (const Json& a : *it) out.insert(a.get<std::string>());
  } catch (const std::exception&) {
    return {};  // unreadable: computed again
  }
  return out;
}

FeatureRequest missingFrom(const FeaturePlan& plan, const std::set<std::string>& have) {
  std::vector<std::string> channels, bases;
  for (const ChannelPlan& c : plan.channels) {
    if (!c.computed) continue;
    const bool basis = std::find(knownChannels().begin(), knownChannels().end(), c.name) == knownChannels().end();
    if (!basis && !have.count(c.name)) channels.push_back(c.name);
    if (basis && !have.count(c.name + ".x")) bases.push_back(c.name);
  }
  return FeatureRequest::of(channels, bases);
}

std::vector<std::string> basisNames(const FrameFeatures& f) {
  std::vector<std::string> names;
  for (const auto& [name, values] : f.channels)
    if (name.size() > 2 && name.compare(name.size() - 2, 2, ".x") == 0)
      names.push_back(name.substr(0, name.size() - 2));
  return names;
}

StandardizationStats readShotStats(const std::filesystem::path& file, std::string* key) {
  const Json j = json::parseFile(file, json::kSettingsFile);
  try {
    if (!j.is_object() || !j.contains("standardization"))
      throw InputError("not a shot statistics file (no 'standardization')", {.file = file.string()});
    if (key) *key = j.value("key", std::string());
    return j.at("standardization").get<StandardizationStats>();
  } catch (InputError& e) {
    throw InputError(e.message(), {.file = file.string(), .key = e.context().key});
  }
}

std::map<std::string, std::vector<float>> readStandardizedFrame(const std::filesystem::path& dir, int frame, int* width,
                                                                int* height, const std::set<std::string>* layers) {
  Json meta;
  FrameFeatures f = readFeatureFrame(dir, frame, &meta, layers);
  if (!meta.contains("standardization"))
    throw InputError("feature frame has no standardisation statistics (written by an older Plume?)",
                     {.file = featureMetadataPath(dir, frame).string(), .frame = frame, .key = "/standardization"});
  StandardizationStats stats;
  try {
    stats = meta.at("standardization").get<StandardizationStats>();
  } catch (InputError& e) {
    throw InputError(e.message(),
                     {.file = featureMetadataPath(dir, frame).string(), .frame = frame, .key = e.context().key});
  }
  if (width) *width = f.width;
  if (height) *height = f.height;
  return standardizedFrame(f, stats);
}

std::map<std::string, std::vector<float>> standardizedFrame(const FrameFeatures& raw, const StandardizationStats& stats) {
  std::map<std::string, std::vector<float>> out = standardizeChannels(raw.channels, stats);
  for (const auto& [name, values] : raw.channels)
    if (name == "mask" || name.find('.') != std::string::npos) out[name] = values;
  return out;
}

json::Json computeFeatureSequence(const scene::Scene& scene, const FeatureRunOptions& options, const RunContext& ctx) {
  for (int f : options.frames)
    if (f < scene.frameStart || f > scene.frameEnd)
      throw InputError(fmt::format("frame {} is outside the scene's range {}–{}", f, scene.frameStart, scene.frameEnd),
                       {.file = scene.origin, .frame = f});
  options.settings.validate();
  options.standardization.validate();
  if (options.statsStep < 1)
    throw InputError(fmt::format("stats step {} must be ≥ 1", options.statsStep), {.key = "stats_step"});
  BasisSmoothingSettings smoothing = options.smoothing;
  smoothing.framesPerSecond = scene.fps;
  smoothing.frameStep = 1;
  smoothing.validate();
  const int w = options.bases ? temporalWindowRadius(smoothing) : 0;
  const std::string key = shotKey(scene, options);
  if (!options.outDir.empty()) std::filesystem::create_directories(options.outDir);

  // Frames to output, the neighbours their smoothing windows need, the statistics sample.
  const std::set<int> outputs(options.frames.begin(), options.frames.end());
  std::set<int> needed;
  for (int f : outputs)
    for (int g = std::max(scene.frameStart, f - w); g <= std::min(scene.frameEnd, f + w); ++g) needed.insert(g);

  // Shot statistics: given, reused from the folder, or computed from the sample.
  std::optional<StandardizationStats> stats;
  std::string statsSource;
  std::vector<int> statsFrames;
  if (!options.statsFile.empty()) {
    std::string fileKey;
    stats = readShotStats(options.statsFile, &fileKey);
    if (fileKey != key && !options.statsForOtherSettings)
      log::warn("{}: statistics were computed for other scene settings (key {} ≠ {}); using them as given",
                options.statsFile.string(), fileKey, key);
    statsSource = options.statsFile.string();
  } else if (!options.outDir.empty() && std::filesystem::exists(options.outDir / "shot_stats.json")) {
    std::string fileKey;
    StandardizationStats s = readShotStats(options.outDir / "shot_stats.json", &fileKey);
    if (fileKey == key) {
      stats = s;
      statsSource = (options.outDir / "shot_stats.json").string();
    }
  }
  if (!stats) {
    // Frames first + k − 1, first + 2k − 1, … (the exemplar-selection candidates, paper §6); a
    // shot shorter than k uses its last frame.
    for (int f = scene.frameStart + options.statsStep - 1; f <= scene.frameEnd; f += options.statsStep)
      statsFrames.push_back(f);
    if (statsFrames.empty()) statsFrames.push_back(scene.frameEnd);
  }

  std::set<int> all(needed);
  all.insert(statsFrames.begin(), statsFrames.end());
  const double totalWork = double(std::max<std::size_t>(1, all.size()));
  std::size_t done = 0;
  // The per-frame stages report to nobody; the run reports whole frames.
  RunContext quiet = ctx;
  quiet.progress = nullptr;
  const FeaturePlan plan = planFeatures(options.request, options.settings, featureCatalog(scene));
  StageSums stages;
  auto compute = [&](int frame, const FeatureRequest& request) {
    ctx.cancel.check();
    ctx.report(double(done) / totalWork, "features");
    Computed c;
    c.features = computeFrameFeatures(scene, frame, options.settings, quiet, request);
    stages.add(c.features.timings);
    c.seconds = c.features.timings.total;
    c.inputHash = frameInputHash(c.features, key);
    c.features.volume.reset();
    c.features.nodes.reset();
    ++done;
    return c;
  };

  std::map<int, Computed> memo;  // statistics frames that are also needed later
  if (!stats) {
    StandardizationAccumulator acc(options.standardization);
    for (int f : statsFrames) {
      Computed c = compute(f, FeatureRequest::all());  // every channel's statistics
      acc.add(c.features.channels);
      if (needed.count(f)) memo.emplace(f, std::move(c));
    }
    stats = acc.finish();
    if (!options.outDir.empty()) {
      const Json j = {{"key", key},
                      {"scene", scene.origin},
                      {"preset", options.preset},
                      {"frames", statsFrames},
                      {"settings", settingsJson(options.settings)},
                      {"standardization", *stats}};
      fs::writeTextAtomically(options.outDir / "shot_stats.json", j.dump(1));
    }
    statsSource = "computed";
  }

  std::optional<SpectralWindowSmoother> smoother;
  std::map<int, BasisSpectra> spectra;
  std::map<int, Computed> pending;
  RangeTable raw, standardized;
  Json frames = Json::array();
  std::set<std::string> names, bases;
  double seconds = 0.0, basisSeconds = 0.0;
  std::vector<int> contextOnly;

  auto finish = [&](int f) {
    Computed c = std::move(pending.at(f));
    pending.erase(f);
    FrameFeatures& feat = c.features;
    double smoothSeconds = 0.0;
    if (options.bases && smoother) {
      const auto t0 = std::chrono::steady_clock::now();
      const int first = std::max(scene.frameStart, f - w), last = std::min(scene.frameEnd, f + w);
      std::vector<const BasisSpectra*> window;
      for (int g = first; g <= last; ++g) window.push_back(&spectra.at(g));
      const BasisFields smooth = smoothBasisSpectral(*smoother, window, std::size_t(f - first), ctx);
      for (const auto& [name, field] : smooth.fields) {
        feat.channels[name + ".x"] = field.x;
        feat.channels[name + ".y"] = field.y;
        bases.insert(name);
      }
      smoothSeconds = secondsSince(t0);
    }
    basisSeconds += smoothSeconds;
    stages.smoothing += smoothSeconds;
    seconds += c.seconds + smoothSeconds;
    auto t0 = std::chrono::steady_clock::now();
    if (options.ranges) {
      raw.add(feat.channels);
      standardized.add(standardizeChannels(feat.channels, *stats));
    }
    for (const auto& [name, values] : feat.channels) names.insert(name);
    stages.summary += secondsSince(t0);
    t0 = std::chrono::steady_clock::now();
    Json fj = {{"frame", f}, {"seconds", c.seconds + smoothSeconds}, {"input_hash", c.inputHash}};
    if (!options.outDir.empty()) {
      const Json meta = {{"scene", scene.origin},
                         {"preset", options.preset},
                         {"input_hash", c.inputHash},
                         {"shot_key", key},
                         {"settings", settingsJson(options.settings)},
                         {"smoothing", options.bases ? smoothingJson(smoothing) : Json()},
                         {"basis_smoothing_s", smoothSeconds},
                         {"standardization", *stats}};
      // What the run asked for and this frame's data does not yield (no velocity grid in the
      // frame, an empty frame's temperature): recorded, so no later request computes it again.
      std::set<std::string> absent;
      for (const std::string& layer : plan.layers())
        if (!feat.has(layer) && (options.bases || layer.find('.') == std::string::npos)) absent.insert(layer);
      keepStoredLayers(options.outDir, feat, c.inputHash, key, absent);
      for (auto it = absent.begin(); it != absent.end();) it = feat.has(*it) ? absent.erase(it) : std::next(it);
      Json withAbsent = meta;
      withAbsent["absent"] = std::vector<std::string>(absent.begin(), absent.end());
      writeFeatureFrame(options.outDir, feat, withAbsent);
      fj["file"] = featureImagePath(options.outDir, f).string();
      if (options.previews) {
        Json previews = Json::array();
        for (const auto& p : writeFeaturePreviews(options.outDir, feat)) previews.push_back(p.string());
        fj["previews"] = previews;
      }
    }
    if (options.sink) options.sink(feat);
    stages.write += secondsSince(t0);
    frames.push_back(fj);
  };

  for (int g : needed) {
    Computed c;
    if (auto it = memo.find(g); it != memo.end()) {
      c = std::move(it->second);
      memo.erase(it);
    } else {
      c = compute(g, options.request);
    }
    if (options.bases) {
      const auto t0 = std::chrono::steady_clock::now();
      if (!smoother) smoother.emplace(c.features.width, c.features.height, smoothing);
      spectra.emplace(g, basisSpectra(*smoother, computeBasisFields(basisSources(c.features, plan.basisPairs), ctx), ctx));
      const double s = secondsSince(t0);
      basisSeconds += s;
      stages.bases += s;
      c.seconds += s;
    }
    if (outputs.count(g))
      pending.emplace(g, std::move(c));
    else
      contextOnly.push_back(g);
    // Finish every output frame whose window is complete, in order.
    while (!pending.empty() && std::min(scene.frameEnd, pending.begin()->first + w) <= g)
      finish(pending.begin()->first);
    // Spectra no output frame still needs.
    const int keepFrom = pending.empty() ? g + 1 - w : pending.begin()->first - w;
    while (!spectra.empty() && spectra.begin()->first < keepFrom) spectra.erase(spectra.begin());
  }
  ctx.report(1.0, "features");

  const std::size_t n = frames.size();
  return {{"scene", scene.origin},
          {"preset", options.preset},
          {"frames", frames},
          {"channels", options.ranges ? raw.table : Json()},
          {"standardized_channels", options.ranges ? standardized.table : Json()},
          {"channel_names", std::vector<std::string>(names.begin(), names.end())},
          {"request", options.request.toJson()},
          {"plan", plan.toJson()},
          {"stage_seconds", stages.toJson()},
          {"bases", std::vector<std::string>(bases.begin(), bases.end())},
          {"basis_window_radius", w},
          {"context_frames", contextOnly},
          {"stats", {{"source", statsSource}, {"frames", statsFrames}, {"key", key}}},
          {"standardization", *stats},
          {"non_finite", options.ranges ? Json(raw.nonFinite + standardized.nonFinite) : Json()},
          {"all_finite", options.ranges ? Json(raw.nonFinite + standardized.nonFinite == 0) : Json()},
          {"seconds_per_frame", n == 0 ? 0.0 : seconds / double(n)},
          {"computed_frames", done},
          {"basis_seconds_per_computed_frame", done == 0 ? 0.0 : basisSeconds / double(done)},
          {"out", options.outDir.string()}};
}

}  // namespace plume::features
