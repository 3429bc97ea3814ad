#include "project/train.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include <fmt/ranges.h>

#include "features/feature_catalog.h"
#include "features/feature_io.h"
#include "features/feature_run.h"
#include "features/settings_table.h"
#include "learn/densify.h"
#include "project/project.h"
#include "scene/scene.h"
#include "util/error.h"
#include "util/fs.h"
#include "util/image.h"
#include "util/json_reader.h"
#include "util/log.h"

namespace plume::project {
namespace {

/// Train replaces a style.json only when it is one this Plume wrote or can read: a style of a
/// newer version, or a file that is not a Plume style, is never overwritten (InputError, exit 3).
void requireReplaceableStyle(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) return;
  fs::requireReplaceable(path);
  json::Json j;
  try {
    j = json::parseFile(path, json::kStyleFile);
  } catch (const InputError&) {
    throw InputError("the style file is not one Plume can read, so train does not overwrite it (move it away first)",
                     {.file = path.string()});
  }
  if (!j.is_object() || j.value("format", std::string()) != "plume-style")
    throw InputError("this file is not a Plume style, so train does not overwrite it (move it away first)",
                     {.file = path.string()});
  const auto version = j.find("version");
  if (version != j.end() && version->is_number_integer() && version->get<long long>() > learn::kStyleVersion)
    throw InputError(fmt::format("the style was written by a newer Plume (style version {}; this one writes {}), so "
                                 "train does not overwrite it",
                                 version->get<long long>(), learn::kStyleVersion),
                     {.file = path.string()});
}

using json::Json;

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The standardised stack of a frame of the feature folder: every layer, or `layers` only.
learn::FeatureStack stackOf(const std::filesystem::path& dir, int frame, const std::set<std::string>* layers = nullptr) {
  int w = 0, h = 0;
  const auto channels = features::readStandardizedFrame(dir / "features", frame, &w, &h, layers);
  return learn::featureStackFromChannels(
      channels, w, h, {.file = features::featureImagePath(dir / "features", frame).string(), .frame = frame});
}

std::vector<float> channel0(const Image& img) {
  std::vector<float> out(std::size_t(img.width) * img.height);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = img.pixels[i * std::size_t(img.channels)];
  return out;
}

}  // namespace

std::filesystem::path featureFolder(const std::filesystem::path& dir) { return dir / "features"; }

features::FeatureRunOptions projectFeatureOptions(const std::filesystem::path& dir, const Project& p,
                                                  const std::vector<int>& frames) {
  features::FeatureRunOptions o;
  o.preset = p.featureQuality;
  o.settings = features::presetSettings(p.featureQuality);
  for (const auto& [key, value] : p.featureSettings)
    features::applySetting(o.settings, o.smoothing, o.standardization, key + "=" + value);
  o.frames = frames;
  o.outDir = featureFolder(dir);
  return o;
}

namespace {

/// Runs `o` for what its request needs of the frames of `frames` and its folder lacks: frames
/// grouped by what they lack, each group one feature run; the seconds it took.
double computeMissing(features::FeatureRunOptions o, const scene::Scene& scene, const std::vector<int>& frames,
                      const RunContext& ctx, Json* report) {
  const features::FeaturePlan plan = features::planFeatures(o.request, o.settings, features::featureCatalog(scene));
  o.ranges = false;  // nothing here reads the range tables
  Json stages = Json::object();
  int computed = 0;
  auto summarise = [&] {
    if (report)
      *report = {{"request", o.request.toJson()},
                 {"plan", plan.toJson()},
                 {"frames_computed", computed},
                 {"stage_seconds", stages}};
  };
  std::map<std::string, std::pair<features::FeatureRequest, std::vector<int>>> groups;
  for (int f : frames) {
    const features::FeatureRequest lack = features::missingFrom(plan, features::storedLayers(o.outDir, f));
    if (lack.empty()) continue;
    auto& group = groups[lack.toJson().dump()];
    group.first = lack;
    group.second.push_back(f);
  }
  if (groups.empty()) {
    summarise();
    return 0.0;
  }
  const auto t0 = std::chrono::steady_clock::now();
  // Each frame's intensity view goes with it, so the app shows a frame at once, before its
  // channels are decoded (about 1/40 of the frame's feature time at 512²).
  o.sink = [folder = o.outDir](const features::FrameFeatures& f) {
    if (f.has("intensity_r") && f.has("intensity_g") && f.has("intensity_b"))
      writeImage(features::featurePreviewPath(folder, "intensity", f.frame), features::previewIntensity(f));
  };
  const features::FeatureRequest wanted = o.request;
  for (auto& [key, group] : groups) {
    o.request = group.first;
    o.frames = group.second;
    const Json summary = features::computeFeatureSequence(scene, o, ctx);
    computed += summary["computed_frames"].get<int>();
    for (const auto& [stage, seconds] : summary["stage_seconds"].items())
      stages[stage] = stages.value(stage, 0.0) + seconds.get<double>();
  }
  o.request = wanted;
  summarise();
  return secondsSince(t0);
}

}  // namespace

double ensureFeatures(const std::filesystem::path& dir, const Project& p, const scene::Scene& scene,
                      const std::vector<int>& frames, const RunContext& ctx, const features::FeatureRequest& request,
                      Json* report) {
  features::FeatureRunOptions o = projectFeatureOptions(dir, p, frames);
  o.request = request;
  return computeMissing(o, scene, frames, ctx, report);
}

namespace {

/// The layers of a feature frame the transfer of `style` reads: its models' features, the mask
/// and its orientation bases.
std::set<std::string> transferLayers(const learn::Style& style) {
  std::set<std::string> out = {"mask"};
  for (const std::string& f : style.requiredFeatures()) out.insert(f);
  for (const std::string& b : style.orientation.bases) {
    out.insert(b + ".x");
    out.insert(b + ".y");
  }
  return out;
}

}  // namespace

features::FeatureRequest missingFeatures(const std::filesystem::path& dir, const Project& p, const scene::Scene& scene,
                                         int frame, const features::FeatureRequest& request) {
  const features::FeatureRunOptions o = projectFeatureOptions(dir, p, {frame});
  const features::FeaturePlan plan = features::planFeatures(request, o.settings, features::featureCatalog(scene));
  return features::missingFrom(plan, features::storedLayers(o.outDir, frame));
}

features::FeatureRequest transferRequest(const learn::Style& style) {
  std::vector<std::string> channels = style.requiredFeatures();
  for (const char* c : {"mask", "intensity_l", "apparent_relative_velocity_u", "apparent_relative_velocity_v"})
    channels.emplace_back(c);
  return features::FeatureRequest::of(channels, style.orientation.bases);
}

std::filesystem::path draftFeatureFolder(const std::filesystem::path& dir) { return featureFolder(dir) / "draft"; }

features::FeatureRunOptions draftFeatureOptions(const std::filesystem::path& dir, const Project& p,
                                                const std::vector<int>& frames) {
  features::FeatureRunOptions o = projectFeatureOptions(dir, p, frames);
  const int width = o.settings.width;
  o.preset = "draft";
  o.settings = features::presetSettings("draft");
  for (const auto& [key, value] : p.featureSettings)
    features::applySetting(o.settings, o.smoothing, o.standardization, key + "=" + value);
  o.settings.width = std::max(64, width / 2);
  o.statsFile = featureFolder(dir) / "shot_stats.json";
  o.statsForOtherSettings = true;
  o.outDir = draftFeatureFolder(dir);
  return o;
}

double ensureDraftFeatures(const std::filesystem::path& dir, const Project& p, const scene::Scene& scene,
                           const std::vector<int>& frames, const RunContext& ctx,
                           const features::FeatureRequest& request) {
  features::FeatureRunOptions o = draftFeatureOptions(dir, p, frames);
  o.request = request;
  if (!std::filesystem::exists(o.statsFile))
    throw InputError("the project's shot statistics are not computed yet (draft features use them)",
                     {.file = o.statsFile.string()});
  return computeMissing(o, scene, frames, ctx, nullptr);
}

learn::FeatureStack exemplarStack(const std::filesystem::path& dir, int frame) { return stackOf(dir, frame); }

std::vector<int> regionLabels(const Image& regions, const std::map<LabelColor, int>& ids) {
  std::vector<int> labels(std::size_t(regions.width) * regions.height, 0);
  if (regions.channels < 3) return labels;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const float* px = &regions.pixels[i * std::size_t(regions.channels)];
    if (regions.channels >= 4 && px[3] < 0.5f) continue;
    const auto it = ids.find(labelColor({px[0], px[1], px[2]}));
    if (it == ids.end()) throw InternalError("a region colour has no label id (regionLabelIds was not of this project)");
    labels[i] = it->second;
  }
  return labels;
}

std::string partialRegionsWarning(const std::vector<const learn::ExemplarAnnotation*>& usable) {
  std::vector<int> with, without;
  for (const auto* e : usable) (e->regions.empty() ? without : with).push_back(e->frame);
  if (with.empty() || without.empty()) return {};
  return fmt::format("region labels are painted on frame{} {} but not on frame{} {}: they are not used (paint the "
                     "region layer of every exemplar)",
                     with.size() == 1 ? "" : "s", fmt::join(with, ", "), without.size() == 1 ? "" : "s",
                     fmt::join(without, ", "));
}

std::vector<const learn::ExemplarAnnotation*> usableExemplars(const Project& p, std::vector<std::string>* reasons) {
  std::vector<const learn::ExemplarAnnotation*> usable;
  const learn::ExemplarAnnotation* validation = paintedValidationExemplar(p);
  for (const auto& e : p.exemplars) {
    std::string why;
    if (e.color.empty())
      why = fmt::format("frame {} has no painted colour layer", e.frame);
    else if (e.strokes.empty())
      why = fmt::format("frame {} has no strokes", e.frame);
    else if (&e != validation)
      usable.push_back(&e);
    if (!why.empty() && reasons) reasons->push_back(why);
  }
  // The painted validation frame is held out to check the style, unless it is all there is.
  if (validation) {
    if (usable.empty())
      usable.push_back(validation);
    else if (reasons)
      reasons->push_back(fmt::format("frame {} is the validation frame, held out to check the style", validation->frame));
  }
  return usable;
}

std::optional<ValidationError> heldOutValidation(const Project& p, const learn::Style& style,
                                                 const std::function<learn::FeatureStack(int)>& stackOf,
                                                 const RunContext& ctx) {
  const learn::ExemplarAnnotation* v = paintedValidationExemplar(p);
  if (!v || std::find(style.learnFrames.begin(), style.learnFrames.end(), v->frame) != style.learnFrames.end())
    return std::nullopt;
  return validationError(style, stackOf(v->frame), *v, ctx);
}

learn::TrainingFrame trainingFrame(const learn::ExemplarAnnotation& e, learn::FeatureStack stack,
                                   const std::map<LabelColor, int>& labelIds, const ErrorContext& where, std::vector<std::string>& warnings,
                                   const RunContext& ctx, const learn::DenseAnnotation* given) {
  learn::TrainingFrame t;
  t.frame = e.frame;
  t.features = std::move(stack);
  if (e.color.width != t.features.width || e.color.height != t.features.height)
    throw InputError(fmt::format("the painted layer is {}×{} but the features are {}×{} (the project's width "
                                 "changed?)",
                                 e.color.width, e.color.height, t.features.width, t.features.height),
                     where);
  std::vector<float> rgba(std::size_t(e.color.width) * e.color.height * 4, 1.0f);
  for (std::size_t i = 0; i < rgba.size() / 4; ++i)
    for (int c = 0; c < std::min(4, e.color.channels); ++c)
      rgba[i * 4 + std::size_t(c)] = e.color.pixels[i * std::size_t(e.color.channels) + std::size_t(c)];
  if (given && (given->width != t.features.width || given->height != t.features.height))
    throw InternalError("a densified annotation of another size was given");
  const learn::DenseAnnotation dense =
      given ? *given : learn::densifyAnnotations(e.strokes, t.features.width, t.features.height, {}, ctx, where);
  for (const std::string& w : dense.warnings) warnings.push_back(fmt::format("frame {}: {}", e.frame, w));
  std::vector<float> alpha = e.mask.empty() ? std::vector<float>{} : channel0(e.mask);
  std::vector<int> labels;
  if (!e.regions.empty()) labels = regionLabels(e.regions, labelIds);
  t.targets = learn::makeTargets(std::move(rgba), dense, std::move(alpha), std::move(labels));
  t.targets.validate(where);
  return t;
}

features::StandardizationStats shotStatistics(const std::filesystem::path& dir, int frame) {
  Json meta;
  features::readFeatureFrame(featureFolder(dir), frame, &meta);
  return meta.at("standardization").get<features::StandardizationStats>();
}

TrainReport trainProject(const std::filesystem::path& dir, const learn::StyleSettings& settings,
                         const RunContext& ctx) {
  const Project p = loadProject(dir);
  requireReplaceableStyle(dir / "style.json");
  std::vector<std::string> reasons;
  const std::vector<const learn::ExemplarAnnotation*> usable = usableExemplars(p, &reasons);
  if (usable.empty())
    throw InputError(
        fmt::format("no exemplar is painted yet ({})", reasons.empty() ? "no exemplar frames" : reasons.front()),
        {.file = manifestPath(dir).string()});
  TrainReport r;
  for (const std::string& s : reasons) r.warnings.push_back(s + "; not used");
  const scene::Scene scene = scene::openScene(resolvedScene(dir, p), ctx);
  std::vector<int> frames;
  for (const auto* e : usable) frames.push_back(e->frame);
  r.featureSeconds = ensureFeatures(dir, p, scene, frames, ctx);

  std::vector<learn::TrainingFrame> training;
  const std::map<LabelColor, int> labelIds = regionLabelIds(p);
  if (const std::string w = partialRegionsWarning(usable); !w.empty()) r.warnings.push_back(w);
  for (const auto* e : usable) {
    if (!e->madeFrom.empty()) {
      Json meta;
      features::readFeatureFrame(featureFolder(dir), e->frame, &meta);
      if (meta.value("input_hash", std::string()) != e->madeFrom)
        r.warnings.push_back(fmt::format(
            "frame {}: the exemplar was made from features {} but the scene now gives {} (solver or settings "
            "changed?); remake it with `plume-cli exemplar-from-render`",
            e->frame, e->madeFrom, meta.value("input_hash", std::string("?"))));
    }
    const ErrorContext where{.file = manifestPath(dir).string(), .frame = e->frame};
    training.push_back(trainingFrame(*e, stackOf(dir, e->frame), labelIds, where, r.warnings, ctx));
  }
  r.style = learn::trainStyle(training, settings, shotStatistics(dir, frames.front()), ctx, nullptr, &r.timings);
  r.stylePath = dir / "style.json";
  learn::saveStyle(r.style, r.stylePath);
  if (const learn::ExemplarAnnotation* v = paintedValidationExemplar(p)) {
    r.featureSeconds += ensureFeatures(dir, p, scene, {v->frame}, ctx);
    r.validation = heldOutValidation(p, r.style, [&](int f) { return stackOf(dir, f); }, ctx);
  }
  return r;
}

learn::RenderedFrame renderedFrame(const features::FrameFeatures& raw, glm::vec3 background) {
  learn::RenderedFrame r;
  r.r = raw.channel("intensity_r");
  r.g = raw.channel("intensity_g");
  r.b = raw.channel("intensity_b");
  r.transmittance = raw.channel("transmittance");
  r.background = background;
  return r;
}

std::vector<std::pair<int, int>> exemplarsFromRender(const std::filesystem::path& dir,
                                                     const learn::RenderExemplarSettings& settings,
                                                     const RunContext& ctx, bool force) {
  Project p = loadProject(dir);
  if (p.exemplars.empty())
    throw InputError("the project has no exemplar frames (make it with `plume-cli new`, which selects them)",
                     {.file = manifestPath(dir).string()});
  std::vector<int> painted;
  for (const auto& e : p.exemplars)
    if (e.madeFrom.empty() && (!e.color.empty() || !e.strokes.empty())) painted.push_back(e.frame);
  if (!painted.empty() && !force)
    throw InputError(fmt::format("exemplar frame(s) {} are painted: making them from the render would replace that "
                                 "painting (use --force to replace it)",
                                 fmt::join(painted, ", ")),
                     {.file = manifestPath(dir).string()});
  const scene::Scene scene = scene::openScene(resolvedScene(dir, p), ctx);
  std::vector<int> frames;
  for (const auto& e : p.exemplars) frames.push_back(e.frame);
  ensureFeatures(dir, p, scene, frames, ctx);
  // The frames as rendered, and one exposure for all of them (the scene's own colours).
  std::vector<learn::RenderedFrame> rendered;
  std::vector<std::string> hashes;
  for (const auto& e : p.exemplars) {
    Json meta;
    const features::FrameFeatures raw = features::readFeatureFrame(dir / "features", e.frame, &meta);
    rendered.push_back(renderedFrame(raw, glm::vec3(scene.background)));
    hashes.push_back(meta.value("input_hash", std::string()));
  }
  learn::RenderExemplarSettings s = settings;
  if (s.colors == learn::ExemplarColors::Render && !s.exposureGiven) {
    std::vector<const learn::RenderedFrame*> all;
    for (const auto& r : rendered) all.push_back(&r);
    s.exposure = learn::renderExposure(all);
  }
  std::vector<std::pair<int, int>> out;
  for (std::size_t i = 0; i < p.exemplars.size(); ++i) {
    auto& e = p.exemplars[i];
    int w = 0, h = 0;
    const auto channels = features::readStandardizedFrame(dir / "features", e.frame, &w, &h);
    e = learn::exemplarFromRender(channels, w, h, e.frame, s, &rendered[i]);
    e.madeFrom = hashes[i];
    out.push_back({e.frame, int(e.strokes.size())});
  }
  saveProject(dir, p, cancelBeforeManifest(ctx.cancel));
  return out;
}

Json transferProject(const std::filesystem::path& dir, const std::vector<int>& requested,
                     const std::filesystem::path& out, const std::filesystem::path& stylePath, const RunContext& ctx,
                     const learn::RelocationSettings& relocation,
                     const learn::OrientationSmoothingSettings& smoothing) {
  const Project p = loadProject(dir);
  const std::filesystem::path sp = stylePath.empty() ? dir / "style.json" : stylePath;
  if (!std::filesystem::exists(sp))
    throw InputError("no style to transfer: run `plume-cli train PROJECT` first, or give --style FILE",
                     {.file = sp.string()});
  smoothing.validate();
  const learn::Style trained = learn::loadStyle(sp);
  const scene::Scene scene = scene::openScene(resolvedScene(dir, p), ctx);
  std::vector<int> frames = requested;
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  for (int f : frames)
    if (f < scene.frameStart || f > scene.frameEnd)
      throw InputError(fmt::format("frame {} is outside the scene's range {}–{}", f, scene.frameStart, scene.frameEnd),
                       {.frame = f});
  fs::createFolder(out);
  if (frames.empty())
    return {{"project", dir.string()},
            {"style", sp.string()},
            {"frames", Json::array()},
            {"all_finite", true},
            {"out", out.string()}};

  // The native frames the orientation windows need (the window depends on the rate only), and
  // what the style reads of their features, computed in one run: contiguous frames share the
  // neighbours their bases are smoothed over.
  std::vector<int> needed;
  {
    const learn::OrientationSmoother probe(1, 1, scene.fps, smoothing);
    for (int f : frames) {
      const auto [a, b] = probe.window(f, scene.frameStart, scene.frameEnd);
      for (int g = std::max(a, needed.empty() ? a : needed.back() + 1); g <= b; ++g) needed.push_back(g);
    }
  }
  const features::FeatureRequest request = transferRequest(trained);
  Json featureReport;
  const double featureSeconds = ensureFeatures(dir, p, scene, needed, ctx, request, &featureReport);
  // The first frame gives the size (for the smoother) and the shot's inputs (for the style policy).
  const std::set<std::string> layers = transferLayers(trained);
  learn::FeatureStack first = stackOf(dir, frames.front(), &layers);
  const learn::OrientationSmoother smoother(first.width, first.height, scene.fps, smoothing);

  learn::StyleAdaptation adapted = learn::adaptStyle(trained, first.featureNames, first.basisNames);
  for (const std::string& w : adapted.warnings) log::warn("{}: {}", sp.string(), w);
  const learn::Style& style = adapted.style;

  // Raw orientation of every native frame the windows need, each transferred once: output frames
  // fully (their other maps wait in `pending` until the frame is written), neighbours only for
  // their orientation.
  std::map<int, learn::TransferredFields> pending;
  std::map<int, double> transferSeconds;
  double neighbourSeconds = 0.0, stackSeconds = 0.0, rawSeconds = 0.0;
  auto raw = [&](int f) {
    auto t0 = std::chrono::steady_clock::now();
    learn::FeatureStack stack;
    if (f == frames.front() && !first.values.empty())
      stack = std::exchange(first, {});
    else
      stack = stackOf(dir, f, &layers);
    stackSeconds += secondsSince(t0);
    rawSeconds += secondsSince(t0);
    t0 = std::chrono::steady_clock::now();
    learn::OrientationFrame o;
    if (std::binary_search(frames.begin(), frames.end(), f)) {
      const double r = learn::relocationMagnitude(f, style.learnFrames, relocation);
      const learn::Relocation reloc = learn::makeRelocation(stack, style.color.features, f, r, relocation);
      learn::TransferredFields a = learn::transferFrame(style, stack, ctx, {.frame = f}, &reloc);
      o = {a.orientationX, a.orientationY};
      pending[f] = std::move(a);
      transferSeconds[f] = secondsSince(t0);
      rawSeconds += transferSeconds[f];
    } else {
      learn::TransferredFields a = learn::transferOrientation(style, stack, ctx, {.frame = f});
      o = {std::move(a.orientationX), std::move(a.orientationY)};
      neighbourSeconds += secondsSince(t0);
      rawSeconds += secondsSince(t0);
    }
    return o;
  };
  learn::OrientationStream stream(smoother, scene.frameStart, scene.frameEnd, raw);

  Json perFrame = Json::array();
  bool finite = true;
  double seconds = 0.0, smoothSeconds = 0.0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const int f = frames[i];
    ctx.cancel.check();
    ctx.report(double(i) / double(frames.size()), "transfer");
    const auto t0 = std::chrono::steady_clock::now();
    const double rawBefore = rawSeconds;
    const learn::OrientationFrame smooth = stream.next(f, ctx);
    const double tSmooth = secondsSince(t0) - (rawSeconds - rawBefore);  // the solve, without the transfers
    const learn::TransferredFields a = std::move(pending.at(f));
    pending.erase(f);
    const double s = transferSeconds.at(f);
    seconds += s;
    smoothSeconds += tSmooth;
    const int W = a.width, H = a.height;
    const bool labels = !a.labels.empty();
    Image img(W, H, 10 + (labels ? 1 : 0));
    img.channelNames = {"color.R", "color.G",       "color.B",       "color.A",           "width",
                        "length",  "orientation.x", "orientation.y", "orientation_raw.x", "orientation_raw.y"};
    if (labels) img.channelNames.push_back("label");
    Image color(W, H, 4), orient(W, H, 3);
    for (std::size_t px = 0; px < std::size_t(W) * H; ++px) {
      float* o = &img.pixels[px * std::size_t(img.channels)];
      for (int c = 0; c < 4; ++c) o[c] = color.pixels[px * 4 + std::size_t(c)] = a.color[px * 4 + std::size_t(c)];
      o[4] = a.strokeWidth[px];
      o[5] = a.strokeLength[px];
      o[6] = smooth.x[px];
      o[7] = smooth.y[px];
      o[8] = a.orientationX[px];
      o[9] = a.orientationY[px];
      if (labels) o[10] = float(a.labels[px]);
      // Orientation as a colour: x → red, y → green, around mid-grey.
      orient.pixels[px * 3 + 0] = 0.5f + 0.5f * smooth.x[px];
      orient.pixels[px * 3 + 1] = 0.5f + 0.5f * smooth.y[px];
      orient.pixels[px * 3 + 2] = 0.5f;
      for (int c = 0; c < img.channels; ++c) finite = finite && std::isfinite(o[c]);
    }
    writeImage(out / fmt::format("attributes_{:04d}.exr", f), img, false, true);
    writeImage(out / fmt::format("attributes_color_{:04d}.png", f), color);
    writeImage(out / fmt::format("attributes_orientation_{:04d}.png", f), orient);
    perFrame.push_back({{"frame", f},
                        {"seconds", s},
                        {"smoothing_seconds", tSmooth},
                        {"file", (out / fmt::format("attributes_{:04d}.exr", f)).string()}});
  }
  ctx.report(1.0, "transfer");
  const double n = double(frames.size());
  return {{"project", dir.string()},
          {"style", sp.string()},
          {"frames", perFrame},
          {"all_finite", finite},
          {"warnings", adapted.warnings},
          {"refitted_without",
           [&] {
             std::vector<std::string> v = adapted.missingFeatures;
             v.insert(v.end(), adapted.missingBases.begin(), adapted.missingBases.end());
             return v;
           }()},
          {"feature_seconds", featureSeconds},
          {"features", featureReport},
          {"transfer_seconds_per_frame", seconds / n},
          {"smoothing",
           {{"enabled", smoothing.enabled},
            {"window_radius", smoother.radius()},
            {"raw_frames_transferred", stream.rawPulled()},
            {"neighbour_orientation_seconds", neighbourSeconds},
            {"feature_read_seconds", stackSeconds},
            {"smoothing_seconds_per_frame", smoothSeconds / n}}},
          {"out", out.string()}};
}

}  // namespace plume::project
