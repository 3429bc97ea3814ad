#pragma once
/// How closely a painted frame keeps to what was transferred (paper §9; issue 16): the density of
/// its strokes, the colour difference between the painting and the transferred colour field, and
/// the pinholes of its stroke layer — per frame, recorded in render.json and reported by
/// bench_paint_fidelity.
#include <cstdint>
#include <vector>

#include "paint/paint_settings.h"
#include "strokes/fields.h"
#include "strokes/stroke.h"
#include "strokes/stroke_settings.h"
#include "util/image.h"
#include "util/run_context.h"

namespace plume::project {

struct PaintFidelity {
  std::int64_t maskPixels = 0;  ///< canvas pixels whose centre samples the mask at ≥ ½ (the generator's rule)
  double strokesPerThousandMaskPixels = 0.0;
  /// Mean CIE76 ΔE inside the mask between the painted frame and the transferred colour, both
  /// over the painting's background.
  double meanDeltaE = 0.0;
  /// Mask pixels where the stroke layer's alpha is below 1/255 (no paint: the undercoat shows).
  std::int64_t voidPixels = 0;
  /// Σ over the strokes of their new-stroke footprint's area (π/4 · occupancy_across · width ·
  /// occupancy_along · length, canvas pixels) over the mask area: how many times the footprints
  /// cover the mask — the c of strokes ≈ mask area / (c · mean footprint area).
  double footprintCover = 0.0;
  double voidFraction() const { return maskPixels > 0 ? double(voidPixels) / double(maskPixels) : 0.0; }
};

/// Measures a painted frame. `painted` is the painter's output and `strokeLayer` its stroke layer
/// (Painter::strokeLayer), both canvas-sized linear premultiplied RGBA; `fields` the frame's
/// stroke fields (its colour sRGB straight RGBA); `background` the painting's background.
PaintFidelity measurePaintFidelity(const Image& painted, const Image& strokeLayer, const strokes::StrokeFields& fields,
                                   const std::vector<strokes::Stroke>& strokes, const strokes::StrokeSettings& packing,
                                   const paint::PaintSettings& paint, const RunContext& ctx = {});

}  // namespace plume::project
