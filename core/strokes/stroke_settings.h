#pragma once
/// Settings of stroke generation (paper §9; spec strokes.md §2). Defaults are the RisingSmoke
/// values of the released pipeline (not the released CLI's defaults), so a default-constructed
/// StrokeSettings reproduces the paper's main example. Keys (snake_case) as in the spec.
#include <vector>

#include "util/settings_table.h"

namespace plume::strokes {

/// Draw-order policy (spec §9). Array order = draw order, later = on top; ties keep the
/// previous relative order.
enum class SortType : int {
  AddSortIndex = 0,      ///< existing strokes keep their order, new ones appended by anchor id (default)
  AddSortLuminance = 1,  ///< new strokes appended by ascending luminance (CIE L* of the colour)
  AllSortIndex = 2,      ///< all strokes by anchor id (oldest at the bottom)
  AllSortLuminance = 3,  ///< all strokes by ascending luminance (dark first, bright on top)
};

struct StrokeSettings {
  /// Multiplier on the width field, > 0 (default 0.3).
  double widthFactor = 0.3;
  /// Multiplier on the length field, > 0 (default 0.2).
  double lengthFactor = 0.2;
  /// Max relative width jitter r2 ∈ [0, 1): width × (1 − r2), r2 ∈ [−f, f] (default 0).
  double widthRandomFactorRelative = 0.0;
  /// Max relative length jitter r1 ∈ [0, 1): length × (1 − r1), r1 ∈ [−f, f] (default 0).
  double lengthRandomFactorRelative = 0.0;
  /// Max |angle jitter| r0 of the traced direction, degrees, [0, 180] (default 5).
  double angularRandomOffsetDeg = 5.0;
  /// Multiplier on the angle jitter, ≥ 0 (default 1).
  double randomOffsetFactor = 1.0;
  /// Target chord length of one centre-line step, canvas units, (0, 0.5] (default 0.003).
  double strokeStepLength = 0.003;
  /// Relative tolerance of the step length, (0, 0.5] (default 0.05).
  double strokeStepLengthAccuracy = 0.05;
  /// Void filling stops after this many consecutive attempts that did not reduce the void,
  /// ≥ 1 (default 200).
  int consecutiveFailureMax = 200;
  /// Range of the brush start offset o_s = r4 ∈ [0, max), [0, 0.5) (default 0).
  double textureStartMaxRandomOffset = 0.0;
  /// Range of the brush end offset o_e = r5 ∈ [0, max), [0, 0.5) (default 0).
  double textureEndMaxRandomOffset = 0.0;
  /// Draw order, a SortType value 0..3 (default 0 = add_sort_index).
  int sortType = int(SortType::AddSortIndex);
  /// Delete strokes hidden by the (shrunk) strokes above them, spec §10 (default true).
  bool removeHiddenStrokes = true;
  /// A fragment is visible where the remaining transmittance exceeds this, [0, 1) (default 1/256).
  double removeHiddenStrokesThrContribution = 1.0 / 256.0;
  /// Only fragments with colour alpha × brush alpha ≥ this count, [0, 1] (default 1/256).
  double removeHiddenStrokesThrAlpha = 1.0 / 256.0;
  /// Brush variants (vertical atlas tiles), 1..64 (default 1); must match the BrushAtlas.
  int numTextures = 1;
  /// Brush length levels (horizontal atlas tiles), 1..8 (default 1); must match the BrushAtlas.
  int textureLengthMipmapLevel = 1;
  /// Frames per second of the shot, > 0 (default 24): anchors move by v·(frame step)/fps.
  double fps = 24.0;
  /// TVD-RK3 sub-steps of the anchor advection per processed frame step, 1..1000 (default 5).
  int advectionSubsteps = 5;
  /// A canvas pixel is occupied when the accumulated footprint alpha reaches this, (0, 1] (default 0.5).
  double occupancyThreshold = 0.5;
  /// The solid footprint of a stroke for packing (strokes/footprint.h): an ellipse over this
  /// fraction of the ribbon's width and of its length, (0, 1] (defaults 0.77 and 0.98, the
  /// released `texture.png`'s span): existing strokes' occupancy, visibility and coverage.
  double footprintAcross = 0.77;
  double footprintAlong = 0.98;
  /// The shrunk footprint of a new stroke: its occupancy and its occlusion in the hidden-stroke
  /// test, (0, 1] (defaults 0.52 and 0.83, `texture_for_new.png`'s span). Smaller packs denser:
  /// the count of strokes goes as 1 / (occupancy_across · occupancy_along).
  double occupancyAcross = 0.52;
  double occupancyAlong = 0.83;
  /// Ours: give each stroke colours at its ribbon's corners, mixed bilinearly along and across it
  /// (Stroke::corners): the least-squares fit of the colour field sampled inside the mask along
  /// its centre line and sides, instead of the one colour at its anchor (default false: the
  /// released behaviour; the transparent style turns it on, core/project/render.h).
  bool colorGradient = false;
  /// Seed of the per-anchor random values hash(seed, anchor id) and of the void sampling
  /// hash(seed, frame), ≥ 0 (default 1).
  int seed = 1;

  /// Throws InputError naming the key when a value is outside its range.
  void validate() const;
  SortType sort() const { return SortType(sortType); }
};

/// The key table of StrokeSettings (util/settings_table.h).
const std::vector<SettingsField<StrokeSettings>>& strokeSettingsFields();

}  // namespace plume::strokes
