// plume-cli: the headless front end. Parses options, calls core, maps errors to exit codes
// (0 ok, 2 usage, 3 bad input, 4 internal). All work lives in core/.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <mutex>

#include <unistd.h>

#include <CLI/CLI.hpp>

#include "features/feature_catalog.h"
#include "features/feature_run.h"
#include "features/settings_table.h"
#include "learn/criterion_plot.h"
#include "learn/exemplar_selection.h"
#include "learn/selection_features.h"
#include "project/new_project.h"
#include "project/pipeline.h"
#include "project/project.h"
#include "project/train.h"
#include "scene/builtin/builtin_scenes.h"
#include "scene/scene.h"
#include "scene/scene_export.h"
#include "scene/scene_file.h"
#include "scene/scene_info.h"
#include "util/error.h"
#include "util/frame_range.h"
#include "util/fs.h"
#include "util/log.h"

namespace {

using plume::json::Json;

struct Globals {
  int threads = 0;
  std::uint64_t seed = 0;
  bool json = false;
  bool quiet = false;
};

/// Progress on stderr: one line per stage with an ETA, updated in place at most 5 times a
/// second on a terminal; elsewhere (logs, CI) only each stage's completion line.
class ProgressPrinter {
 public:
  explicit ProgressPrinter(bool enabled) : enabled_(enabled), tty_(isatty(fileno(stderr)) != 0) {}
  void operator()(double fraction, std::string_view stage) {
    if (!enabled_) return;
    std::lock_guard lock(mutex_);
    auto now = std::chrono::steady_clock::now();
    if (stage != stage_) {
      if (!stage_.empty() && tty_) std::fprintf(stderr, "\n");
      stage_ = std::string(stage);
      start_ = now;
      last_ = now - std::chrono::seconds(1);
      done_ = false;
    }
    const bool finished = fraction >= 1.0;
    if (done_ || (!finished && (!tty_ || now - last_ < std::chrono::milliseconds(200)))) return;
    last_ = now;
    double elapsed = std::chrono::duration<double>(now - start_).count();
    double eta = fraction > 0.01 ? elapsed * (1.0 - fraction) / fraction : 0.0;
    if (finished) {
      done_ = true;
      std::fprintf(stderr, "%s%-24s done in %.1fs%s", tty_ ? "\r" : "", stage_.c_str(), elapsed, tty_ ? "" : "\n");
    } else {
      std::fprintf(stderr, "\r%-24s %5.1f%%  %6.1fs elapsed  ETA %6.1fs", stage_.c_str(), 100.0 * fraction, elapsed,
                   eta);
    }
    std::fflush(stderr);
  }
  ~ProgressPrinter() {
    if (enabled_ && tty_ && !stage_.empty()) std::fprintf(stderr, "\n");
  }

 private:
  bool enabled_;
  bool tty_;
  bool done_ = false;
  std::mutex mutex_;
  std::string stage_;
  std::chrono::steady_clock::time_point start_, last_;
};

plume::RunContext makeContext(const Globals& g, ProgressPrinter& progress) {
  plume::RunContext ctx;
  ctx.threads = g.threads;
  ctx.seed = g.seed;
  ctx.progress = [&progress](double f, std::string_view s) { progress(f, s); };
  return ctx;
}

void emit(const Globals& g, const Json& summary, const std::string& text) {
  if (g.json)
    std::cout << summary.dump(1) << "\n";
  else
    std::cout << text;
}

int cmdInfo(const Globals& g, const std::string& spec, const std::vector<std::string>& frameArgs) {
  ProgressPrinter progress(!g.quiet);
  plume::RunContext ctx = makeContext(g, progress);
  plume::scene::Scene scene = plume::scene::openScene(spec, ctx);
  std::vector<int> frames;
  for (const std::string& f : frameArgs)
    for (int v : plume::parseFrameRange(f).frames()) frames.push_back(v);
  Json d = plume::scene::describeScene(scene, frames, ctx);
  emit(g, d, plume::scene::formatSceneDescription(d));
  return 0;
}

int cmdExport(const Globals& g, const std::string& spec, const std::string& dir, const std::string& frames, bool half) {
  ProgressPrinter progress(!g.quiet);
  plume::RunContext ctx = makeContext(g, progress);
  plume::scene::Scene scene = plume::scene::openScene(spec, ctx);
  plume::scene::ExportOptions o;
  o.halfPrecision = half;
  if (!frames.empty()) {
    plume::FrameRange r = plume::parseFrameRange(frames);
    if (r.step != 1) throw plume::UsageError("export-vdb exports consecutive frames: --frames A:B without a step");
    o.frameStart = r.first;
    o.frameEnd = r.last;
  }
  Json doc = plume::scene::exportScene(scene, dir, o, ctx);
  Json summary = {{"scene", spec}, {"out", dir}, {"scene_file", dir + "/scene.json"}, {"frames", doc["frames"]}};
  emit(g, summary, fmt::format("exported {} to {} (scene file {}/scene.json)\n", spec, dir, dir));
  return 0;
}

int cmdImport(const Globals& g, const std::string& input, const std::string& output) {
  std::filesystem::path in(input);
  if (std::filesystem::is_directory(in)) in /= "scene.json";
  Json doc = plume::json::parseFile(in);
  if (!plume::scene::isBlenderDataExport(doc))
    throw plume::InputError("not a Blender data export (expected keys 'domain', 'vdb_files', 'camera')",
                            {.file = in.string()});
  Json converted = plume::scene::convertBlenderDataExport(doc, in);
  // Paths in the converted document are relative to the input; rebase them onto the output.
  std::filesystem::path outDir = std::filesystem::absolute(output).parent_path();
  std::filesystem::path volume =
      std::filesystem::absolute(in.parent_path()) / converted["volume"]["files"].get<std::string>();
  converted["volume"]["files"] = std::filesystem::relative(volume, outDir).string();
  // Read it back before writing, so a file Plume cannot open is never produced.
  plume::scene::sceneFromJson(converted, in.string(), in.parent_path());
  plume::fs::writeTextAtomically(output, converted.dump(1));
  emit(g, {{"input", in.string()}, {"output", output}}, fmt::format("wrote {}\n", output));
  return 0;
}

int cmdRun(const Globals& g, const std::string& spec, const std::string& out, const std::string& frames) {
  ProgressPrinter progress(!g.quiet);
  plume::RunContext ctx = makeContext(g, progress);
  plume::project::RunOptions o;
  o.outDir = out;
  if (!frames.empty()) {
    plume::FrameRange r = plume::parseFrameRange(frames);
    o.frameStart = r.first;
    o.frameEnd = r.last;
    o.frameStep = r.step;
  }
  plume::project::RunReport report = plume::project::runPipeline(spec, o, ctx);
  std::string text = fmt::format("plume run {} → {}\n", spec, out);
  for (const auto& s : report.stages) {
    if (s.available)
      text += fmt::format("  {:<34} done in {:.2f} s\n", s.name, s.seconds);
    else
      text += fmt::format("  {:<34} not available yet ({})\n", s.name, s.paper);
  }
  for (const auto& p : report.outputs) text += fmt::format("  wrote {}\n", p);
  emit(g, report.toJson(), text);
  return 0;
}

struct FeatureCli {
  std::string quality = "standard";
  bool preview = false;
  bool list = false;
  bool noBases = false;
  int width = 0;
  int statsStep = 6;
  int basisWindow = -1;
  std::string statsFile;
  std::vector<std::string> set;
};

int cmdFeatures(const Globals& g, const std::string& spec, const std::string& frames, const std::string& out,
                const FeatureCli& fc) {
  const std::string& quality = fc.quality;
  ProgressPrinter progress(!g.quiet);
  plume::RunContext ctx = makeContext(g, progress);
  plume::scene::Scene scene = plume::scene::openScene(spec, ctx);
  if (fc.list) {
    Json entries = Json::array();
    std::string text = fmt::format("feature channels of {}\n", spec);
    for (const auto& c : plume::features::featureCatalog(scene)) {
      entries.push_back({{"channel", c.name},
                         {"paper", c.paper},
                         {"meaning", c.meaning},
                         {"yielded", c.yielded},
                         {"reason", c.reason}});
      text +=
          fmt::format("  {} {:<32} {:<14} {} ({})\n", c.yielded ? "yes" : " no", c.name, c.paper, c.meaning, c.reason);
    }
    emit(g, {{"scene", spec}, {"channels", entries}}, text);
    return 0;
  }
  plume::features::FeatureRunOptions o;
  o.preset = quality;
  o.settings = plume::features::presetSettings(quality);
  if (fc.width > 0) o.settings.width = fc.width;
  o.bases = !fc.noBases;
  o.statsStep = fc.statsStep;
  o.statsFile = fc.statsFile;
  o.smoothing.windowRadius = fc.basisWindow;
  for (const std::string& a : fc.set) plume::features::applySetting(o.settings, o.smoothing, o.standardization, a);
  o.frames = frames.empty() ? plume::FrameRange{scene.frameStart, scene.frameEnd, 1}.frames()
                            : plume::parseFrameRange(frames).frames();
  o.outDir = out;
  o.previews = fc.preview;
  Json summary = plume::features::computeFeatureSequence(scene, o, ctx);
  std::string text = fmt::format("features of {} ({} preset): {} frame(s), {:.2f} s/frame, {}\n", spec, quality,
                                 summary["frames"].size(), summary["seconds_per_frame"].get<double>(),
                                 summary["all_finite"].get<bool>() ? "all finite" : "NON-FINITE VALUES");
  const Json& stdz = summary["standardized_channels"];
  text += fmt::format("  {:<40} {:>24}  {:>20}\n", "channel", "raw range", "standardised");
  for (const auto& [name, c] : summary["channels"].items()) {
    std::string s = stdz.contains(name) ? fmt::format("[{:.3g}, {:.3g}]", stdz[name]["min"].get<double>(),
                                                      stdz[name]["max"].get<double>())
                                        : std::string("—");
    text += fmt::format("  {:<40} {:>24}  {:>20}\n", name,
                        fmt::format("[{:.4g}, {:.4g}]", c["min"].get<double>(), c["max"].get<double>()), s);
  }
  text += fmt::format("  {} basis fields, smoothed over ±{} frames; statistics: {}\n", summary["bases"].size(),
                      summary["basis_window_radius"].get<int>(), summary["stats"]["source"].get<std::string>());
  if (!out.empty()) text += fmt::format("  wrote {}\n", out);
  emit(g, summary, text);
  return summary["all_finite"].get<bool>() ? 0 : 4;
}

int cmdSelect(const Globals& g, const std::string& spec, const plume::learn::SelectionSettings& settings,
              const std::string& plot) {
  ProgressPrinter progress(!g.quiet);
  plume::RunContext ctx = makeContext(g, progress);
  plume::scene::Scene scene = plume::scene::openScene(spec, ctx);
  auto t0 = std::chrono::steady_clock::now();
  plume::learn::SelectionData data = plume::learn::computeSelectionData(scene, settings, ctx);
  double featureSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  plume::learn::SelectionResult r = plume::learn::selectExemplars(data, settings, ctx);
  if (!plot.empty()) plume::learn::writeCriterionPlot(plot, r);
  Json summary = r;
  summary["scene"] = spec;
  summary["settings"] = settings;
  summary["seconds"]["features"] = featureSeconds;
  if (!plot.empty()) summary["plot"] = plot;
  auto list = [](const std::vector<int>& v) {
    std::string s;
    for (int f : v) s += fmt::format("{}{}", s.empty() ? "" : ", ", f);
    return s;
  };
  std::string text = fmt::format("exemplar frames of {}: {}\n", spec, list(r.exemplars));
  text += fmt::format("  validation frame: {}\n", r.validationFrame ? std::to_string(*r.validationFrame) : "none");
  text += fmt::format("  {} candidates (every {} frames), {} features, {} samples, λ = λ_M/{} = {:.4g}\n",
                      r.candidates.size(), settings.frameStep, r.dims, r.samples, settings.lambdaDivisor, r.lambda);
  for (std::size_t i = 0; i < r.steps.size(); ++i)
    text += fmt::format("  step {}: frame {:>5}  E = {:.6g}{}\n", i + 1, r.steps[i].frame, r.steps[i].criterion,
                        r.steps[i].accepted ? std::string() : fmt::format("  (rejected: {})", r.stopReason));
  for (const std::string& s : r.skipped) text += fmt::format("  skipped {}\n", s);
  text += fmt::format("  features {:.1f} s, GMM fits {:.1f} s, densities {:.1f} s, search {:.2f} s\n", featureSeconds,
                      r.fitSeconds, r.densitySeconds, r.searchSeconds);
  if (!plot.empty()) text += fmt::format("  wrote {}\n", plot);
  emit(g, summary, text);
  return 0;
}

int cmdNew(const Globals& g, const std::string& spec, const std::string& dir,
           const plume::project::NewProjectOptions& options) {
  ProgressPrinter progress(!g.quiet);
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
  ProgressPrinter progress(!g.quiet);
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
  for (const std::string& w : r.warnings) text += "  warning: " + w + "\n";
  text += fmt::format("  features {:.1f} s, training {:.2f} s\n", r.featureSeconds, r.timings.total);
  emit(g, summary, text);
  return 0;
}

int cmdTransfer(const Globals& g, const std::string& dir, const std::string& frames, const std::string& out,
                const std::string& style) {
  ProgressPrinter progress(!g.quiet);
  plume::RunContext ctx = makeContext(g, progress);
  const plume::project::Project p = plume::project::loadProject(dir);
  const plume::scene::Scene scene = plume::scene::openScene(plume::project::resolvedScene(dir, p), ctx);
  const std::vector<int> list = frames.empty() ? plume::FrameRange{scene.frameStart, scene.frameEnd, 1}.frames()
                                               : plume::parseFrameRange(frames).frames();
  Json summary = plume::project::transferProject(dir, list, out, style, ctx);
  std::string text = fmt::format("transferred {} to {} frame(s) in {}, {:.3f} s/frame, {}\n", dir, list.size(), out,
                                 summary["transfer_seconds_per_frame"].get<double>(),
                                 summary["all_finite"].get<bool>() ? "all finite" : "NON-FINITE VALUES");
  emit(g, summary, text);
  return summary["all_finite"].get<bool>() ? 0 : 4;
}

int cmdExemplarFromRender(const Globals& g, const std::string& dir, const plume::learn::RenderExemplarSettings& s) {
  ProgressPrinter progress(!g.quiet);
  plume::RunContext ctx = makeContext(g, progress);
  const auto made = plume::project::exemplarsFromRender(dir, s, ctx);
  Json summary = {{"project", dir}, {"exemplars", Json::array()}};
  std::string text =
      fmt::format("exemplars of {} made from their frames' features ({} along {})\n", dir, s.colorFeature, s.basis);
  for (const auto& [frame, strokes] : made) {
    summary["exemplars"].push_back({{"frame", frame}, {"strokes", strokes}});
    text += fmt::format("  frame {}: colour layer, mask and {} strokes\n", frame, strokes);
  }
  emit(g, summary, text);
  return 0;
}

int cmdBuiltins(const Globals& g) {
  Json list = Json::array();
  std::string text;
  for (const auto& b : plume::scene::builtin::builtinScenes()) {
    Json opts = Json::array();
    text += fmt::format("builtin:{:<14} {}\n", b.name, b.description);
    for (const auto& o : b.options) {
      opts.push_back({{"key", o.key}, {"default", o.defaultValue}, {"help", o.help}});
      text += fmt::format("    {:<18} {:<12} {}\n", o.key, o.defaultValue, o.help);
    }
    list.push_back({{"name", b.name}, {"description", b.description}, {"options", opts}});
  }
  emit(g, list, text);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"plume-cli — painterly stroke transfer for participating media (headless pipeline)"};
  app.require_subcommand(1);
  Globals g;
  app.add_option("--threads", g.threads, "worker threads (0 = all)")->check(CLI::NonNegativeNumber);
  app.add_option("--seed", g.seed, "random seed");
  app.add_flag("--json", g.json, "print one JSON summary on stdout");
  app.add_flag("-q,--quiet", g.quiet, "no progress on stderr");

  std::string scene, dir, frames, out = "plume-out", input, output;
  std::vector<std::string> infoFrames;
  bool half = false;

  auto* info = app.add_subcommand("info", "frames, grids (bbox, voxel size, range), cameras, lights, surfaces");
  info->add_option("SCENE", scene, "builtin:NAME, a scene file or a folder with scene.json")->required();
  info->add_option("--frame,--frames", infoFrames, "frames to inspect (N or A:B[:S]; default: the middle frame)");

  auto* exp = app.add_subcommand("export-vdb", "write a scene as a VDB sequence plus a Plume scene file");
  exp->add_option("SCENE", scene)->required();
  exp->add_option("DIR", dir)->required();
  exp->add_option("--frames", frames, "A:B (default: all)");
  exp->add_flag("--half", half, "half-precision grids");

  auto* imp =
      app.add_subcommand("import", "convert a Blender data export (../shared/data scene.json) into a Plume scene file");
  imp->add_option("INPUT", input, "scene.json or its folder")->required();
  imp->add_option("OUTPUT", output, "Plume scene file to write")->required();

  auto* run = app.add_subcommand("run", "run every available pipeline stage on a scene");
  run->add_option("SCENE", scene)->required();
  run->add_option("--out", out, "output folder (default plume-out)");
  run->add_option("--frames", frames, "A:B[:S] (default: all)");

  FeatureCli fc;
  auto* feat = app.add_subcommand("features", "feature channels per frame (paper §4–5) as EXR, with previews");
  feat->add_option("SCENE", scene)->required();
  feat->add_option("--frames", frames, "A:B[:S] (default: all)");
  feat->add_option("--quality", fc.quality, "draft | standard | reference")
      ->check(CLI::IsMember({"draft", "standard", "reference"}));
  feat->add_option("--out", out, "feature folder (features_NNNN.exr + .json, shot_stats.json)");
  feat->add_option("--width", fc.width, "output width in pixels (default: the preset's)");
  feat->add_flag("--preview", fc.preview, "also write colour-mapped PNGs of every channel and LIC views of the bases");
  feat->add_flag("--list", fc.list, "list the channels this scene yields and why, compute nothing");
  feat->add_flag("--no-bases", fc.noBases, "raw channels only: no basis fields, no temporal neighbours");
  feat->add_option("--basis-window", fc.basisWindow,
                   "half-width w of the temporal smoothing window in frames (default: derived, 11 at 24 fps)")
      ->check(CLI::Range(-1, 1000));
  feat->add_option("--stats-step", fc.statsStep, "shot statistics over every N-th frame of the scene (default 6)")
      ->check(CLI::PositiveNumber);
  feat->add_option("--set", fc.set,
                   "KEY=VALUE overrides of any feature, smoothing or standardisation setting (repeat)");
  feat->add_option("--stats", fc.statsFile, "use this shot_stats.json (farm slices) instead of computing statistics")
      ->check(CLI::ExistingFile);

  auto* builtins = app.add_subcommand("builtins", "list the builtin scenes and their options");

  plume::learn::SelectionSettings selection;
  std::string plot;
  bool allPixels = false;
  auto* sel =
      app.add_subcommand("select", "choose exemplar frames automatically (paper §6: per-frame GMMs, criterion E)");
  sel->add_option("SCENE", scene)->required();
  sel->add_option("--plot", plot, "write a PNG plot of E against the number of exemplars");
  sel->add_option("--frame-step", selection.frameStep, "k: every k-th frame is a candidate (default 6)");
  sel->add_option("--components", selection.components, "N_GMM per frame (default 15)");
  sel->add_option("--lambda-divisor", selection.lambdaDivisor, "λ = λ_M / this (default 35)");
  sel->add_option("--max-exemplars", selection.maxExemplars, "most exemplars returned (default 4)");
  sel->add_option("--resolution", selection.resolution, "feature width in pixels (default 128)");
  sel->add_option("--quality", selection.featureQuality, "feature preset: draft | standard | reference")
      ->check(CLI::IsMember({"draft", "standard", "reference"}));
  sel->add_option("--features", selection.features, "features that enter, in order (default: the paper's 15/16)")
      ->delimiter(',');
  sel->add_flag("--all-pixels", allPixels, "use background pixels too (released code), not only the mask");
  sel->add_flag("--allow-repeats", selection.allowRepeats, "a chosen frame may be chosen again (released code)");

  plume::project::NewProjectOptions newOptions;
  bool noSelect = false;
  std::string projectDir;
  auto* np = app.add_subcommand("new", "create a project folder: exemplar frames chosen automatically, ready to paint");
  np->add_option("SCENE", scene)->required();
  np->add_option("PROJECT", projectDir, "project folder to create (must not hold a project)")->required();
  np->add_option("--quality", newOptions.featureQuality, "feature preset: draft | standard | reference")
      ->check(CLI::IsMember({"draft", "standard", "reference"}));
  np->add_option("--width", newOptions.width, "exemplar width in pixels (default 512)");
  np->add_option("--max-exemplars", newOptions.selection.maxExemplars, "most exemplars (default 4)");
  np->add_flag("--no-select", noSelect, "do not select exemplar frames");

  auto* tr =
      app.add_subcommand("train", "fit the style of a project's painted exemplars (paper §7) → PROJECT/style.json");
  tr->add_option("PROJECT", projectDir)->required();
  std::string styleFile;
  auto* tf = app.add_subcommand("transfer", "apply a project's style to frames: colour, width, length, orientation");
  tf->add_option("PROJECT", projectDir)->required();
  tf->add_option("--frames", frames, "A:B[:S] (default: all)");
  tf->add_option("--out", out, "folder for attributes_NNNN.exr and previews (default plume-out)");
  tf->add_option("--style", styleFile, "a style file instead of PROJECT/style.json");

  plume::learn::RenderExemplarSettings fromRender;
  auto* efr = app.add_subcommand(
      "exemplar-from-render", "make a project's exemplars from their frames' own features (palette + basis strokes)");
  efr->add_option("PROJECT", projectDir)->required();
  efr->add_option("--color-feature", fromRender.colorFeature, "standardised feature through the palette");
  efr->add_option("--basis", fromRender.basis, "basis field the strokes follow (default silhouette_guided_para)");
  efr->add_option("--spacing", fromRender.spacing, "anchor spacing, fraction of the longer side (default 0.05)");
  efr->add_option("--length", fromRender.length, "stroke length, fraction of the longer side (default 0.08)");
  efr->add_option("--width", fromRender.width, "base stroke width, fraction of the longer side (default 0.02)");
  efr->add_option("--stroke-seed", fromRender.seed, "anchor jitter seed");

  for (CLI::App* sub : {info, exp, imp, run, feat, builtins, sel, np, tr, tf, efr}) {
    sub->add_option("--threads", g.threads, "worker threads (0 = all)")->check(CLI::NonNegativeNumber);
    sub->add_option("--seed", g.seed, "random seed");
    sub->add_flag("--json", g.json, "print one JSON summary on stdout");
    sub->add_flag("-q,--quiet", g.quiet, "no progress on stderr");
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  try {
    if (g.json) plume::log::setMinLevel(plume::log::Level::Warning);
    if (*info) return cmdInfo(g, scene, infoFrames);
    if (*exp) return cmdExport(g, scene, dir, frames, half);
    if (*imp) return cmdImport(g, input, output);
    if (*run) return cmdRun(g, scene, out, frames);
    if (*feat) return cmdFeatures(g, scene, frames, *feat->get_option("--out") ? out : std::string(), fc);
    if (*builtins) return cmdBuiltins(g);
    if (*tr) return cmdTrain(g, projectDir);
    if (*efr) return cmdExemplarFromRender(g, projectDir, fromRender);
    if (*tf) return cmdTransfer(g, projectDir, frames, out, styleFile);
    if (*np) {
      newOptions.select = !noSelect;
      return cmdNew(g, scene, projectDir, newOptions);
    }
    if (*sel) {
      selection.maskedPixelsOnly = !allPixels;
      return cmdSelect(g, scene, selection, plot);
    }
  } catch (const plume::Error& e) {
    std::fprintf(stderr, "\nplume-cli: error: %s\n", e.what());
    return e.exitCode();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\nplume-cli: internal error: %s\n", e.what());
    return 4;
  }
  return 2;
}
