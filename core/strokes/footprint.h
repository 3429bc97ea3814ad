#pragma once
/// The packing footprints of a stroke (spec strokes.md §6.3, §7–8, §10): solid ellipses over the
/// stroke's ribbon, independent of how its brush looks.
///
/// The released pipeline packs with the alpha of its two brush textures, which are solid blobs:
/// `texture.png` (existing strokes' occupancy, the visibility test) spans 77 % of the tile across
/// and 98 % along and covers 58 % of it above α ½; `texture_for_new.png` (new strokes' occupancy,
/// the occluders of the hidden-stroke test) spans 52 % × 83 % and covers 33 %. Both are, to the
/// percent, the ellipses inscribed in those spans (π/4 · 0.77 · 0.98 = 0.59, π/4 · 0.52 · 0.83 =
/// 0.34). Plume makes the same two ellipses, so a stroke's footprint scales with its width and
/// length, the count of strokes follows from the mask area over the footprint's area, and a
/// brush that looks different (paint.brush_file) packs the same.
///
/// Strokes per frame ≈ mask area / (c · π/4 · a_w a_l · w · ℓ) for strokes of width w and length ℓ
/// (canvas pixels) and a new-stroke footprint a_w × a_l; c ≈ 1.3–1.6 measures how much neighbouring
/// footprints overlap before the void is filled (docs/painting.md gives the measured values).
#include "strokes/raster.h"

namespace plume::strokes {

/// The shape of one footprint: fractions of the ribbon's width and length, both in (0, 1].
struct FootprintShape {
  double across = 1.0;
  double along = 1.0;
};

/// An ellipse centred on the tile covering `shape` of its width (v) and length (u), alpha 1
/// inside and 0 outside with a linear edge one texel wide (α ≥ ½ exactly inside the ellipse):
/// a one-tile atlas of `width` × `height` texels (the tile clamps any variant and length level).
BrushAtlas ellipseFootprint(FootprintShape shape, int width = 256, int height = 128);

/// Fraction of the tile an atlas covers at alpha ≥ threshold (for docs and tests).
double footprintCoverage(const BrushAtlas& atlas, float threshold = 0.5f);

}  // namespace plume::strokes
