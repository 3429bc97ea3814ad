#pragma once
/// Exemplars made from a frame's own features instead of painted (the paper's Colliding Smokes
/// route, §10): the colour layer maps one standardised feature through a palette, and strokes
/// are traced along a chosen basis field from a jittered grid of anchors inside the medium, their
/// width following another feature. Used for the example annotations bundled with the builtin
/// scenes (resources/examples/) and as a starting point an artist can repaint.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "learn/annotation.h"

namespace plume::learn {

struct RenderExemplarSettings {
  /// Standardised feature (≈ [−1, 1]) that drives the palette (default the lightness).
  std::string colorFeature = "intensity_l";
  /// sRGB palette stops from −1 to 1, ≥ 2 (default dark blue → teal → warm white).
  std::vector<glm::vec3> palette = {{0.06f, 0.05f, 0.35f}, {0.10f, 0.45f, 0.55f}, {0.95f, 0.85f, 0.65f}};
  /// Colour outside the medium mask (sRGB, default the first stop, as the released RisingSmoke
  /// exemplar paints its background).
  glm::vec3 background{0.05f, 0.03f, 0.52f};
  /// Basis the strokes follow (default the silhouette-guided tangent, strokes wrapping the form).
  std::string basis = "silhouette_guided_para";
  /// Anchor grid spacing, normalised by the longer side, (0, 1] (default 0.05).
  double spacing = 0.05;
  /// Stroke length, normalised, > 0 (default 0.08).
  double length = 0.08;
  /// Base stroke width, normalised, > 0 (default 0.02).
  double width = 0.02;
  /// Width = width·(1 + widthGain·f) with f the standardised `widthFeature` at the anchor,
  /// clamped to [0.3, 3]·width (default mean free path, gain 0.5: wide strokes in thin wisps).
  std::string widthFeature = "mean_free_path";
  double widthGain = 0.5;
  std::uint64_t seed = 0;  ///< anchor jitter

  /// Throws InputError naming the first member out of range.
  void validate() const;
};

/// An exemplar of a W × H frame from its standardised channels (features/feature_run.h
/// readStandardizedFrame: features, `mask`, `<basis>.x/.y`). Throws InputError naming a missing
/// channel, or when no stroke fits inside the mask.
ExemplarAnnotation exemplarFromRender(const std::map<std::string, std::vector<float>>& channels, int width, int height,
                                      int frame, const RenderExemplarSettings& settings);

}  // namespace plume::learn
