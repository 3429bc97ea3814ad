// plume-cli feature commands: features, select.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/common.h"
#include "features/feature_catalog.h"
#include "features/feature_run.h"
#include "features/settings_table.h"
#include "learn/criterion_plot.h"
#include "learn/exemplar_selection.h"
#include "learn/selection_features.h"
#include "scene/scene.h"
#include "util/frame_range.h"

namespace plume::cli {
namespace {

using json::Json;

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
  std::vector<std::string> channels;  ///< --channels: what to compute (empty: everything)
};

/// The run's settings from the options (preset, width, --set).
plume::features::FeatureSettings featureSettingsOf(const FeatureCli& fc, plume::features::BasisSmoothingSettings& smoothing,
                                                   plume::features::StandardizationSettings& standardization) {
  plume::features::FeatureSettings s = plume::features::presetSettings(fc.quality);
  if (fc.width > 0) s.width = fc.width;
  smoothing.windowRadius = fc.basisWindow;
  for (const std::string& a : fc.set) plume::features::applySetting(s, smoothing, standardization, a);
  return s;
}

/// `features --list`: every channel the engine knows, whether this scene yields it, and what the
/// request (--channels, else everything) computes of it and why.
int listFeatures(const Globals& g, const std::string& spec, const plume::scene::Scene& scene, const FeatureCli& fc,
                 const plume::features::FeatureRequest& request) {
  plume::features::BasisSmoothingSettings smoothing;
  plume::features::StandardizationSettings standardization;
  const auto catalog = plume::features::featureCatalog(scene);
  const auto plan = plume::features::planFeatures(request, featureSettingsOf(fc, smoothing, standardization), catalog);
  Json entries = Json::array();
  std::string text = fmt::format("feature channels of {} ({} preset, {})\n", spec, fc.quality,
                                 fc.channels.empty() ? "every channel" : "the channels asked for");
  for (const auto& c : catalog) {
    const auto& p = *std::find_if(plan.channels.begin(), plan.channels.end(), [&](const auto& e) { return e.name == c.name; });
    entries.push_back({{"channel", c.name},
                       {"paper", c.paper},
                       {"meaning", c.meaning},
                       {"yielded", c.yielded},
                       {"reason", c.reason},
                       {"computed", p.computed},
                       {"why", p.reason}});
    text += fmt::format("  {:<8} {:<32} {:<14} {} — {}\n", p.computed ? "computed" : "skipped", c.name, c.paper,
                        c.meaning, p.reason);
  }
  emit(g, {{"scene", spec}, {"channels", entries}, {"request", request.toJson()}}, text);
  return 0;
}

int cmdFeatures(const Globals& g, const std::string& spec, const std::string& frames, const std::string& out,
                const FeatureCli& fc) {
  const std::string& quality = fc.quality;
  ProgressPrinter progress(g);
  plume::RunContext ctx = makeContext(g, progress);
  plume::scene::Scene scene = plume::scene::openScene(spec, ctx);
  const plume::features::FeatureRequest request = fc.channels.empty()
                                                      ? plume::features::FeatureRequest::all()
                                                      : plume::features::FeatureRequest::named(fc.channels);
  if (fc.list) return listFeatures(g, spec, scene, fc, request);
  plume::features::FeatureRunOptions o;
  o.preset = quality;
  o.settings = featureSettingsOf(fc, o.smoothing, o.standardization);
  o.request = request;
  o.bases = !fc.noBases;
  o.statsStep = fc.statsStep;
  o.statsFile = fc.statsFile;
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
  if (!fc.channels.empty()) {
    std::string skipped;
    for (const auto& [name, why] : summary["plan"]["skipped"].items())
      skipped += fmt::format("{}{}", skipped.empty() ? "" : ", ", name);
    text += fmt::format("  computed {} of the engine's layers; skipped: {}\n", summary["plan"]["computed"].size(),
                        skipped.empty() ? "none" : skipped);
  }
  std::string stages;
  for (const auto& [stage, seconds] : summary["stage_seconds"].items())
    if (stage != "frames_total" && seconds.get<double>() >= 0.005)
      stages += fmt::format("{}{} {:.2f}", stages.empty() ? "" : ", ", stage, seconds.get<double>());
  text += fmt::format("  seconds by stage over the computed frames: {}\n", stages.empty() ? "—" : stages);
  if (!out.empty()) text += fmt::format("  wrote {}\n", out);
  emit(g, summary, text);
  return summary["all_finite"].get<bool>() ? 0 : 4;
}

int cmdSelect(const Globals& g, const std::string& spec, const plume::learn::SelectionSettings& settings,
              const std::string& plot) {
  ProgressPrinter progress(g);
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

}  // namespace

void registerFeatureCommands(CLI::App& app, Globals& g, Action& selected) {
  struct Opts {
    std::string scene, frames, out, plot;
    FeatureCli fc;
    learn::SelectionSettings selection;
    bool allPixels = false;
  };
  auto o = std::make_shared<Opts>();
  FeatureCli& fc = o->fc;

  auto* feat = app.add_subcommand("features", "feature channels per frame (paper §4–5) as EXR, with previews");
  feat->add_option("SCENE", o->scene)->required();
  feat->add_option("--frames", o->frames, "A:B[:S] (default: all)");
  feat->add_option("--quality", fc.quality, "draft | standard | reference")
      ->check(CLI::IsMember({"draft", "standard", "reference"}));
  feat->add_option("--out", o->out, "feature folder (features_NNNN.exr + .json, shot_stats.json)");
  feat->add_option("--width", fc.width, "output width in pixels (default: the preset's)");
  feat->add_flag("--preview", fc.preview, "also write colour-mapped PNGs of every channel and LIC views of the bases");
  feat->add_flag("--list", fc.list, "list the channels this scene yields, what would be computed and why; compute nothing");
  feat->add_option("--channels", fc.channels,
                   "compute only these channels and bases (comma-separated, e.g. silhouette_distance,"
                   "silhouette_guided_perp) and what they depend on (default: every one)")
      ->delimiter(',');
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
  addCommand(feat, g, selected, [&g, o] { return cmdFeatures(g, o->scene, o->frames, o->out, o->fc); });

  learn::SelectionSettings& selection = o->selection;
  auto* sel =
      app.add_subcommand("select", "choose exemplar frames automatically (paper §6: per-frame GMMs, criterion E)");
  sel->add_option("SCENE", o->scene)->required();
  sel->add_option("--plot", o->plot, "write a PNG plot of E against the number of exemplars");
  sel->add_option("--frame-step", selection.frameStep, "k: every k-th frame is a candidate (default 6)");
  sel->add_option("--components", selection.components, "N_GMM per frame (default 15)");
  sel->add_option("--lambda-divisor", selection.lambdaDivisor, "λ = λ_M / this (default 35)");
  sel->add_option("--max-exemplars", selection.maxExemplars, "most exemplars returned (default 4)");
  sel->add_option("--resolution", selection.resolution, "feature width in pixels (default 128)");
  sel->add_option("--quality", selection.featureQuality, "feature preset: draft | standard | reference")
      ->check(CLI::IsMember({"draft", "standard", "reference"}));
  sel->add_option("--features", selection.features, "features that enter, in order (default: the paper's 15/16)")
      ->delimiter(',');
  sel->add_flag("--all-pixels", o->allPixels, "use background pixels too (released code), not only the mask");
  sel->add_flag("--allow-repeats", selection.allowRepeats, "a chosen frame may be chosen again (released code)");
  addCommand(sel, g, selected, [&g, o] {
    o->selection.maskedPixelsOnly = !o->allPixels;
    return cmdSelect(g, o->scene, o->selection, o->plot);
  });
}

}  // namespace plume::cli
