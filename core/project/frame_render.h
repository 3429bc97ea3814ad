#pragma once
/// The per-frame steps of a render (paper §9) as library calls: the stroke stage's inputs of a
/// frame from its transferred attributes and raw features, the style's stroke brushes, and the
/// colour optimisation + painting of a frame's strokes. `renderProject` chains them over a shot
/// with stroke history; `previewFrame` runs them on one frame alone — transfer, strokes filling
/// an empty canvas (no history), painting — for the app's quick preview and tests.
#include <memory>
#include <optional>
#include <vector>

#include "features/frame_features.h"
#include "learn/style.h"
#include "learn/training_data.h"
#include "learn/transfer.h"
#include "paint/color_optimization.h"
#include "paint/painter.h"
#include "project/render.h"
#include "strokes/generator.h"
#include "util/image.h"

namespace plume::project {

/// CIE L*/100 of a relative luminance y.
float cieLightness(float y);

/// The stroke stage's inputs of one frame: the transferred attributes plus the feature stage's
/// medium mask and apparent relative velocity, and the lightness fields of the flicker measure.
struct FrameInputs {
  strokes::StrokeFields fields;
  Image undercoat;                    ///< the transferred colour, sRGB straight RGBA
  std::vector<float> intensity;       ///< L*/100 of the frame's intensity, L* clamped to [0, 100]
  std::vector<float> colorLightness;  ///< L*/100 of the transferred colour over white
};

/// The inputs from a frame's transferred attributes (orientation as it is to be used: smoothed
/// for a render, raw for a preview) and its raw features (same size). Throws InputError (context
/// `where`) for mismatched sizes or invalid fields.
FrameInputs frameInputs(learn::TransferredFields attributes, const features::FrameFeatures& raw,
                        const ErrorContext& where);

/// The brushes of the stroke stage: the solid packing footprints of the settings
/// (strokes/footprint.h) — one packing rule for every style and brush, so the count of strokes and
/// the void ratio mean the same in each — and the style's brush (or paint.brush_file) as the look,
/// which picks each stroke's variant and length level.
strokes::StrokeBrushes strokeBrushes(const paint::PaintSettings& paint, const strokes::StrokeSettings& settings);

/// The canvas of a render: `paint.canvasWidth` across, the fields' aspect.
strokes::Canvas renderCanvas(const paint::PaintSettings& paint, int fieldWidth, int fieldHeight);

struct PaintedFrame {
  Image painted;  ///< canvas W × H × 4, linear premultiplied RGBA, row 0 at the top
  std::optional<paint::ColorOptimizationReport> optimization;  ///< transparent style with optimize_colors
  double optimizeSeconds = 0.0, paintSeconds = 0.0;
};

/// Optimises the strokes' colours (transparent style, when the settings ask: paper Fig. 10) and
/// paints them over the undercoat with `painter` (its GL context current).
PaintedFrame paintFrame(std::vector<strokes::Stroke>& strokes, const FrameInputs& in, const RenderSettings& settings,
                        const strokes::StrokeBrushes& brushes, const strokes::Canvas& canvas, paint::Painter& painter,
                        const RunContext& ctx);

struct FramePreview {
  Image painted;  ///< as PaintedFrame::painted
  strokes::FrameStrokes strokes;
  learn::TransferredFields attributes;  ///< the frame's transferred attributes (what the strokes follow)
  double transferSeconds = 0.0, strokeSeconds = 0.0, optimizeSeconds = 0.0, paintSeconds = 0.0;
};

/// The transfer of one frame with the controlled fluctuations of `relocation` (paper §8: the
/// colour queries displaced by an amount that falls with the distance to the nearest exemplar),
/// as render transfers it, its orientation unsmoothed.
/// The last relocation made, reused while its frame, magnitude, settings, displaced features and
/// size stay the same (the live loop previews one frame again and again with new styles).
struct RelocationCache {
  std::uint64_t key = 0;
  learn::Relocation relocation;
};
learn::TransferredFields transferWithFluctuations(const learn::Style& style, const learn::FeatureStack& stack,
                                                  int frame, const learn::RelocationSettings& relocation,
                                                  const RunContext& ctx, RelocationCache* cache = nullptr);

/// One frame painted alone with `style`: transfer of `stack` (with the settings' fluctuations,
/// its orientation unsmoothed), strokes filling an empty canvas, painting with `painter`, whose settings give
/// the canvas (its width; the height follows the frame's aspect and must match
/// renderCanvas). `raw` are the frame's raw features (mask, velocity). Throws InputError for
/// inputs that do not fit, Cancelled when cancelled.
FramePreview previewFrame(const learn::Style& style, const learn::FeatureStack& stack,
                          const features::FrameFeatures& raw, const RenderSettings& settings, paint::Painter& painter,
                          const RunContext& ctx, RelocationCache* relocations = nullptr);

/// A shot painted frame after frame in memory, with the stroke history `renderProject` keeps
/// (anchors advected from frame to frame, so strokes persist) — the app's painted timeline. Each
/// frame is transferred with the settings' fluctuations and its raw orientation (no space–time
/// smoothing: it would need the frames ahead); otherwise it is render's frame: with smoothing
/// off, the frames equal `renderProject`'s (tested). Frames must come in order on one step.
class ShotPainter {
 public:
  /// Frames `step` apart (≥ 1). The painter given to paintNext (its GL context current) must
  /// have the canvas of renderCanvas for the shot's frames.
  ShotPainter(std::shared_ptr<const learn::Style> style, RenderSettings settings, int step = 1);

  /// Paints `frame` (the previous one + step, or any frame first), carrying
  /// the strokes over from the previous frame: prepareNext, then paint. Throws InputError for a
  /// frame out of order or inputs that do not fit; Cancelled when cancelled, after which the
  /// painter must be restarted (restart()).
  FramePreview paintNext(int frame, const learn::FeatureStack& stack, const features::FrameFeatures& raw,
                         paint::Painter& painter, const RunContext& ctx);

  /// The CPU half of paintNext — transfer, strokes, the anchors moved on to the next frame — which
  /// needs no GL. Its result is painted by paint(), which reads only it and the brushes, so the
  /// next frame may be prepared (on another thread) while this one paints.
  struct Prepared {
    int frame = 0;
    FrameInputs inputs;
    FramePreview preview;  ///< strokes, attributes and the CPU timings so far
    strokes::Canvas canvas;
  };
  Prepared prepareNext(int frame, const learn::FeatureStack& stack, const features::FrameFeatures& raw,
                       const RunContext& ctx);
  /// The GL half: paints a prepared frame with `painter` (made for `prepared.canvas`).
  FramePreview paint(Prepared prepared, paint::Painter& painter, const RunContext& ctx) const;

  /// Starts the shot over (the next frame painted starts fresh strokes).
  void restart();
  /// The last frame painted (nullopt before the first).
  std::optional<int> lastFrame() const { return last_; }

 private:
  std::shared_ptr<const learn::Style> style_;
  RenderSettings settings_;
  strokes::StrokeBrushes brushes_;
  strokes::StrokeState state_;
  std::optional<int> last_;
  int step_;
};

}  // namespace plume::project
