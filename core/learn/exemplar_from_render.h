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

#include "util/image.h"

#include "learn/annotation.h"

namespace plume::learn {

/// The frame as a render shows it: the colour layer of an exemplar in the scene's own colours.
struct RenderedFrame {
  std::vector<float> r, g, b;        ///< linear intensity (the features' intensity_r/g/b), W·H each
  std::vector<float> transmittance;  ///< how much of the background shows through, W·H
  glm::vec3 background{0.0f};        ///< the scene's background (world) colour, linear RGB
  /// The linear colour of pixel i: intensity + background × transmittance.
  glm::vec3 at(std::size_t i) const { return {r[i] + background.r * transmittance[i], g[i] + background.g * transmittance[i], b[i] + background.b * transmittance[i]}; }
};

/// The exposure (a multiplier of the linear colour) for exemplars of these frames: 1 — the
/// render as Cycles' "Standard" view shows it, a dark shot staying dark — unless the brightest
/// pixels (the 99.5th percentile of the luminance over all the frames) would clip above 1
/// (brought to 0.8) or are nearly black, below 0.02 (brought to 0.2).
double renderExposure(const std::vector<const RenderedFrame*>& frames);

/// Where an exemplar made from a render takes its colours.
enum class ExemplarColors {
  Render,   ///< the frame as rendered, through the sRGB display transform (the scene's own colours)
  Palette,  ///< `colorFeature` through `palette`, `background` outside the medium
};

struct RenderExemplarSettings {
  ExemplarColors colors = ExemplarColors::Render;
  double exposure = 1.0;  ///< Render: the multiplier before the display transform, > 0
  /// `exposure` was chosen by the user; otherwise the project's exemplarsFromRender picks it
  /// from the exemplar frames (renderExposure).
  bool exposureGiven = false;
  /// Palette: the standardised feature (≈ [−1, 1]) that drives it (default the lightness).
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
/// readStandardizedFrame: features, `mask`, `<basis>.x/.y`) and, for ExemplarColors::Render,
/// the frame as rendered (required then). Throws InputError naming a missing channel, or when
/// no stroke fits inside the mask.
ExemplarAnnotation exemplarFromRender(const std::map<std::string, std::vector<float>>& channels, int width, int height,
                                      int frame, const RenderExemplarSettings& settings,
                                      const RenderedFrame* rendered = nullptr);

}  // namespace plume::learn
