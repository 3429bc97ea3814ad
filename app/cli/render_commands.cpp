// plume-cli pipeline commands: run (the whole pipeline on a scene) and render (a project's or a
// scene's shot with a style: transfer, strokes, painting, video).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "cli/common.h"
#include "gpu/headless/headless_context.h"
#include "project/new_project.h"
#include "project/pipeline.h"
#include "project/project.h"
#include "project/render.h"
#include "scene/scene.h"
#include "util/error.h"
#include "util/frame_range.h"

namespace plume::cli {
namespace {

using json::Json;

struct RenderCli {
  std::string target, out = "plume-out", frames, style, video, paintStyle;
  int canvas = 0;
  std::vector<std::string> set;
  std::optional<std::string> quality;  ///< run: feature preset of a new project
  std::optional<int> width;            ///< run: feature width of a new project
  bool noExr = false, noGif = false, noReplay = false, force = false;
};

/// Overrides from the convenience options, then --set.
std::vector<std::string> overridesOf(const RenderCli& o) {
  std::vector<std::string> all;
  if (!o.paintStyle.empty()) all.push_back("paint.style=" + o.paintStyle);
  if (o.canvas > 0) all.push_back("paint.canvas_width=" + std::to_string(o.canvas));
  all.insert(all.end(), o.set.begin(), o.set.end());
  return all;
}

std::string renderText(const Json& r) {
  std::string text = fmt::format("rendered {} frame(s) of {} ({} style, {}×{} canvas) → {}\n", r["frames"].size(),
                                 r["project"].get<std::string>(), r["style"].get<std::string>(),
                                 r["canvas"][0].get<int>(), r["canvas"][1].get<int>(),
                                 r["outputs"]["frames"].get<std::string>());
  text += fmt::format("  strokes per frame {:.0f} ({:.1f} per 1000 mask pixels), void ratio mean {:.2f} % (max {:.2f} %)\n",
                      r["mean_strokes"].get<double>(), r["mean_strokes_per_1000_mask_pixels"].get<double>(),
                      100.0 * r["mean_void_ratio"].get<double>(), 100.0 * r["max_void_ratio"].get<double>());
  text += fmt::format("  painting: mean ΔE {:.2f} from the transferred colour inside the mask; unpainted mask pixels "
                      "{:.1e} (max {:.1e} in a frame)\n",
                      r["mean_delta_e"].get<double>(), r["stroke_layer_void_fraction"].get<double>(),
                      r["max_stroke_layer_void_fraction"].get<double>());
  if (r["frames"].size() > 1)
    text += fmt::format("  coherence: {:.1f} strokes inserted per frame after the first, {:.1f} deleted per frame; "
                        "flicker {:.2f}\n",
                        r["mean_inserted_after_first"].get<double>(), r["mean_deleted"].get<double>(),
                        r["flicker"].get<double>());
  if (const auto co = r.find("color_optimization"); co != r.end() && !co->empty()) {
    double before = 0.0, after = 0.0;
    for (const Json& f : *co) before += f["mean_delta_e_before"].get<double>(), after += f["mean_delta_e_after"].get<double>();
    text += fmt::format("  colour optimisation: mean ΔE {:.2f} → {:.2f} ({:.0f} % of the unoptimised; mean over {} frame(s))\n",
                        before / double(co->size()), after / double(co->size()),
                        before > 0.0 ? 100.0 * after / before : 100.0, co->size());
  }
  const Json& s = r["seconds"];
  text += fmt::format("  seconds: transfer {:.1f}, strokes {:.1f}, painting {:.1f} ({:.2f} s per frame for strokes and "
                      "painting)\n",
                      s["transfer"].get<double>(), s["strokes"].get<double>(), s["painting"].get<double>(),
                      s["per_frame"].get<double>());
  for (const auto& [key, path] : r["outputs"].items())
    if (key == "gif" || key == "video") text += fmt::format("  wrote {}\n", path.get<std::string>());
  return text;
}

int cmdRender(const Globals& g, const RenderCli& o) {
  ProgressPrinter progress(g);
  RunContext ctx = makeContext(g, progress);
  std::filesystem::path projectDir = o.target;
  if (!std::filesystem::exists(project::manifestPath(projectDir))) {
    // A bare scene: it needs a style, and gets a project of its own in OUT/project for its features.
    if (o.style.empty())
      throw UsageError(fmt::format(
          "render {} needs --style FILE: a style.json made by `plume-cli train PROJECT` (paint a project's "
          "exemplars in the app, or `plume-cli new {} P && plume-cli exemplar-from-render P && plume-cli train P`), "
          "or render a project folder",
          o.target, o.target));
    projectDir = std::filesystem::path(o.out) / "project";
    if (!std::filesystem::exists(project::manifestPath(projectDir))) {
      project::NewProjectOptions np;
      np.select = false;
      project::createProject(o.target, projectDir, np, ctx);
    }
  }
  const project::Project p = project::loadProject(projectDir);
  const scene::Scene scene = scene::openScene(project::resolvedScene(projectDir, p), ctx);
  project::RenderSettings settings = project::renderSettingsFor(projectDir, overridesOf(o));
  settings.writeExr = !o.noExr;
  settings.gif = !o.noGif;
  settings.videoFile = o.video;
  settings.replay = !o.noReplay;
  const std::vector<int> frames = framesOrAll(o.frames, scene.frameStart, scene.frameEnd);
  std::unique_ptr<gpu::Context> gl = gpu::createHeadlessContext();
  const Json r = project::renderProject(projectDir, frames, o.out, o.style, settings, *gl, ctx);
  emit(g, r, renderText(r));
  return 0;
}

int cmdRun(const Globals& g, const RenderCli& o) {
  ProgressPrinter progress(g);
  RunContext ctx = makeContext(g, progress);
  project::RunOptions ro;
  ro.outDir = o.out;
  ro.renderOverrides = overridesOf(o);
  ro.force = o.force;
  ro.featureQuality = o.quality;
  ro.featureWidth = o.width;
  if (!o.frames.empty()) {
    FrameRange r = parseFrameRange(o.frames);
    ro.frameStart = r.first;
    ro.frameEnd = r.last;
    ro.frameStep = r.step;
  }
  std::unique_ptr<gpu::Context> gl = gpu::createHeadlessContext();
  project::RunReport report = project::runPipeline(o.target, ro, *gl, ctx);
  std::string text = fmt::format("plume run {} → {}\n", o.target, o.out);
  for (const auto& s : report.stages) text += fmt::format("  {:<20} done in {:7.1f} s\n", s.name, s.seconds);
  for (const auto& s : report.stages)
    if (s.name == "render")
      text += fmt::format("  {:.0f} strokes per frame, void ratio {:.2f} %, flicker {:.2f}, mean ΔE {:.2f}, unpainted "
                          "mask pixels {:.1e}\n",
                          s.details["mean_strokes"].get<double>(), 100.0 * s.details["mean_void_ratio"].get<double>(),
                          s.details["flicker"].get<double>(), s.details["mean_delta_e"].get<double>(),
                          s.details["stroke_layer_void_fraction"].get<double>());
  for (const auto& p : report.outputs) text += fmt::format("  wrote {}\n", p);
  emit(g, report.toJson(), text);
  return 0;
}

void addRenderOptions(CLI::App* sub, RenderCli& o) {
  sub->add_option("--out", o.out, "output folder (default plume-out)");
  sub->add_option("--frames", o.frames, "A:B[:S] (default: all)");
  sub->add_option("--paint-style", o.paintStyle, "oil | pencil | charcoal | transparent (default: the project's, oil)")
      ->check(CLI::IsMember({"oil", "pencil", "charcoal", "transparent"}));
  sub->add_option("--canvas", o.canvas, "canvas width in pixels (default 1024; height from the shot's aspect)")
      ->check(CLI::Range(16, 16384));
  sub->add_option("--set", o.set,
                  "GROUP.KEY=VALUE overrides: strokes.width_factor=0.3, paint.glossiness=40, "
                  "color_optimization.iterations=8 (repeat)");
}

}  // namespace

void registerRenderCommands(CLI::App& app, Globals& g, Action& selected) {
  auto o = std::make_shared<RenderCli>();
  auto* run = app.add_subcommand("run", "the whole pipeline on a scene: exemplars, training, transfer, strokes, painting");
  run->add_option("SCENE", o->target)->required();
  addRenderOptions(run, *o);
  run->add_option("--quality", o->quality,
                  "feature preset of a new project: draft | standard | reference (default standard); an existing "
                  "project with another is refused")
      ->check(CLI::IsMember({"draft", "standard", "reference"}));
  run->add_option("--width", o->width,
                  "feature (exemplar) width of a new project in pixels (default 512); an existing project with "
                  "another is refused")
      ->check(CLI::Range(8, 16384));
  run->add_flag("--force", o->force,
                "when --out holds a project made for another scene or with other feature settings, move it aside "
                "(project.replaced-N) and start a new one instead of refusing");
  addCommand(run, g, selected, [&g, o] { return cmdRun(g, *o); });

  auto* render = app.add_subcommand(
      "render", "paint a shot: a project (its style) or a scene with --style → PNG/EXR frames, strokes, GIF/MP4");
  render->add_option("TARGET", o->target, "a project folder, or a scene (then --style is required)")->required();
  addRenderOptions(render, *o);
  render->add_option("--style", o->style, "a style file instead of the project's style.json")->check(CLI::ExistingFile);
  render->add_option("--video", o->video, "also write this video (.mp4 needs ffmpeg; .gif)");
  render->add_flag("--no-exr", o->noExr, "PNG frames only");
  render->add_flag("--no-gif", o->noGif, "no animation.gif");
  render->add_flag("--no-replay", o->noReplay,
                   "without saved anchor state, start fresh strokes at the first frame instead of replaying the "
                   "earlier frames (faster; the frames then differ from a full render's)");
  addCommand(render, g, selected, [&g, o] { return cmdRender(g, *o); });
}

}  // namespace plume::cli
