#pragma once
/// Transfer of a Style to one frame (paper §7–8; spec learning.md §4.2, without
/// relocation, which perturbs the colour model's queries and comes with the
/// fluctuation stage of §4.1): per pixel, colour (and region label) from the
/// k-NN model, width and length from the clipped Bayesian ridge models,
/// orientation from the basis-field model, normalised (eps 1e-16). Every pixel
/// is transferred (no mask, as the released code), and every output is finite.
///
/// The frame must hold the features the style's models use
/// (Style::requiredFeatures; features the selection dropped may be absent — a
/// style trained with selection transfers to scenes that lack them) and the
/// orientation model's bases, by name, in any order; a missing one is an
/// InputError naming it. A shot that lacks some is first handled by the policy
/// of learn/style.h adaptStyle (refit without them, with a warning), once per
/// shot. Non-finite values in a used feature or basis are an InputError naming
/// the feature and the pixel.
///
/// The orientation returned here is the raw per-frame field; the space–time
/// smoothing over ±w native frames (paper §8) is learn/orientation_smoothing.h.
#include <vector>

#include "learn/relocation.h"
#include "learn/style.h"
#include "learn/training_data.h"
#include "util/run_context.h"

namespace plume::learn {

/// Attribute maps of one frame, W × H, row 0 at the top.
struct TransferredFields {
  int width = 0;
  int height = 0;
  std::vector<float> color;         ///< W·H·4 sRGB-encoded RGBA
  std::vector<float> strokeWidth;   ///< W·H, fraction of the longer side
  std::vector<float> strokeLength;  ///< W·H, fraction of the longer side
  std::vector<float> orientationX;  ///< W·H unit (or 0 where the bases cancel), x right
  std::vector<float> orientationY;  ///< W·H, y up
  std::vector<int> labels;          ///< W·H region labels, empty when the style has none
};

/// Throws InputError (context `ctxError`, e.g. the frame) for a missing or
/// non-finite input.
/// `relocation` (learn/relocation.h), when given, displaces the colour model's feature queries.
TransferredFields transferFrame(const Style& style, const FeatureStack& frame, const RunContext& ctx,
                                const ErrorContext& ctxError = {}, const Relocation* relocation = nullptr);

/// Only the raw orientation of a frame (orientationX/Y set, the other maps empty): what the
/// smoothing needs from the ±w neighbours of an output frame (O(nb·p) per pixel, no colour
/// search). Same checks as transferFrame, for the orientation model's inputs only.
TransferredFields transferOrientation(const Style& style, const FeatureStack& frame, const RunContext& ctx,
                                      const ErrorContext& ctxError = {});

}  // namespace plume::learn
