// Draft features for the app's previews and painted timeline (issue 13): what a frame's features
// cost at the draft preset and a lower width, beside the project's own, and how far the style's
// transferred attributes move when it reads them instead (colour ΔE, width and length relative
// error, orientation angle, over the frame's mask, the draft attributes upsampled bilinearly).
// The draft frames take the project's shot statistics, so their standardised values line up with
// what the style was trained on.
//
// Usage: bench_draft_features [PROJECT (default resources/examples/rising-smoke)] [FRAMES (default
// 30,60,114)]. The project is copied to a temporary folder and trained there; its cached features
// are reused (the project preset's time is then reported for the frames it computes only).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "features/feature_io.h"
#include "features/feature_run.h"
#include "features/feature_settings.h"
#include "learn/color_model.h"
#include "learn/densify.h"
#include "learn/training_data.h"
#include "learn/transfer.h"
#include "project/project.h"
#include "project/train.h"
#include "scene/scene.h"

using namespace plume;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

learn::FeatureStack stackIn(const std::filesystem::path& folder, int frame, features::FrameFeatures& raw) {
  json::Json meta;
  raw = features::readFeatureFrame(folder, frame, &meta);
  const auto stats = meta.at("standardization").get<features::StandardizationStats>();
  return learn::featureStackFromChannels(features::standardizedFrame(raw, stats), raw.width, raw.height,
                                         {.frame = frame});
}

struct Errors {
  double deltaE = 0, width = 0, length = 0, angle = 0;
  long pixels = 0;
};

/// `draft` (at its own size) upsampled to `full`'s and compared with it inside `mask`.
Errors compare(const learn::TransferredFields& full, const learn::TransferredFields& draft, const std::vector<float>& mask) {
  auto up = [&](const std::vector<float>& v, int channels, int c) {
    std::vector<float> one(std::size_t(draft.width) * draft.height);
    for (std::size_t i = 0; i < one.size(); ++i) one[i] = v[i * std::size_t(channels) + std::size_t(c)];
    return learn::resizeLinear(one, draft.width, draft.height, full.width, full.height);
  };
  const std::vector<float> r = up(draft.color, 4, 0), g = up(draft.color, 4, 1), b = up(draft.color, 4, 2);
  const std::vector<float> w = up(draft.strokeWidth, 1, 0), l = up(draft.strokeLength, 1, 0);
  const std::vector<float> ox = up(draft.orientationX, 1, 0), oy = up(draft.orientationY, 1, 0);
  Errors e;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (mask[i] < 0.5f) continue;
    const float d[3] = {r[i], g[i], b[i]};
    e.deltaE += learn::deltaE(&full.color[i * 4], d);
    e.width += std::abs(w[i] - full.strokeWidth[i]) / full.strokeWidth[i];
    e.length += std::abs(l[i] - full.strokeLength[i]) / full.strokeLength[i];
    const double n = std::hypot(double(ox[i]), double(oy[i])) + 1e-12;
    const double dot = std::clamp((ox[i] * full.orientationX[i] + oy[i] * full.orientationY[i]) / n, -1.0, 1.0);
    e.angle += std::acos(dot) * 180.0 / std::numbers::pi;
    ++e.pixels;
  }
  const double n = double(std::max(1L, e.pixels));
  e.deltaE /= n;
  e.width /= n;
  e.length /= n;
  e.angle /= n;
  return e;
}

}  // namespace

int main(int argc, char** argv) {
  const std::filesystem::path source = argc > 1 ? argv[1] : "resources/examples/rising-smoke";
  std::vector<int> frames = {30, 60, 114};
  if (argc > 2) {
    frames.clear();
    std::stringstream list(argv[2]);
    for (std::string f; std::getline(list, f, ',');) frames.push_back(std::stoi(f));
  }
  const std::filesystem::path tmp = std::filesystem::temp_directory_path() / fmt::format("plume-bench-draft-{}", ::getpid());
  std::filesystem::remove_all(tmp);
  std::filesystem::create_directories(tmp);
  std::filesystem::copy(source, tmp / "proj", std::filesystem::copy_options::recursive);
  const std::filesystem::path dir = tmp / "proj";
  RunContext ctx;
  project::trainProject(dir, {}, ctx);
  const learn::Style style = learn::loadStyle(dir / "style.json");
  const project::Project p = project::loadProject(dir);
  const scene::Scene scene = scene::openScene(project::resolvedScene(dir, p), ctx);
  const int width = project::projectFeatureOptions(dir, p, {}).settings.width;

  fmt::print("features for the timeline: the project's preset ({}, {} px) vs draft, {} frame(s), all cores\n\n",
             p.featureQuality, width, frames.size());
  fmt::print("| features | s per frame | colour ΔE | width error | length error | orientation ° | pixels |\n");
  fmt::print("|---|---|---|---|---|---|---|\n");
  double own = 0.0;
  int computed = 0;
  for (int f : frames) {
    if (std::filesystem::exists(features::featureMetadataPath(project::featureFolder(dir), f))) continue;
    const auto t0 = Clock::now();
    project::ensureFeatures(dir, p, scene, {f}, ctx);
    own += since(t0);
    ++computed;
  }
  fmt::print("| {} {} px (the project's) | {} | 0 | 0 | 0 | 0 | |\n", p.featureQuality, width,
             computed ? fmt::format("{:.2f}", own / computed) : std::string("cached"));
  for (int draftWidth : {width / 4, width / 2}) {
    features::FeatureRunOptions o = project::draftFeatureOptions(dir, p, frames);  // what the app uses, at this width
    o.settings.width = draftWidth;
    o.outDir = tmp / fmt::format("draft_{}", draftWidth);
    const auto t0 = Clock::now();
    features::computeFeatureSequence(scene, o, ctx);
    const double seconds = since(t0) / double(frames.size());
    Errors sum;
    for (int f : frames) {
      features::FrameFeatures rawFull, rawDraft;
      const learn::FeatureStack full = stackIn(project::featureFolder(dir), f, rawFull);
      const learn::FeatureStack draft = stackIn(o.outDir, f, rawDraft);
      const Errors e = compare(learn::transferFrame(style, full, ctx), learn::transferFrame(style, draft, ctx),
                               rawFull.channel("mask"));
      sum.deltaE += e.deltaE / frames.size();
      sum.width += e.width / frames.size();
      sum.length += e.length / frames.size();
      sum.angle += e.angle / frames.size();
      sum.pixels += e.pixels;
    }
    fmt::print("| draft {} px | {:.2f} | {:.2f} | {:.1f} % | {:.1f} % | {:.1f} | {} |\n", draftWidth, seconds, sum.deltaE,
               100.0 * sum.width, 100.0 * sum.length, sum.angle, sum.pixels);
  }
  std::filesystem::remove_all(tmp);
  return 0;
}
