#pragma once
/// Colour optimisation of transparent strokes (paper §9, Fig. 10; spec strokes.md §15; ours).
///
/// With opacity < 1 the strokes mix (in the pigment latent, paint/transparent.h) with the strokes
/// below and the background, so painting each stroke in its transferred colour gives a composite
/// that is paler / muddier than the transferred colour field. This solves for the stroke colours
/// x_k (linear RGB in [0,1]; four per stroke with corner colours, one per corner) minimising
///   Σ_p ρ(ΔE_p) + λ Σ_k n_k ρ(‖Lab(x_k) − Lab(x_k⁰)‖),
///   ΔE_p = ‖Lab(decode(Σ_k w_k(p) encode(x_k) + w_bg(p) encode(bg))) − Lab(target(p))‖,
/// n_k = Σ_p w_k(p), x_k⁰ the transferred colour, over the pixels the strokes cover, with the
/// Charbonnier penalty ρ(t) = sqrt(t² + 1) − 1 (ΔE units): ≈ ΔE beyond a few units, so the
/// objective is essentially the summed ΔE that the acceptance measures (a squared objective
/// spends its effort on the background showing through thin edges, which no colour fixes).
/// Solver: Gauss–Newton on all strokes at once with IRLS weights ρ'(t)/t — per pixel the exact
/// ∂Lab/∂latent of the KM decode, per stroke central differences of encode — whose normal
/// equations are solved approximately by block-Jacobi preconditioned conjugate gradients,
/// matrix-free (each product is one pass over the pixels' layers and one over the strokes'),
/// components at a bound of [0,1] that the gradient pushes outward held fixed, each stroke's
/// block Levenberg–Marquardt damped; then a backtracking line search on the exact objective
/// that accepts only a decrease, so the objective never rises. Every pass is parallel with
/// per-item outputs and the sums are taken sequentially, so the result does not depend on the
/// thread count. The latents stay valid by construction (each is encode of an RGB colour:
/// concentrations ≥ 0 summing to 1).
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
  double opacity = 0.35;     ///< stroke opacity (0, 1] (multiplies color.a and the brush alpha; the painter's default)
  int iterations = 3;        ///< Gauss–Newton iterations, [0, 1000]; 0 only measures
  int solverIterations = 4;  ///< conjugate-gradient iterations per Gauss–Newton step, [1, 1000]
  double regularization = 0.02;  ///< λ ≥ 0: pull toward the transferred colours (per unit coverage)
  double tolerance = 1e-4;       ///< stop when an iteration lowers the objective by less than this fraction, ≥ 0

  /// Throws InputError naming the key of the first setting out of range.
  void validate() const;
};

/// The settings table (keys opacity, iterations, solver_iterations, regularization, tolerance).
const std::vector<SettingsField<ColorOptimizationSettings>>& colorOptimizationSettingsTable();

struct ColorOptimizationReport {
  double meanDeltaEBefore = 0.0;  ///< CIE76 ΔE*ab, transferred colours painted as they are
  double meanDeltaEAfter = 0.0;   ///< with the optimised colours
  double objectiveBefore = 0.0;   ///< the objective (header comment) at the transferred colours
  double objectiveAfter = 0.0;    ///< and at the colours written back (≤ objectiveBefore)
  int iterations = 0;             ///< Gauss–Newton iterations taken
  double seconds = 0.0;           ///< wall time of the whole call
  std::size_t pixels = 0;         ///< pixels at least one stroke covers, inside the mask (the ΔE means run over these)
  std::size_t pixelsOutsideMask = 0;  ///< covered pixels the mask left out
  std::size_t colorNodes = 0;     ///< unknown colours: one per stroke, four per stroke with corner colours
};

/// Optional inputs of optimizeStrokeColors.
struct ColorOptimizationInputs {
  /// Lies between the background and the strokes with weight alpha × `underlayOpacity`, as the
  /// painter's transparent ground does (e.g. the undercoat; sRGB straight RGB(A), any size,
  /// sampled like the target).
  const Image* underlay = nullptr;
  double underlayOpacity = 1.0;
  /// The medium's mask (first channel, any size, sampled bilinearly): covered pixels where it is
  /// below 0.5 are left out of the objective and of the ΔE means. The transferred colour is only
  /// defined inside the medium; strokes overhanging its rim show the paper there, as drawn.
  const Image* mask = nullptr;
};

/// Rewrites the strokes' colours (rgb of `color`, or of the four `corners` of strokes that have
/// them — each corner an unknown of its own — with `color` then set to the centre's; sRGB-encoded
/// in [0,1]; alpha kept) so that the transparent
/// composite matches `target` (the transferred colour field, sRGB straight RGB(A), any size,
/// resampled bilinearly to the canvas; alpha ignored), over `background` (linear RGB). ΔE is
/// CIE76 between the composite's decoded colour and the target, mean over the covered pixels
/// (inside the mask when one is given). The colours are kept as they were when the optimised
/// ones would raise the mean ΔE (the objective is not exactly the mean). An empty stroke list, or
/// strokes covering no pixel, return a zero report and change nothing. Throws InputError for
/// invalid settings, a non-positive canvas, a target with no pixels or fewer than 3 channels,
/// an empty mask, and non-finite stroke colours, target, underlay or mask values or background.
ColorOptimizationReport optimizeStrokeColors(std::vector<strokes::Stroke>& strokes, const strokes::BrushAtlas& brush,
                                             int canvasWidth, int canvasHeight, const Image& target,
                                             glm::vec3 background, const ColorOptimizationSettings& settings,
                                             const RunContext& ctx, const ColorOptimizationInputs& inputs = {});

}  // namespace plume::paint
