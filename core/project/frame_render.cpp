#include "project/frame_render.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>

#include "paint/brush_textures.h"
#include "strokes/footprint.h"
#include "util/error.h"
#include "util/memory_budget.h"
#include "util/hash.h"

namespace plume::project {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// The painter must have been made for the frame's canvas.
void checkCanvas(const paint::Painter& painter, const strokes::Canvas& canvas, int frame) {
  const paint::PaintSettings& ps = painter.settings();
  if (ps.canvasWidth != canvas.width || ps.canvasHeight != canvas.height)
    throw InputError(fmt::format("the painter's canvas is {}×{}, the frame needs {}×{}", ps.canvasWidth,
                                 ps.canvasHeight, canvas.width, canvas.height),
                     {.frame = frame, .key = "paint.canvas_width"});
}

}  // namespace

float cieLightness(float y) { return y > 0.008856f ? 1.16f * std::cbrt(y) - 0.16f : 9.033f * y; }

FrameInputs frameInputs(learn::TransferredFields t, const features::FrameFeatures& raw, const ErrorContext& where) {
  if (raw.width != t.width || raw.height != t.height)
    throw InputError(fmt::format("features are {}×{}, the transferred attributes {}×{}", raw.width, raw.height, t.width,
                                 t.height),
                     where);
  FrameInputs in;
  strokes::StrokeFields& f = in.fields;
  f.width = t.width;
  f.height = t.height;
  const std::size_t n = std::size_t(f.width) * f.height;
  in.undercoat = Image(f.width, f.height, 4);
  in.undercoat.pixels = t.color;
  f.color = std::move(t.color);
  in.colorLightness.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float* c = in.undercoat.pixels.data() + i * 4;
    const float a = c[3];
    const float y = 0.2126f * (a * srgbToLinear(c[0]) + 1 - a) + 0.7152f * (a * srgbToLinear(c[1]) + 1 - a) +
                    0.0722f * (a * srgbToLinear(c[2]) + 1 - a);
    in.colorLightness[i] = cieLightness(y);
  }
  f.strokeWidth = std::move(t.strokeWidth);
  f.strokeLength = std::move(t.strokeLength);
  f.orientationX = std::move(t.orientationX);
  f.orientationY = std::move(t.orientationY);
  f.labels = std::move(t.labels);
  if (raw.has("mask")) f.mask = raw.channel("mask");
  if (raw.has("apparent_relative_velocity_u") && raw.has("apparent_relative_velocity_v")) {
    f.velocityU = raw.channel("apparent_relative_velocity_u");
    f.velocityV = raw.channel("apparent_relative_velocity_v");
  }
  if (raw.has("intensity_l")) {
    // Display-referred: emission takes L* far above 100 (fire), which no painted frame can show.
    in.intensity = raw.channel("intensity_l");
    for (float& v : in.intensity) v = std::clamp(v, 0.0f, 100.0f) / 100.0f;
  }
  f.validate(where);
  return in;
}

strokes::StrokeBrushes strokeBrushes(const paint::PaintSettings& paint, const strokes::StrokeSettings& s) {
  using paint::BuiltinTexture;
  Image look;
  if (!paint.brushFile.empty()) {
    look = paint::loadTextureFile(paint.brushFile);
  } else {
    switch (paint.style) {
      case paint::PaintStyle::Pencil: look = paint::loadBuiltinTexture(BuiltinTexture::PencilBrush); break;
      case paint::PaintStyle::Charcoal: look = paint::loadBuiltinTexture(BuiltinTexture::CharcoalBrush); break;
      default: look = paint::loadBuiltinTexture(BuiltinTexture::OilColor); break;
    }
  }
  strokes::StrokeBrushes b;
  b.look = strokes::BrushAtlas::fromImage(look, s.numTextures, s.textureLengthMipmapLevel);
  b.full = strokes::ellipseFootprint({s.footprintAcross, s.footprintAlong});
  b.shrunk = strokes::ellipseFootprint({s.occupancyAcross, s.occupancyAlong});
  return b;
}

/// What a canvas pixel costs while a frame is painted (the painter's float layers, the frame read
/// back and encoded), bytes, with a margin. Measured: `run builtin:rising-smoke?res=32&frames=3`
/// peaks at 463 MB with a 1024² canvas and 666 MB with 2048², 65 bytes per added canvas pixel.
constexpr double kCanvasBytesPerPixel = 96.0;

strokes::Canvas renderCanvas(const paint::PaintSettings& paint, int fieldWidth, int fieldHeight) {
  const double h = std::max(1.0, std::round(double(paint.canvasWidth) * fieldHeight / std::max(fieldWidth, 1)));
  if (h > scene::kMaxImageSide)
    throw InputError(fmt::format("the canvas would be {}×{:.0f} pixels (features {}×{}), over {} pixels a side",
                                 paint.canvasWidth, h, fieldWidth, fieldHeight, scene::kMaxImageSide),
                     {.key = "paint.canvas_width"});
  memory::require(std::uint64_t(kCanvasBytesPerPixel * paint.canvasWidth * h),
                  fmt::format("painting on a {}×{:.0f} canvas", paint.canvasWidth, h), {.key = "paint.canvas_width"});
  return {paint.canvasWidth, int(h)};
}

PaintedFrame paintFrame(std::vector<strokes::Stroke>& strokes, const FrameInputs& in, const RenderSettings& settings,
                        const strokes::StrokeBrushes& brushes, const strokes::Canvas& canvas, paint::Painter& painter,
                        const RunContext& ctx) {
  PaintedFrame out;
  if (settings.paint.style == paint::PaintStyle::Transparent && settings.paint.optimizeColors) {
    const auto t0 = Clock::now();
    paint::ColorOptimizationSettings co = settings.colorOptimization;
    co.opacity = settings.paint.opacity;
    const glm::vec3 bg(srgbToLinear(float(settings.paint.backgroundR)), srgbToLinear(float(settings.paint.backgroundG)),
                       srgbToLinear(float(settings.paint.backgroundB)));
    Image mask;
    if (!in.fields.mask.empty()) {
      mask = Image(in.fields.width, in.fields.height, 1);
      mask.pixels = in.fields.mask;
    }
    out.optimization = paint::optimizeStrokeColors(
        strokes, brushes.layout(), canvas.width, canvas.height, in.undercoat, bg, co, ctx,
        {.underlay = settings.paint.undercoatOpacity > 0.0 ? &in.undercoat : nullptr,
         .underlayOpacity = settings.paint.undercoatOpacity,
         .mask = mask.empty() ? nullptr : &mask});
    out.optimizeSeconds = secondsSince(t0);
  }
  const auto t1 = Clock::now();
  out.painted = painter.paint(strokes, &in.undercoat, ctx);
  out.paintSeconds = secondsSince(t1);
  return out;
}

learn::TransferredFields transferWithFluctuations(const learn::Style& style, const learn::FeatureStack& stack,
                                                  int frame, const learn::RelocationSettings& relocation,
                                                  const RunContext& ctx, RelocationCache* cache) {
  const double r = learn::relocationMagnitude(frame, style.learnFrames, relocation);
  if (!cache) {
    const learn::Relocation reloc = learn::makeRelocation(stack, style.color.features, frame, r, relocation);
    return learn::transferFrame(style, stack, ctx, {.frame = frame}, &reloc);
  }
  const std::string settings = settingsToJson(relocation, learn::relocationSettingsFields()).dump();
  std::uint64_t key = hashValues({std::uint64_t(std::int64_t(frame)), std::bit_cast<std::uint64_t>(r),
                                  std::uint64_t(stack.width), std::uint64_t(stack.height)});
  key = hashBytes(settings.data(), settings.size(), key);
  for (const std::string& f : style.color.features) key = hashBytes(f.data(), f.size() + 1, key);
  for (const std::string& f : stack.featureNames) key = hashBytes(f.data(), f.size() + 1, key);
  if (cache->key != key) {
    cache->relocation = learn::makeRelocation(stack, style.color.features, frame, r, relocation);
    cache->key = key;
  }
  return learn::transferFrame(style, stack, ctx, {.frame = frame}, &cache->relocation);
}

FramePreview previewFrame(const learn::Style& style, const learn::FeatureStack& stack,
                          const features::FrameFeatures& raw, const RenderSettings& settings, paint::Painter& painter,
                          const RunContext& ctx, RelocationCache* relocations) {
  const ErrorContext where{.frame = raw.frame};
  FramePreview p;
  auto t0 = Clock::now();
  p.attributes = transferWithFluctuations(style, stack, raw.frame, settings.relocation, ctx, relocations);
  p.transferSeconds = secondsSince(t0);
  const FrameInputs in = frameInputs(p.attributes, raw, where);
  const strokes::Canvas canvas = renderCanvas(settings.paint, in.fields.width, in.fields.height);
  checkCanvas(painter, canvas, raw.frame);
  t0 = Clock::now();
  const strokes::StrokeBrushes brushes = strokeBrushes(settings.paint, settings.strokes);
  strokes::StrokeState state;  // no history: the frame fills an empty canvas
  p.strokes = strokes::generateStrokes(state, raw.frame, in.fields, brushes, canvas, settings.strokes, ctx);
  p.strokeSeconds = secondsSince(t0);
  PaintedFrame pf = paintFrame(p.strokes.strokes, in, settings, brushes, canvas, painter, ctx);
  p.painted = std::move(pf.painted);
  p.optimizeSeconds = pf.optimizeSeconds;
  p.paintSeconds = pf.paintSeconds;
  return p;
}

ShotPainter::ShotPainter(std::shared_ptr<const learn::Style> style, RenderSettings settings, int step)
    : style_(std::move(style)), settings_(std::move(settings)),
      brushes_(strokeBrushes(settings_.paint, settings_.strokes)), step_(step) {
  if (step_ < 1) throw InputError(fmt::format("frame step {} must be at least 1", step_));
}

void ShotPainter::restart() {
  state_ = strokes::StrokeState{};
  last_.reset();
}

ShotPainter::Prepared ShotPainter::prepareNext(int frame, const learn::FeatureStack& stack,
                                              const features::FrameFeatures& raw, const RunContext& ctx) {
  const ErrorContext where{.frame = frame};
  if (last_ && frame - *last_ != step_)
    throw InputError(fmt::format("frame {} does not follow frame {} on the shot's step", frame, *last_), where);
  Prepared p;
  p.frame = frame;
  auto t0 = Clock::now();
  p.preview.attributes = transferWithFluctuations(*style_, stack, frame, settings_.relocation, ctx);
  p.preview.transferSeconds = secondsSince(t0);
  p.inputs = frameInputs(p.preview.attributes, raw, where);
  p.canvas = renderCanvas(settings_.paint, p.inputs.fields.width, p.inputs.fields.height);
  if (!state_.anchors.empty() && state_.frame != frame)  // the previous frame's anchors, moved to this one
    throw InternalError(fmt::format("anchor state is for frame {}, not {}", state_.frame, frame));
  t0 = Clock::now();
  try {
    p.preview.strokes =
        strokes::generateStrokes(state_, frame, p.inputs.fields, brushes_, p.canvas, settings_.strokes, ctx);
    strokes::advectAnchors(state_, p.inputs.fields, frame + step_, settings_.strokes, ctx);
  } catch (...) {
    restart();  // the state is half way through this frame: only a fresh start is coherent
    throw;
  }
  last_ = frame;
  p.preview.strokeSeconds = secondsSince(t0);
  return p;
}

FramePreview ShotPainter::paint(Prepared prepared, paint::Painter& painter, const RunContext& ctx) const {
  checkCanvas(painter, prepared.canvas, prepared.frame);
  FramePreview p = std::move(prepared.preview);
  PaintedFrame pf =
      paintFrame(p.strokes.strokes, prepared.inputs, settings_, brushes_, prepared.canvas, painter, ctx);
  p.painted = std::move(pf.painted);
  p.optimizeSeconds = pf.optimizeSeconds;
  p.paintSeconds = pf.paintSeconds;
  return p;
}

FramePreview ShotPainter::paintNext(int frame, const learn::FeatureStack& stack, const features::FrameFeatures& raw,
                                    paint::Painter& painter, const RunContext& ctx) {
  return paint(prepareNext(frame, stack, raw, ctx), painter, ctx);
}

}  // namespace plume::project
