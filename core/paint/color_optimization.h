#pragma once
/// Colour optimisation of transparent strokes (paper §9, Fig. 10; spec strokes.md §15; ours).
///
/// With opacity < 1 the strokes mix (in the pigment latent, paint/transparent.h) with the strokes
/// below and the background, so painting each stroke in its transferred colour gives a composite
/// that is paler / muddier than the transferred colour field. This solves for the stroke colours
/// x_k (linear RGB in [0,1]) minimising
///   Σ_p ‖Lab(decode(Σ_k w_k(p) encode(x_k) + w_bg(p) encode(bg))) − Lab(target(p))‖²
///   + λ Σ_k n_k ‖Lab(x_k) − Lab(x_k⁰)‖²,           n_k = Σ_p w_k(p),  x_k⁰ the transferred colour,
/// over the pixels the strokes cover, by Gauss–Seidel sweeps in draw order: per stroke one 3×3
/// Gauss–Newton step (exact derivatives of the KM decode, central differences of encode) with
/// backtracking on the stroke's own terms, accepted only when they fall, so the objective never
/// rises. Sequential, hence independent of the thread count (the rasterisation, the measures
/// and the per-sweep objective run in parallel). The latents stay
/// valid by construction (each is encode of an RGB colour: concentrations ≥ 0 summing to 1).
#include <cstddef>
#include <vector>

#include <glm/vec3.hpp>

#include "strokes/raster.h"
#include "strokes/stroke.h"
#include "util/image.h"
#include "util/run_context.h"
#include "util/settings_table.h"

namespace plume::paint {

struct ColorOptimizationSettings {
  double opacity = 0.35;  ///< stroke opacity (0, 1] (multiplies color.a and the brush alpha; the painter's default)
  int iterations = 12;    ///< Gauss–Newton iterations, [0, 1000]; 0 only measures
  double regularization = 0.02;  ///< λ ≥ 0: pull toward the transferred colours (per unit coverage)
  double tolerance = 1e-4;       ///< stop when an iteration lowers the objective by less than this fraction, ≥ 0

  /// Throws InputError naming the key of the first setting out of range.
  void validate() const;
};

/// The settings table (keys opacity, iterations, regularization, tolerance).
const std::vector<SettingsField<ColorOptimizationSettings>>& colorOptimizationSettingsTable();

struct ColorOptimizationReport {
  double meanDeltaEBefore = 0.0;  ///< CIE76 ΔE*ab, transferred colours painted as they are
  double meanDeltaEAfter = 0.0;   ///< with the optimised colours
  int iterations = 0;             ///< Gauss–Newton iterations taken
  double seconds = 0.0;           ///< wall time of the whole call
  std::size_t pixels = 0;         ///< pixels at least one stroke covers (the ΔE means run over these)
};

/// Rewrites strokes[k].color (rgb, sRGB-encoded in [0,1]; alpha kept) so that the transparent
/// composite matches `target` (the transferred colour field, sRGB straight RGB(A), any size,
/// resampled bilinearly to the canvas; alpha ignored), over `background` (linear RGB). ΔE is
/// CIE76 between the composite's decoded colour and the target, mean over covered pixels.
/// The colours are kept as they were when the optimised ones would raise the mean ΔE (the
/// objective is squared, the report's mean is not). An empty stroke list, or strokes covering no pixel, return a zero
/// report and change nothing. Throws InputError for invalid settings, a non-positive canvas, a target with no pixels or
/// fewer than 3 channels, and non-finite stroke colours, target values or background.
ColorOptimizationReport optimizeStrokeColors(std::vector<strokes::Stroke>& strokes, const strokes::BrushAtlas& brush,
                                             int canvasWidth, int canvasHeight, const Image& target,
                                             glm::vec3 background, const ColorOptimizationSettings& settings,
                                             const RunContext& ctx);

}  // namespace plume::paint
