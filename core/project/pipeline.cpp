#include "project/pipeline.h"

#include <chrono>

#include "features/feature_io.h"
#include "project/new_project.h"
#include "project/project.h"
#include "project/render.h"
#include "project/train.h"
#include "project/video.h"
#include "util/resources.h"
#include "scene/scene.h"
#include "scene/scene_info.h"
#include "util/error.h"
#include "util/fs.h"
#include "util/log.h"

namespace plume::project {
namespace {

using json::Json;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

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

namespace {

/// The scene a spec names, comparable across spellings: builtin specs as they are, paths absolute
/// and normalised.
std::string sceneIdentity(const std::string& spec) {
  if (spec.rfind("builtin:", 0) == 0) return spec;
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::weakly_canonical(std::filesystem::absolute(spec), ec);
  return ec ? std::filesystem::absolute(spec).lexically_normal().string() : p.string();
}

/// How an existing project differs from what `run` was asked for ("" when it does not): its
/// scene, then the feature settings given.
std::string projectDifference(const std::filesystem::path& projectDir, const Project& existing,
                              const std::string& sceneSpec, const RunOptions& options) {
  const std::string had = sceneIdentity(resolvedScene(projectDir, existing)), wanted = sceneIdentity(sceneSpec);
  if (had != wanted) return fmt::format("a project made for the scene '{}', not '{}'", had, wanted);
  std::string settings;
  if (options.featureQuality && *options.featureQuality != existing.featureQuality)
    settings += fmt::format("the '{}' feature preset, not '{}'", existing.featureQuality, *options.featureQuality);
  const auto width = existing.featureSettings.find("width");
  const std::string hadWidth = width == existing.featureSettings.end() ? "the preset's" : width->second;
  if (options.featureWidth && hadWidth != std::to_string(*options.featureWidth))
    settings += fmt::format("{}features {} pixels wide, not {}", settings.empty() ? "" : " and ", hadWidth,
                            *options.featureWidth);
  return settings.empty() ? "" : "a project of this scene with " + settings;
}

/// An existing project in `projectDir` is resumed when it was made for `sceneSpec` with the
/// feature settings given; another is refused, or with `force` moved aside (never deleted).
void keepOrMoveAside(const std::filesystem::path& projectDir, const std::string& sceneSpec, const RunOptions& options) {
  const Project existing = loadProject(projectDir);
  const std::string difference = projectDifference(projectDir, existing, sceneSpec, options);
  if (difference.empty()) return;
  if (!options.force)
    throw InputError(fmt::format("this folder holds {}: choose another --out, or --force to move that project aside "
                                 "and start a new one",
                                 difference),
                     {.file = manifestPath(projectDir).string()});
  for (int n = 1;; ++n) {
    const std::filesystem::path aside = projectDir.string() + fmt::format(".replaced-{}", n);
    if (std::filesystem::exists(aside)) continue;
    std::filesystem::rename(projectDir, aside);
    log::warn("{} was moved aside to {}", difference, aside.string());
    return;
  }
}

/// Whether a bundled example project has the feature settings `run` was asked for.
bool exampleMatches(const Project& example, const RunOptions& options) {
  const auto width = example.featureSettings.find("width");
  return (!options.featureQuality || *options.featureQuality == example.featureQuality) &&
         (!options.featureWidth ||
          (width != example.featureSettings.end() && width->second == std::to_string(*options.featureWidth)));
}

}  // namespace

RunReport runPipeline(const std::string& sceneSpec, const RunOptions& options, gpu::Context& gl, const RunContext& ctx) {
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
  // The render settings are checked now, before minutes of exemplar and feature work: a typo
  // in --set fails at once (against the kept project's style, else a new project's).
  {
    const std::filesystem::path kept = options.outDir / "project";
    const Project p = std::filesystem::exists(manifestPath(kept)) ? loadProject(kept) : Project{};
    renderSettingsFor(p, scene.fps, options.renderOverrides, manifestPath(kept).string());
  }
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

  // Stage 2: the project — the example bundled for a builtin scene (its exemplars painted by
  // resources/examples/make_examples.sh), else a new project whose exemplar frames are chosen
  // automatically (§6) and made from their own features (the paper's Colliding Smokes route).
  t0 = Clock::now();
  const std::filesystem::path projectDir = options.outDir / "project";
  Json projectDetails = {{"folder", projectDir.string()}};
  if (std::filesystem::exists(manifestPath(projectDir))) keepOrMoveAside(projectDir, sceneSpec, options);
  if (!std::filesystem::exists(manifestPath(projectDir))) {
    // Only the plain builtin spec matches the example's frames (options change the simulation).
    const bool plainBuiltin = sceneSpec.rfind("builtin:", 0) == 0 && sceneSpec.find('?') == std::string::npos;
    std::optional<std::filesystem::path> example = plainBuiltin ? bundledExample(sceneSpec.substr(8)) : std::nullopt;
    if (example && !exampleMatches(loadProject(*example), options)) example.reset();
    if (example) {
      Project p = loadProject(*example);
      p.scene = sceneSpec;
      saveProject(projectDir, p);
      projectDetails["source"] = "bundled example " + example->string();
    } else {
      NewProjectOptions np;
      if (options.featureQuality) np.featureQuality = *options.featureQuality;
      if (options.featureWidth) np.width = *options.featureWidth;
      createProject(sceneSpec, projectDir, np, ctx);
      exemplarsFromRender(projectDir, learn::RenderExemplarSettings{}, ctx);
      projectDetails["source"] = "exemplars selected automatically and made from their frames' features";
    }
  } else {
    projectDetails["source"] = "existing project (kept)";
  }
  {
    const Project p = loadProject(projectDir);
    Json exemplars = Json::array();
    for (const auto& e : p.exemplars) exemplars.push_back(e.frame);
    projectDetails["exemplars"] = exemplars;
  }
  report.outputs.push_back(projectDir.string());
  report.stages.push_back({"project", "§6 exemplar frames and their annotations", true, secondsSince(t0), projectDetails});

  // Stage 3: training (§7).
  t0 = Clock::now();
  const TrainReport trained = trainProject(projectDir, {}, ctx);
  Json attributes = Json::object();
  for (const auto& [name, a] : {std::pair{"color", &trained.style.selection.color},
                                std::pair{"width", &trained.style.selection.width},
                                std::pair{"length", &trained.style.selection.length},
                                std::pair{"orientation", &trained.style.selection.orientation}})
    attributes[name] = {{"features", a->chosen}, {"held_out_error", a->error}};
  report.stages.push_back({"training",
                           "§7 colour, width, length and orientation models",
                           true,
                           secondsSince(t0),
                           {{"style", trained.stylePath.string()},
                            {"attributes", attributes},
                            {"warnings", trained.warnings},
                            {"feature_seconds", trained.featureSeconds}}});

  // Stage 4: features of every frame, transfer (§7–8), strokes and painting (§9).
  t0 = Clock::now();
  const RenderSettings rs = renderSettingsFor(projectDir, options.renderOverrides);
  RenderSettings withVideo = rs;
  if (findFfmpeg()) withVideo.videoFile = options.outDir / "animation.mp4";
  const Json rendered = renderProject(projectDir, frames, options.outDir, {}, withVideo, gl, ctx);
  report.outputs.push_back((options.outDir / "frames").string());
  for (const auto& [key, path] : rendered["outputs"].items())
    if (key == "gif" || key == "video") report.outputs.push_back(path.get<std::string>());
  report.stages.push_back({"render",
                           "§5 features, §7–8 transfer, §9 strokes and painting",
                           true,
                           secondsSince(t0),
                           {{"style", rendered["style"]},
                            {"canvas", rendered["canvas"]},
                            {"mean_strokes", rendered["mean_strokes"]},
                            {"mean_void_ratio", rendered["mean_void_ratio"]},
                            {"mean_delta_e", rendered["mean_delta_e"]},
                            {"stroke_layer_void_fraction", rendered["stroke_layer_void_fraction"]},
                            {"mean_inserted_after_first", rendered["mean_inserted_after_first"]},
                            {"mean_deleted", rendered["mean_deleted"]},
                            {"flicker", rendered["flicker"]},
                            {"seconds", rendered["seconds"]},
                            {"features", rendered["transfer"].value("features", Json())},
                            {"summary", (options.outDir / "render.json").string()}}});

  // Feature views of the middle frame, for looking at what the style was transferred from.
  const int middle = frames[frames.size() / 2];
  features::writeFeaturePreviews(projectDir / "features", features::readFeatureFrame(projectDir / "features", middle));

  std::filesystem::path runPath = options.outDir / "run.json";
  report.outputs.push_back(runPath.string());
  fs::writeTextAtomically(runPath, report.toJson().dump(1));
  return report;
}

}  // namespace plume::project
