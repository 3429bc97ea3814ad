#include "project/train.h"

#include <chrono>
#include <cmath>
#include <map>

#include "features/feature_io.h"
#include "features/feature_run.h"
#include "features/settings_table.h"
#include "learn/densify.h"
#include "project/project.h"
#include "scene/scene.h"
#include "util/error.h"
#include "util/image.h"
#include "util/log.h"

namespace plume::project {
namespace {

using json::Json;

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The project's feature run options for some frames (features into PROJECT/features).
features::FeatureRunOptions featureOptions(const std::filesystem::path& dir, const Project& p,
                                           const std::vector<int>& frames) {
  features::FeatureRunOptions o;
  o.preset = p.featureQuality;
  o.settings = features::presetSettings(p.featureQuality);
  for (const auto& [key, value] : p.featureSettings)
    features::applySetting(o.settings, o.smoothing, o.standardization, key + "=" + value);
  o.frames = frames;
  o.outDir = dir / "features";
  return o;
}

/// Frames of `frames` whose features are not in the folder yet, computed; returns seconds.
double ensureFeatures(const std::filesystem::path& dir, const Project& p, const scene::Scene& scene,
                      const std::vector<int>& frames, const RunContext& ctx) {
  std::vector<int> missing;
  for (int f : frames)
    if (!std::filesystem::exists(features::featureMetadataPath(dir / "features", f))) missing.push_back(f);
  if (missing.empty()) return 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  features::computeFeatureSequence(scene, featureOptions(dir, p, missing), ctx);
  return secondsSince(t0);
}

learn::FeatureStack stackOf(const std::filesystem::path& dir, int frame) {
  int w = 0, h = 0;
  const auto channels = features::readStandardizedFrame(dir / "features", frame, &w, &h);
  return learn::featureStackFromChannels(
      channels, w, h, {.file = features::featureImagePath(dir / "features", frame).string(), .frame = frame});
}

std::vector<float> channel0(const Image& img) {
  std::vector<float> out(std::size_t(img.width) * img.height);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = img.pixels[i * std::size_t(img.channels)];
  return out;
}

}  // namespace

TrainReport trainProject(const std::filesystem::path& dir, const learn::StyleSettings& settings,
                         const RunContext& ctx) {
  const Project p = loadProject(dir);
  std::vector<const learn::ExemplarAnnotation*> usable;
  std::vector<std::string> reasons;
  for (const auto& e : p.exemplars) {
    if (e.color.empty())
      reasons.push_back(fmt::format("frame {} has no painted colour layer", e.frame));
    else if (e.strokes.empty())
      reasons.push_back(fmt::format("frame {} has no strokes", e.frame));
    else
      usable.push_back(&e);
  }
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
  features::StandardizationStats stats;
  for (const auto* e : usable) {
    learn::TrainingFrame t;
    t.frame = e->frame;
    t.features = stackOf(dir, e->frame);
    if (!e->madeFrom.empty()) {
      Json meta;
      features::readFeatureFrame(dir / "features", e->frame, &meta);
      if (meta.value("input_hash", std::string()) != e->madeFrom)
        r.warnings.push_back(fmt::format(
            "frame {}: the exemplar was made from features {} but the scene now gives {} (solver or settings "
            "changed?); remake it with `plume-cli exemplar-from-render`",
            e->frame, e->madeFrom, meta.value("input_hash", std::string("?"))));
    }
    const ErrorContext where{.file = manifestPath(dir).string(), .frame = e->frame};
    if (e->color.width != t.features.width || e->color.height != t.features.height)
      throw InputError(fmt::format("the painted layer is {}×{} but the features are {}×{} (the project's width "
                                   "changed?)",
                                   e->color.width, e->color.height, t.features.width, t.features.height),
                       where);
    std::vector<float> rgba(std::size_t(e->color.width) * e->color.height * 4, 1.0f);
    for (std::size_t i = 0; i < rgba.size() / 4; ++i)
      for (int c = 0; c < std::min(4, e->color.channels); ++c)
        rgba[i * 4 + std::size_t(c)] = e->color.pixels[i * std::size_t(e->color.channels) + std::size_t(c)];
    learn::DenseAnnotation dense = learn::densifyAnnotations(e->strokes, t.features.width, t.features.height, {}, ctx);
    for (const std::string& w : dense.warnings) r.warnings.push_back(fmt::format("frame {}: {}", e->frame, w));
    std::vector<float> alpha = e->mask.empty() ? std::vector<float>{} : channel0(e->mask);
    std::vector<int> labels;
    if (!e->regions.empty()) {
      std::map<std::vector<float>, int> ids;
      labels.resize(std::size_t(e->regions.width) * e->regions.height);
      for (std::size_t i = 0; i < labels.size(); ++i) {
        std::vector<float> key(e->regions.pixels.begin() + std::ptrdiff_t(i * std::size_t(e->regions.channels)),
                               e->regions.pixels.begin() + std::ptrdiff_t((i + 1) * std::size_t(e->regions.channels)));
        auto [it, inserted] = ids.try_emplace(key, int(ids.size()));
        labels[i] = it->second;
      }
    }
    t.targets = learn::makeTargets(std::move(rgba), dense, std::move(alpha), std::move(labels));
    t.targets.validate(where);
    training.push_back(std::move(t));
  }
  Json meta;
  features::readFeatureFrame(dir / "features", frames.front(), &meta);
  stats = meta.at("standardization").get<features::StandardizationStats>();
  r.style = learn::trainStyle(training, settings, stats, ctx, nullptr, &r.timings);
  r.stylePath = dir / "style.json";
  learn::saveStyle(r.style, r.stylePath);
  return r;
}

std::vector<std::pair<int, int>> exemplarsFromRender(const std::filesystem::path& dir,
                                                     const learn::RenderExemplarSettings& settings,
                                                     const RunContext& ctx) {
  Project p = loadProject(dir);
  if (p.exemplars.empty())
    throw InputError("the project has no exemplar frames (make it with `plume-cli new`, which selects them)",
                     {.file = manifestPath(dir).string()});
  const scene::Scene scene = scene::openScene(resolvedScene(dir, p), ctx);
  std::vector<int> frames;
  for (const auto& e : p.exemplars) frames.push_back(e.frame);
  ensureFeatures(dir, p, scene, frames, ctx);
  std::vector<std::pair<int, int>> out;
  for (auto& e : p.exemplars) {
    int w = 0, h = 0;
    const auto channels = features::readStandardizedFrame(dir / "features", e.frame, &w, &h);
    Json meta;
    features::readFeatureFrame(dir / "features", e.frame, &meta);
    e = learn::exemplarFromRender(channels, w, h, e.frame, settings);
    e.madeFrom = meta.value("input_hash", std::string());
    out.push_back({e.frame, int(e.strokes.size())});
  }
  saveProject(dir, p);
  return out;
}

Json transferProject(const std::filesystem::path& dir, const std::vector<int>& frames, const std::filesystem::path& out,
                     const std::filesystem::path& stylePath, const RunContext& ctx,
                     const learn::RelocationSettings& relocation) {
  const Project p = loadProject(dir);
  const std::filesystem::path sp = stylePath.empty() ? dir / "style.json" : stylePath;
  if (!std::filesystem::exists(sp))
    throw InputError("no style to transfer: run `plume-cli train PROJECT` first, or give --style FILE",
                     {.file = sp.string()});
  const learn::Style style = learn::loadStyle(sp);
  const scene::Scene scene = scene::openScene(resolvedScene(dir, p), ctx);
  for (int f : frames)
    if (f < scene.frameStart || f > scene.frameEnd)
      throw InputError(fmt::format("frame {} is outside the scene's range {}–{}", f, scene.frameStart, scene.frameEnd),
                       {.frame = f});
  const double featureSeconds = ensureFeatures(dir, p, scene, frames, ctx);
  std::filesystem::create_directories(out);
  Json perFrame = Json::array();
  bool finite = true;
  double seconds = 0.0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const int f = frames[i];
    ctx.cancel.check();
    ctx.report(double(i) / double(frames.size()), "transfer");
    const learn::FeatureStack stack = stackOf(dir, f);
    const auto t0 = std::chrono::steady_clock::now();
    const double r = learn::relocationMagnitude(f, style.learnFrames, relocation);
    const learn::Relocation reloc = learn::makeRelocation(stack, style.color.features, f, r, relocation);
    const learn::TransferredFields a = learn::transferFrame(style, stack, ctx, {.frame = f}, &reloc);
    const double s = secondsSince(t0);
    seconds += s;
    const int W = a.width, H = a.height;
    const bool labels = !a.labels.empty();
    Image img(W, H, 8 + (labels ? 1 : 0));
    img.channelNames = {"color.R", "color.G", "color.B",       "color.A",
                        "width",   "length",  "orientation.x", "orientation.y"};
    if (labels) img.channelNames.push_back("label");
    Image color(W, H, 4), orient(W, H, 3);
    for (std::size_t px = 0; px < std::size_t(W) * H; ++px) {
      float* o = &img.pixels[px * std::size_t(img.channels)];
      for (int c = 0; c < 4; ++c) o[c] = color.pixels[px * 4 + std::size_t(c)] = a.color[px * 4 + std::size_t(c)];
      o[4] = a.strokeWidth[px];
      o[5] = a.strokeLength[px];
      o[6] = a.orientationX[px];
      o[7] = a.orientationY[px];
      if (labels) o[8] = float(a.labels[px]);
      // Orientation as a colour: x → red, y → green, around mid-grey.
      orient.pixels[px * 3 + 0] = 0.5f + 0.5f * a.orientationX[px];
      orient.pixels[px * 3 + 1] = 0.5f + 0.5f * a.orientationY[px];
      orient.pixels[px * 3 + 2] = 0.5f;
      for (int c = 0; c < img.channels; ++c) finite = finite && std::isfinite(o[c]);
    }
    writeImage(out / fmt::format("attributes_{:04d}.exr", f), img, false, true);
    writeImage(out / fmt::format("attributes_color_{:04d}.png", f), color);
    writeImage(out / fmt::format("attributes_orientation_{:04d}.png", f), orient);
    perFrame.push_back(
        {{"frame", f}, {"seconds", s}, {"file", (out / fmt::format("attributes_{:04d}.exr", f)).string()}});
  }
  ctx.report(1.0, "transfer");
  return {{"project", dir.string()},
          {"style", sp.string()},
          {"frames", perFrame},
          {"all_finite", finite},
          {"feature_seconds", featureSeconds},
          {"transfer_seconds_per_frame", frames.empty() ? 0.0 : seconds / double(frames.size())},
          {"out", out.string()}};
}

}  // namespace plume::project
