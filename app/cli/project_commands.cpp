// plume-cli project commands: new, train, transfer, exemplar-from-render, import-exemplars.
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/common.h"
#include "learn/exemplar_from_render.h"
#include "project/new_project.h"
#include "project/project.h"
#include "project/release_exemplars.h"
#include "project/train.h"
#include "scene/scene.h"
#include "util/frame_range.h"

namespace plume::cli {
namespace {

using json::Json;

int cmdNew(const Globals& g, const std::string& spec, const std::string& dir,
           const plume::project::NewProjectOptions& options) {
  ProgressPrinter progress(g);
  plume::RunContext ctx = makeContext(g, progress);
  const plume::project::NewProjectResult r = plume::project::createProject(spec, dir, options, ctx);
  Json summary = {{"project", dir}, {"scene", r.project.scene}, {"exemplars", Json::array()}};
  std::string text = fmt::format("new project {} for {}\n", dir, spec);
  for (const auto& e : r.project.exemplars) {
    summary["exemplars"].push_back({{"frame", e.frame}, {"width", e.width}, {"height", e.height}});
    text += fmt::format("  exemplar frame {} ({}×{}), to paint\n", e.frame, e.width, e.height);
  }
  if (r.project.validationFrame) {
    summary["validation_frame"] = *r.project.validationFrame;
    text += fmt::format("  validation frame {}\n", *r.project.validationFrame);
  }
  if (r.selection) summary["selection"] = *r.selection;
  if (!options.select) text += "  no exemplar selection (--no-select): add exemplar frames in the app\n";
  emit(g, summary, text);
  return 0;
}

int cmdTrain(const Globals& g, const std::string& dir) {
  ProgressPrinter progress(g);
  plume::RunContext ctx = makeContext(g, progress);
  const plume::project::TrainReport r = plume::project::trainProject(dir, {}, ctx);
  Json summary = {{"project", dir},
                  {"style", r.stylePath.string()},
                  {"frames", r.style.learnFrames},
                  {"features", r.style.features},
                  {"warnings", r.warnings},
                  {"seconds",
                   {{"features", r.featureSeconds},
                    {"sums", r.timings.sums},
                    {"selection", r.timings.selection},
                    {"fits", r.timings.fits},
                    {"color", r.timings.color},
                    {"training", r.timings.total}}}};
  std::string text = fmt::format("trained {} on exemplar frame(s)", dir);
  for (int f : r.style.learnFrames) text += fmt::format(" {}", f);
  text += fmt::format(" → {}\n", r.stylePath.string());
  const std::pair<const char*, const plume::learn::AttributeSelection*> attrs[] = {
      {"color", &r.style.selection.color},
      {"width", &r.style.selection.width},
      {"length", &r.style.selection.length},
      {"orientation", &r.style.selection.orientation}};
  for (const auto& [name, a] : attrs) {
    Json imp = Json::object();
    for (const auto& i : a->importance) imp[i.name] = i.importance;
    summary["attributes"][name] = {{"chosen", a->chosen},
                                   {"held_out_error", a->error},
                                   {"baseline_error", a->baselineError},
                                   {"selected", a->selected},
                                   {"note", a->note},
                                   {"importance", imp}};
    std::string chosen;
    for (const auto& c : a->chosen) chosen += (chosen.empty() ? "" : ", ") + c;
    text += fmt::format("  {:<12} held-out error {:.4g} (no feature: {:.4g})  features: {}\n", name, a->error,
                        a->baselineError,
                        !a->selected     ? "all (" + (a->note.empty() ? std::string("selection off") : a->note) + ")"
                        : chosen.empty() ? std::string("none (the constant model is best)")
                                         : chosen);
  }
  if (r.validation) {
    const plume::project::ValidationError& v = *r.validation;
    summary["validation"] = plume::project::toJson(v);
    text += fmt::format("  validation frame {} (held out): colour ΔE {:.2f}, width {:.0f} %, length {:.0f} %, "
                        "orientation {:.1f}° off, over {} painted pixels\n",
                        v.frame, v.colorDeltaE, 100.0 * v.widthRelative, 100.0 * v.lengthRelative,
                        v.orientationDegrees, v.pixels);
  }
  for (const std::string& w : r.warnings) text += "  warning: " + w + "\n";
  text += fmt::format("  features {:.1f} s, training {:.2f} s\n", r.featureSeconds, r.timings.total);
  emit(g, summary, text);
  return 0;
}

int cmdTransfer(const Globals& g, const std::string& dir, const std::string& frames, const std::string& out,
                const std::string& style, const learn::OrientationSmoothingSettings& smoothing) {
  ProgressPrinter progress(g);
  plume::RunContext ctx = makeContext(g, progress);
  const plume::project::Project p = plume::project::loadProject(dir);
  const plume::scene::Scene scene = plume::scene::openScene(plume::project::resolvedScene(dir, p), ctx);
  const std::vector<int> list = frames.empty() ? plume::FrameRange{scene.frameStart, scene.frameEnd, 1}.frames()
                                               : plume::parseFrameRange(frames).frames();
  Json summary = plume::project::transferProject(dir, list, out, style, ctx, {}, smoothing);
  std::string text = fmt::format("transferred {} to {} frame(s) in {}, {:.3f} s/frame, {}\n", dir, list.size(), out,
                                 summary["transfer_seconds_per_frame"].get<double>(),
                                 summary["all_finite"].get<bool>() ? "all finite" : "NON-FINITE VALUES");
  if (summary.contains("warnings"))
    for (const auto& w : summary["warnings"]) text += "  warning: " + w.get<std::string>() + "\n";
  emit(g, summary, text);
  return summary["all_finite"].get<bool>() ? 0 : 4;
}

int cmdExemplarFromRender(const Globals& g, const std::string& dir, const plume::learn::RenderExemplarSettings& s,
                          bool force) {
  ProgressPrinter progress(g);
  plume::RunContext ctx = makeContext(g, progress);
  const auto made = plume::project::exemplarsFromRender(dir, s, ctx, force);
  Json summary = {{"project", dir}, {"exemplars", Json::array()}};
  const std::string colors = s.colors == plume::learn::ExemplarColors::Palette ? s.colorFeature + " through the palette"
                                                                                 : "the rendered colours";
  std::string text = fmt::format("exemplars of {} made from their frames' features ({}, strokes along {})\n", dir,
                                 colors, s.basis);
  for (const auto& [frame, strokes] : made) {
    summary["exemplars"].push_back({{"frame", frame}, {"strokes", strokes}});
    text += fmt::format("  frame {}: colour layer, mask and {} strokes\n", frame, strokes);
  }
  emit(g, summary, text);
  return 0;
}

int cmdImportExemplars(const Globals& g, const std::string& dir, const std::string& release) {
  ProgressPrinter progress(g);
  plume::RunContext ctx = makeContext(g, progress);
  const std::vector<int> frames = plume::project::importReleaseExemplars(dir, release, ctx);
  std::string text = fmt::format("imported {} exemplar(s) from {} into {}:", frames.size(), release, dir);
  for (int f : frames) text += fmt::format(" {}", f);
  emit(g, {{"project", dir}, {"release", release}, {"frames", frames}}, text + "\n");
  return 0;
}

}  // namespace

void registerProjectCommands(CLI::App& app, Globals& g, Action& selected) {
  struct Opts {
    std::string scene, projectDir, frames, out = "plume-out", style;
    project::NewProjectOptions newOptions;
    bool noSelect = false;
    learn::RenderExemplarSettings fromRender;
    std::string fromRenderColors = "render";
    learn::OrientationSmoothingSettings smoothing;
    bool noSmooth = false, force = false;
    std::string release;
  };
  auto o = std::make_shared<Opts>();

  auto* np = app.add_subcommand("new", "create a project folder: exemplar frames chosen automatically, ready to paint");
  np->add_option("SCENE", o->scene)->required();
  np->add_option("PROJECT", o->projectDir, "project folder to create (must not hold a project)")->required();
  np->add_option("--quality", o->newOptions.featureQuality, "feature preset: draft | standard | reference")
      ->check(CLI::IsMember({"draft", "standard", "reference"}));
  np->add_option("--width", o->newOptions.width, "exemplar width in pixels (default 512)");
  np->add_option("--max-exemplars", o->newOptions.selection.maxExemplars, "most exemplars (default 4)");
  np->add_flag("--no-select", o->noSelect, "do not select exemplar frames");
  addCommand(np, g, selected, [&g, o] {
    o->newOptions.select = !o->noSelect;
    return cmdNew(g, o->scene, o->projectDir, o->newOptions);
  });

  auto* tr =
      app.add_subcommand("train", "fit the style of a project's painted exemplars (paper §7) → PROJECT/style.json");
  tr->add_option("PROJECT", o->projectDir)->required();
  addCommand(tr, g, selected, [&g, o] { return cmdTrain(g, o->projectDir); });

  auto* tf = app.add_subcommand("transfer", "apply a project's style to frames: colour, width, length, orientation");
  tf->add_option("PROJECT", o->projectDir)->required();
  tf->add_option("--frames", o->frames, "A:B[:S] (default: all)");
  tf->add_option("--out", o->out, "folder for attributes_NNNN.exr and previews (default plume-out)");
  tf->add_option("--style", o->style, "a style file instead of PROJECT/style.json");
  tf->add_flag("--no-smooth", o->noSmooth, "write the per-frame orientation unsmoothed (no space–time smoothing)");
  tf->add_option("--smooth-spatial", o->smoothing.lambdaSpatial, "orientation smoothing λ_s (default 1e-5)");
  tf->add_option("--smooth-temporal", o->smoothing.lambdaTemporal, "orientation smoothing λ_t (default 0.01)");
  tf->add_option("--smooth-window", o->smoothing.windowRadius, "half-width w in native frames (default: derived, 11)");
  addCommand(tf, g, selected, [&g, o] {
    o->smoothing.enabled = !o->noSmooth;
    return cmdTransfer(g, o->projectDir, o->frames, o->out, o->style, o->smoothing);
  });

  auto* ie = app.add_subcommand("import-exemplars",
                                "import the released code's exemplars (annotation_NNN.json, exemplar_NNN.png, alpha_NNN.png)");
  ie->add_option("PROJECT", o->projectDir)->required();
  ie->add_option("DIR", o->release, "folder with the release's exemplar files (or one holding exemplar/)")
      ->required()
      ->check(CLI::ExistingDirectory);
  addCommand(ie, g, selected, [&g, o] { return cmdImportExemplars(g, o->projectDir, o->release); });

  learn::RenderExemplarSettings& fromRender = o->fromRender;
  auto* efr = app.add_subcommand(
      "exemplar-from-render", "make a project's exemplars from their frames' own features (palette + basis strokes)");
  efr->add_option("PROJECT", o->projectDir)->required();
  efr->add_option("--colors", o->fromRenderColors,
                  "render (default: the frame as rendered, the scene's own colours) | palette (--color-feature "
                  "through a fixed palette)")
      ->check(CLI::IsMember({"render", "palette"}));
  efr->add_option("--exposure", fromRender.exposure,
                  "render colours: multiplier of the linear colour (default: chosen from the exemplar frames)")
      ->check(CLI::PositiveNumber);
  efr->add_option("--color-feature", fromRender.colorFeature, "palette colours: standardised feature through the palette");
  efr->add_option("--basis", fromRender.basis, "basis field the strokes follow (default silhouette_guided_para)");
  efr->add_option("--spacing", fromRender.spacing, "anchor spacing, fraction of the longer side (default 0.05)");
  efr->add_option("--length", fromRender.length, "stroke length, fraction of the longer side (default 0.08)");
  efr->add_option("--width", fromRender.width, "base stroke width, fraction of the longer side (default 0.02)");
  efr->add_option("--stroke-seed", fromRender.seed, "anchor jitter seed");
  efr->add_flag("--force", o->force, "replace exemplars an artist has painted too");
  addCommand(efr, g, selected, [&g, o, efr] {
    o->fromRender.colors = o->fromRenderColors == "palette" ? learn::ExemplarColors::Palette : learn::ExemplarColors::Render;
    o->fromRender.exposureGiven = efr->count("--exposure") > 0;
    return cmdExemplarFromRender(g, o->projectDir, o->fromRender, o->force);
  });
}

}  // namespace plume::cli
