#include "project/pipeline.h"

#include <chrono>

#include "features/feature_io.h"
#include "features/feature_run.h"
#include "features/frame_features.h"
#include "learn/criterion_plot.h"
#include "learn/exemplar_selection.h"
#include "learn/selection_features.h"
#include "scene/scene.h"
#include "scene/scene_info.h"
#include "util/fs.h"

namespace plume::project {
namespace {

using json::Json;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Later stages, in pipeline order, with the paper section each implements.
const std::vector<std::pair<std::string, std::string>> kLaterStages = {
    {"training", "§7 colour, width, length and orientation models"},
    {"transfer", "§7–8 transfer with controlled fluctuations"},
    {"strokes", "§9 temporally coherent strokes"},
    {"painting", "§9 painterly rendering and export"},
};

}  // namespace

Json RunReport::toJson() const {
  Json stagesJson = Json::array();
  Json missing = Json::array();
  for (const StageReport& s : stages) {
    Json j = {{"stage", s.name}, {"paper", s.paper}, {"available", s.available}};
    if (s.available) {
      j["seconds"] = s.seconds;
      j["details"] = s.details;
    } else {
      missing.push_back(s.name);
    }
    stagesJson.push_back(j);
  }
  return {{"scene", scene}, {"stages", stagesJson}, {"stages_not_available", missing}, {"outputs", outputs}};
}

RunReport runPipeline(const std::string& sceneSpec, const RunOptions& options, const RunContext& ctx) {
  RunReport report;
  report.scene = sceneSpec;

  // Stage 1: the scene — open it (simulating builtins into the cache), load and validate every
  // frame of the range, and record grids, ranges, cameras and lights.
  auto t0 = Clock::now();
  scene::Scene scene = scene::openScene(sceneSpec, ctx);
  int first = options.frameStart ? options.frameStart : scene.frameStart;
  int last = options.frameEnd ? options.frameEnd : scene.frameEnd;
  if (first < scene.frameStart || last > scene.frameEnd || last < first)
    throw InputError(
        fmt::format("frames {}–{} are outside the scene's range {}–{}", first, last, scene.frameStart, scene.frameEnd),
        {.file = sceneSpec});
  std::vector<int> frames;
  for (int f = first; f <= last; f += std::max(1, options.frameStep)) frames.push_back(f);
  Json perFrame = Json::array();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    ctx.cancel.check();
    ctx.report(double(i) / double(frames.size()), "scene");
    Json fj = {{"frame", frames[i]}};
    if (scene.volume) {
      scene::VolumeFrame vf = scene.volume->load(frames[i], ctx);
      for (const auto& [name, grid] : vf.scalars) {
        scene::ValueRange r = grid.range();
        fj["channels"][name] = {
            {"min", r.min}, {"max", r.max}, {"dims", {grid.dims().x, grid.dims().y, grid.dims().z}}};
      }
      if (vf.velocity)
        fj["channels"]["velocity"] = {{"dims", {vf.velocity->dims().x, vf.velocity->dims().y, vf.velocity->dims().z}}};
    }
    for (const scene::Surface& s : scene.surfaces) fj["surfaces"][s.name] = s.source->mesh(frames[i]).triangles.size();
    perFrame.push_back(fj);
  }
  ctx.report(1.0, "scene");
  Json description = scene::describeScene(scene, {frames.front()}, ctx);
  std::filesystem::create_directories(options.outDir);
  std::filesystem::path infoPath = options.outDir / "scene_info.json";
  fs::writeTextAtomically(infoPath, Json({{"description", description}, {"frames", perFrame}}).dump(1));
  report.outputs.push_back(infoPath.string());
  StageReport sceneStage{"scene",
                         "§3 input: volumes, cameras, lights, surfaces",
                         true,
                         secondsSince(t0),
                         {{"frames_validated", frames.size()},
                          {"first", first},
                          {"last", last},
                          {"channels", scene.volume ? Json(scene.volume->channels()) : Json::array()},
                          {"surfaces", scene.surfaces.size()},
                          {"info", infoPath.string()}}};
  report.stages.push_back(sceneStage);

  // Stage 2: per-frame features (standard preset) into out/features, with the feature views
  // of the middle frame.
  t0 = Clock::now();
  features::FeatureRunOptions fo;
  fo.frames = frames;
  fo.settings = features::presetSettings("standard");
  fo.outDir = options.outDir / "features";
  json::Json featureSummary = features::computeFeatureSequence(scene, fo, ctx);
  const int middle = frames[frames.size() / 2];
  std::vector<std::filesystem::path> previews =
      features::writeFeaturePreviews(fo.outDir, features::readFeatureFrame(fo.outDir, middle));
  report.outputs.push_back(fo.outDir.string());
  report.stages.push_back({"features",
                           "§5.2–5.4 feature channels, basis fields and shot standardisation per frame",
                           true,
                           secondsSince(t0),
                           {{"folder", fo.outDir.string()},
                            {"channels", featureSummary["channel_names"]},
                            {"bases", featureSummary["bases"]},
                            {"all_finite", featureSummary["all_finite"]},
                            {"seconds_per_frame", featureSummary["seconds_per_frame"]},
                            {"previews_frame", middle},
                            {"previews", previews.size()}}});
  if (!featureSummary["all_finite"].get<bool>())
    throw InternalError(fmt::format("non-finite feature values in {}", fo.outDir.string()));

  // Stage 3: automatic exemplar frames (paper §6), the frames an artist would paint.
  t0 = Clock::now();
  learn::SelectionSettings selection;
  const learn::SelectionResult chosen =
      learn::selectExemplars(learn::computeSelectionData(scene, selection, ctx), selection, ctx);
  const std::filesystem::path selectionPath = options.outDir / "selection.json";
  fs::writeTextAtomically(selectionPath, json::Json(chosen).dump(1));
  const std::filesystem::path plotPath = options.outDir / "selection.png";
  learn::writeCriterionPlot(plotPath, chosen);
  report.outputs.push_back(selectionPath.string());
  report.outputs.push_back(plotPath.string());
  report.stages.push_back(
      {"exemplar selection",
       "§6 automatic exemplar frames",
       true,
       secondsSince(t0),
       {{"exemplars", chosen.exemplars},
        {"validation_frame", chosen.validationFrame ? json::Json(*chosen.validationFrame) : json::Json()},
        {"file", selectionPath.string()}}});

  for (const auto& [name, paper] : kLaterStages) report.stages.push_back({name, paper, false, 0.0, nullptr});

  std::filesystem::path runPath = options.outDir / "run.json";
  report.outputs.push_back(runPath.string());
  fs::writeTextAtomically(runPath, report.toJson().dump(1));
  return report;
}

}  // namespace plume::project
