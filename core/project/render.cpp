#include "project/render.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <set>

#include "features/feature_io.h"
#include "features/image_ops.h"
#include "paint/brush_textures.h"
#include "paint/painter.h"
#include "project/frame_render.h"
#include "project/paint_fidelity.h"
#include "project/project.h"
#include "project/train.h"
#include "scene/scene.h"
#include "strokes/generator.h"
#include "strokes/stroke_io.h"
#include "util/error.h"
#include "util/fs.h"
#include "util/log.h"

namespace plume::project {
namespace {

using json::Json;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string valueText(const Json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

/// Sets `key` of one group's settings from its table, or throws naming the known keys.
template <class S>
void setInGroup(S& s, const std::vector<SettingsField<S>>& fields, const char* what, const std::string& group,
                const std::string& key, const std::string& text) {
  if (!setFromText(s, fields, key, text))
    throw InputError(fmt::format("unknown {} setting '{}' (known: {})", what, key, settingsKeys(fields)),
                     {.key = group + "." + key});
}

/// Sets `group.key` from text; false when the group is unknown.
bool applyGrouped(RenderSettings& s, const std::string& group, const std::string& key, const std::string& text) {
  if (group == "strokes")
    setInGroup(s.strokes, strokes::strokeSettingsFields(), "stroke", group, key, text);
  else if (group == "paint")
    paint::applyPaintSetting(s.paint, key, text);
  else if (group == "color_optimization")
    setInGroup(s.colorOptimization, paint::colorOptimizationSettingsTable(), "colour optimisation", group, key, text);
  else if (group == "relocation")
    setInGroup(s.relocation, learn::relocationSettingsFields(), "relocation (fluctuation)", group, key, text);
  else if (group == "smoothing")
    setInGroup(s.smoothing, learn::orientationSmoothingSettingsFields(), "orientation smoothing", group, key, text);
  else
    return false;
  return true;
}

constexpr const char* kGroups = "strokes, paint, color_optimization, relocation, smoothing";

/// A named channel of an attribute EXR, or empty when absent.
std::vector<float> channelOf(const Image& image, const std::string& name) {
  for (int c = 0; c < image.channels; ++c) {
    if (c >= int(image.channelNames.size()) || image.channelNames[std::size_t(c)] != name) continue;
    std::vector<float> out(std::size_t(image.width) * image.height);
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = image.pixels[i * image.channels + c];
    return out;
  }
  return {};
}

std::filesystem::path attributesPath(const std::filesystem::path& out, int frame) {
  return out / "attributes" / fmt::format("attributes_{:04d}.exr", frame);
}
std::filesystem::path statePath(const std::filesystem::path& out, int frame) {
  return out / "strokes" / fmt::format("state_{:04d}.bin", frame);
}

/// A frame's transferred attributes as render wrote them (`attributes/attributes_NNNN.exr`) and
/// its raw features, as the stroke stage's inputs.
FrameInputs readFrameInputs(const std::filesystem::path& projectDir, const std::filesystem::path& out, int frame) {
  const std::filesystem::path file = attributesPath(out, frame);
  const Image attributes = readImage(file);
  const ErrorContext where{.file = file.string(), .frame = frame};
  learn::TransferredFields t;
  t.width = attributes.width;
  t.height = attributes.height;
  const std::size_t n = std::size_t(t.width) * t.height;
  auto need = [&](const char* name) {
    std::vector<float> ch = channelOf(attributes, name);
    if (ch.empty()) throw InputError(fmt::format("attribute file lacks channel {}", name), where);
    return ch;
  };
  const char* rgba[4] = {"color.R", "color.G", "color.B", "color.A"};
  t.color.resize(n * 4);
  for (int c = 0; c < 4; ++c) {
    const std::vector<float> ch = need(rgba[c]);
    for (std::size_t i = 0; i < n; ++i) t.color[i * 4 + std::size_t(c)] = ch[i];
  }
  t.strokeWidth = need("width");
  t.strokeLength = need("length");
  t.orientationX = need("orientation.x");
  t.orientationY = need("orientation.y");
  if (std::vector<float> labels = channelOf(attributes, "label"); !labels.empty()) {
    t.labels.resize(n);
    for (std::size_t i = 0; i < n; ++i) t.labels[i] = int(std::lround(labels[i]));
  }
  // What frameInputs reads of the features: the stroke stage's mask and velocity, the lightness.
  static const std::set<std::string> kLayers = {"mask", "apparent_relative_velocity_u", "apparent_relative_velocity_v",
                                                "intensity_l"};
  const features::FrameFeatures raw = features::readFeatureFrame(projectDir / "features", frame, nullptr, &kLayers);
  if (raw.width != t.width || raw.height != t.height)
    throw InputError(fmt::format("features are {}×{}, the transferred attributes {}×{}", raw.width, raw.height, t.width,
                                 t.height),
                     {.file = features::featureImagePath(projectDir / "features", frame).string(), .frame = frame});
  return frameInputs(std::move(t), raw, where);
}

/// L*/100 of a painted frame flattened over white, at the field resolution.
std::vector<float> paintedLightness(const Image& premultiplied, int width, int height) {
  const std::size_t n = std::size_t(premultiplied.width) * premultiplied.height;
  std::vector<float> l(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float* p = premultiplied.pixels.data() + i * 4;
    const float a = p[3];
    const float y = 0.2126f * (p[0] + 1 - a) + 0.7152f * (p[1] + 1 - a) + 0.0722f * (p[2] + 1 - a);
    l[i] = cieLightness(y);
  }
  return features::resizeBilinear(l, premultiplied.width, premultiplied.height, width, height);
}

double meanAbsDifference(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.empty() || a.size() != b.size()) return 0.0;
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += std::abs(double(a[i]) - b[i]);
  return s / double(a.size());
}

}  // namespace

void applyRenderSetting(RenderSettings& settings, const std::string& assignment) {
  const std::size_t eq = assignment.find('='), dot = assignment.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq)
    throw InputError(fmt::format("render setting '{}' is not GROUP.KEY=VALUE (groups: {})", assignment, kGroups),
                     {.key = assignment});
  const std::string group = assignment.substr(0, dot), key = assignment.substr(dot + 1, eq - dot - 1);
  bool known = false;
  try {
    known = applyGrouped(settings, group, key, assignment.substr(eq + 1));
  } catch (const InputError& e) {
    throw InputError(e.message(), {.key = group + "." + key});
  }
  if (!known)
    throw InputError(fmt::format("unknown settings group '{}' (groups: {})", group, kGroups),
                     {.key = assignment.substr(0, eq)});
}

/// Defaults that depend on the painting style: pencil, charcoal and transparent strokes go on
/// white paper without the undercoat (as drawn or washed on paper; the colour optimisation of
/// transparent strokes models exactly that composite); oil keeps the undercoat (spec §14).
/// Transparent strokes also carry corner colours (strokes.color_gradient): washes mix with what
/// is below them, so their colour must follow the field across each stroke for the mixture to
/// match it (docs/painting.md, "Colour optimisation").
void applyStyleDefaults(RenderSettings& s) {
  if (s.paint.style == paint::PaintStyle::Oil) return;
  s.paint.backgroundR = s.paint.backgroundG = s.paint.backgroundB = s.paint.backgroundA = 1.0;
  s.paint.undercoatOpacity = 0.0;
  if (s.paint.style == paint::PaintStyle::Transparent) s.strokes.colorGradient = true;
}

RenderSettings renderSettingsFor(const std::filesystem::path& projectDir, const std::vector<std::string>& overrides) {
  const Project p = loadProject(projectDir);
  const scene::Scene scene = scene::openScene(resolvedScene(projectDir, p), {});
  return renderSettingsFor(p, scene.fps, overrides, manifestPath(projectDir).string());
}

RenderSettings renderSettingsFor(const Project& p, double fps, const std::vector<std::string>& overrides,
                                 const std::string& manifest) {
  auto build = [&](const paint::PaintStyle* style) {
    RenderSettings s;
    s.strokes.fps = fps;
    s.video.fps = fps;
    s.paint.optimizeColors = true;  // the transparent style matches the transferred colours unless told not to
    if (style) {
      s.paint.style = *style;
      applyStyleDefaults(s);
    }
    if (p.style.is_object()) {
      for (auto group = p.style.begin(); group != p.style.end(); ++group) {
        if (!group.value().is_object())
          throw InputError(fmt::format("style group '{}' must be an object of settings", group.key()),
                           {.file = manifest, .key = "/style/" + group.key()});
        for (auto it = group.value().begin(); it != group.value().end(); ++it) {
          bool known = true;
          try {
            known = applyGrouped(s, group.key(), it.key(), valueText(it.value()));
          } catch (const InputError& e) {
            throw InputError(e.message(), {.file = manifest, .key = "/style/" + group.key() + "/" + it.key()});
          }
          if (!known)
            throw InputError(fmt::format("unknown style group '{}' (groups: {})", group.key(), kGroups),
                             {.file = manifest, .key = "/style/" + group.key()});
        }
      }
    }
    for (const std::string& o : overrides) applyRenderSetting(s, o);
    return s;
  };
  // Once to learn the style, then again with its defaults under the explicit settings.
  const paint::PaintStyle style = build(nullptr).paint.style;
  RenderSettings s = build(&style);
  s.strokes.validate();
  s.paint.validate();
  s.colorOptimization.validate();
  auto named = [&](const char* group, auto&& validate) {
    try {
      validate();
    } catch (const InputError& e) {
      const std::string& key = e.context().key;
      const bool fromManifest = p.style.is_object() && p.style.contains(group) && p.style[group].is_object() &&
                                p.style[group].contains(key);
      if (fromManifest) throw InputError(e.message(), {.file = manifest, .key = "/style/" + std::string(group) + "/" + key});
      throw InputError(e.message(), {.key = std::string(group) + "." + key});
    }
  };
  named("relocation", [&] { s.relocation.validate(); });
  named("smoothing", [&] { s.smoothing.validate(); });
  return s;
}

json::Json renderProject(const std::filesystem::path& projectDir, const std::vector<int>& frames,
                         const std::filesystem::path& out, const std::filesystem::path& style,
                         const RenderSettings& settings, gpu::Context& gl, const RunContext& ctx) {
  if (frames.empty()) throw InputError("no frames to render", {.file = projectDir.string()});
  const int step = frames.size() > 1 ? frames[1] - frames[0] : 1;
  for (std::size_t i = 1; i < frames.size(); ++i)
    if (frames[i] - frames[i - 1] != step || step <= 0)
      throw InputError("render needs ascending frames with one step (A:B:S)", {.file = projectDir.string()});
  settings.strokes.validate();
  settings.paint.validate();
  const Project project = loadProject(projectDir);
  const scene::Scene scene = scene::openScene(resolvedScene(projectDir, project), ctx);
  if (frames.front() < scene.frameStart || frames.back() > scene.frameEnd)
    throw InputError(fmt::format("frames {}–{} are outside the scene's range {}–{}", frames.front(), frames.back(),
                                 scene.frameStart, scene.frameEnd),
                     {.file = projectDir.string()});
  for (const char* sub : {"attributes", "frames", "strokes"}) fs::createFolder(out / sub);

  // Where the stroke stage starts: the latest saved state on this step grid at or before the
  // first frame, else the scene's first frame of the grid (replayed without painting).
  std::vector<int> replay;
  std::optional<strokes::StrokeState> state;
  for (int f = frames.front(); f >= scene.frameStart; f -= step) {
    if (std::filesystem::exists(statePath(out, f))) {
      state = strokes::loadStrokeState(statePath(out, f));
      break;
    }
    if (!settings.replay) break;
    if (f != frames.front()) replay.insert(replay.begin(), f);
  }
  if (!state) state = strokes::StrokeState{};
  if (!replay.empty())
    log::info("render: replaying the stroke stage over {} earlier frame(s) ({}–{}) to start at frame {}", replay.size(),
              replay.front(), replay.back(), frames.front());

  std::vector<int> all = replay;
  all.insert(all.end(), frames.begin(), frames.end());
  auto t0 = Clock::now();
  RunContext transferCtx = ctx;
  transferCtx.progress = [&ctx](double f, std::string_view) { ctx.report(f, "transfer"); };
  Json transfer = transferProject(projectDir, all, out / "attributes", style, transferCtx, settings.relocation,
                                  settings.smoothing);
  const double transferSeconds = secondsSince(t0);

  // The canvas takes the attribute fields' aspect: canvas_width pixels across.
  std::optional<FrameInputs> first = readFrameInputs(projectDir, out, all.front());
  const strokes::Canvas canvas = renderCanvas(settings.paint, first->fields.width, first->fields.height);
  paint::PaintSettings paintSettings = settings.paint;
  paintSettings.canvasHeight = canvas.height;
  gl.makeCurrent();
  paint::Painter painter(paintSettings);
  const strokes::StrokeBrushes brushes = strokeBrushes(settings.paint, settings.strokes);

  // Per-frame work reports one progress line for the whole loop, not one per frame and stage.
  RunContext quiet = ctx;
  quiet.progress = {};
  Json perFrame = Json::array();
  std::vector<std::filesystem::path> pngs;
  std::vector<float> previousPainted, previousIntensity, previousColor;
  double flickerSum = 0.0, intensityChangeSum = 0.0, colorChangeSum = 0.0;
  int flickerPairs = 0;
  double strokeSeconds = 0.0, paintSeconds = 0.0, optimizeSeconds = 0.0;
  Json optimization = Json::array();
  for (std::size_t i = 0; i < all.size(); ++i) {
    ctx.cancel.check();
    const int frame = all[i];
    const bool paintIt = i >= replay.size();
    ctx.report(double(i) / double(all.size()), paintIt ? "strokes and painting" : "stroke replay");
    // The first frame was read for the canvas size above; read every other frame once here.
    FrameInputs in = i == 0 ? std::move(*first) : readFrameInputs(projectDir, out, frame);
    if (i == 0) first.reset();
    auto ts = Clock::now();
    if (!state->anchors.empty() && state->frame != frame)
      throw InputError(fmt::format("anchor state is for frame {}, not {}", state->frame, frame),
                       {.file = statePath(out, frame).string(), .frame = frame});
    strokes::FrameStrokes made =
        strokes::generateStrokes(*state, frame, in.fields, brushes, canvas, settings.strokes, quiet);
    strokes::saveFrameStrokes(out / "strokes" / fmt::format("strokes_{:04d}.bin", frame), made);
    const int next = frame + step;
    strokes::advectAnchors(*state, in.fields, next, settings.strokes, quiet);
    strokes::saveStrokeState(statePath(out, next), *state);
    strokeSeconds += secondsSince(ts);
    if (!paintIt) continue;

    Json fj = {{"frame", frame},
               {"strokes", made.stats.strokes},
               {"inserted", made.stats.inserted},
               {"deleted_hidden", made.stats.deletedHidden},
               {"deleted_degenerate", made.stats.deletedDegenerate},
               {"void_ratio", made.stats.voidRatio},
               {"stroke_seconds", made.stats.secondsTotal}};
    const PaintedFrame pf = paintFrame(made.strokes, in, settings, brushes, canvas, painter, quiet);
    const Image& painted = pf.painted;
    optimizeSeconds += pf.optimizeSeconds;
    if (pf.optimization) {
      const paint::ColorOptimizationReport& r = *pf.optimization;
      fj["color_optimization"] = {{"mean_delta_e_before", r.meanDeltaEBefore},
                                  {"mean_delta_e_after", r.meanDeltaEAfter},
                                  {"iterations", r.iterations},
                                  {"pixels", r.pixels},
                                  {"pixels_outside_mask", r.pixelsOutsideMask},
                                  {"color_nodes", r.colorNodes}};
      optimization.push_back(fj["color_optimization"]);
    }
    auto tp = Clock::now();
    const std::filesystem::path png = out / "frames" / fmt::format("frame_{:04d}.png", frame);
    writeImage(png, paint::unpremultiply(painted), /*encodeSrgb=*/true);
    if (settings.writeExr) writeImage(out / "frames" / fmt::format("frame_{:04d}.exr", frame), painted);
    paintSeconds += pf.paintSeconds + secondsSince(tp);
    fj["paint_seconds"] = pf.paintSeconds + secondsSince(tp);
    const PaintFidelity fidelity =
        measurePaintFidelity(painted, painter.strokeLayer(), in.fields, made.strokes, settings.strokes, paintSettings, quiet);
    fj["mask_pixels"] = fidelity.maskPixels;
    fj["strokes_per_1000_mask_pixels"] = fidelity.strokesPerThousandMaskPixels;
    fj["mean_delta_e"] = fidelity.meanDeltaE;
    fj["stroke_layer_void_pixels"] = fidelity.voidPixels;
    fj["stroke_layer_void_fraction"] = fidelity.voidFraction();
    fj["footprint_cover"] = fidelity.footprintCover;
    pngs.push_back(png);

    // Flicker: mean |ΔL*| of consecutive painted frames over that of the intensity feature (the
    // issue's measure), and over that of the transferred colour (what the strokes add to it).
    std::vector<float> lightness = paintedLightness(painted, in.fields.width, in.fields.height);
    if (!previousPainted.empty()) {
      const double dp = meanAbsDifference(lightness, previousPainted);
      const double di = meanAbsDifference(in.intensity, previousIntensity);
      const double dc = meanAbsDifference(in.colorLightness, previousColor);
      flickerSum += dp;
      intensityChangeSum += di;
      colorChangeSum += dc;
      ++flickerPairs;
      fj["painted_change"] = dp;
      fj["intensity_change"] = di;
      fj["color_change"] = dc;
    }
    previousPainted = std::move(lightness);
    previousIntensity = in.intensity;
    previousColor = in.colorLightness;
    perFrame.push_back(fj);
  }
  ctx.report(1.0, "strokes and painting");

  Json outputs = {{"frames", (out / "frames").string()}, {"strokes", (out / "strokes").string()},
                  {"attributes", (out / "attributes").string()}};
  if (settings.gif) {
    writeGif(out / "animation.gif", pngs, settings.video, ctx);
    outputs["gif"] = (out / "animation.gif").string();
  }
  if (!settings.videoFile.empty()) {
    if (settings.videoFile.extension() == ".gif")
      writeGif(settings.videoFile, pngs, settings.video, ctx);
    else
      writeMp4(settings.videoFile, pngs, settings.video, ctx);
    outputs["video"] = settings.videoFile.string();
  }

  double voidSum = 0.0, voidMax = 0.0, insertedSum = 0.0, deletedSum = 0.0, strokesSum = 0.0;
  double deltaESum = 0.0, densitySum = 0.0, layerVoidMax = 0.0;
  std::int64_t layerVoid = 0, maskPixels = 0;
  for (const Json& f : perFrame) {
    deltaESum += f["mean_delta_e"].get<double>();
    densitySum += f["strokes_per_1000_mask_pixels"].get<double>();
    layerVoidMax = std::max(layerVoidMax, f["stroke_layer_void_fraction"].get<double>());
    layerVoid += f["stroke_layer_void_pixels"].get<std::int64_t>();
    maskPixels += f["mask_pixels"].get<std::int64_t>();
    voidSum += f["void_ratio"].get<double>();
    voidMax = std::max(voidMax, f["void_ratio"].get<double>());
    strokesSum += f["strokes"].get<double>();
    insertedSum += f["inserted"].get<double>();
    deletedSum += f["deleted_hidden"].get<double>() + f["deleted_degenerate"].get<double>();
  }
  const double n = double(perFrame.size());
  Json summary = {
      {"project", projectDir.string()},
      {"frames", frames},
      {"replayed_frames", replay},
      {"canvas", {canvas.width, canvas.height}},
      {"style", paint::paintStyleName(settings.paint.style)},
      {"per_frame", perFrame},
      {"mean_strokes", strokesSum / n},
      {"mean_void_ratio", voidSum / n},
      {"max_void_ratio", voidMax},
      // The first frame inserts every stroke; coherence is about the frames after it.
      {"mean_inserted_after_first", n > 1 ? (insertedSum - perFrame[0]["inserted"].get<double>()) / (n - 1) : 0.0},
      {"mean_deleted", deletedSum / n},
      {"mean_strokes_per_1000_mask_pixels", densitySum / n},
      {"mean_delta_e", deltaESum / n},
      {"stroke_layer_void_fraction", maskPixels > 0 ? double(layerVoid) / double(maskPixels) : 0.0},
      {"max_stroke_layer_void_fraction", layerVoidMax},
      {"flicker", flickerPairs ? flickerSum / std::max(intensityChangeSum, 1e-12) : 0.0},
      {"flicker_vs_color", flickerPairs ? flickerSum / std::max(colorChangeSum, 1e-12) : 0.0},
      {"mean_painted_change", flickerPairs ? flickerSum / flickerPairs : 0.0},
      {"flicker_pairs", flickerPairs},
      {"transfer", transfer},
      {"seconds",
       {{"transfer", transferSeconds},
        {"strokes", strokeSeconds},
        {"color_optimization", optimizeSeconds},
        {"painting", paintSeconds},
        {"per_frame", (strokeSeconds + paintSeconds + optimizeSeconds) / double(all.size())}}},
      {"outputs", outputs}};
  if (!optimization.empty()) summary["color_optimization"] = optimization;
  fs::writeTextAtomically(out / "render.json", summary.dump(1));
  return summary;
}

}  // namespace plume::project
