#pragma once
/// CPU reference of the transparent style (paper §9, Fig. 10; spec strokes.md §15): strokes with
/// opacity < 1 composited "over" in the pigment latent space of paint/pigment.h, then decoded.
///
/// A stroke's alpha at pixel p is a_k(p) = opacity · color.a · brushAlpha_k(p) (brush alpha from
/// strokes::rasterizeStroke). Over is linear in the latent, so the final latent is
///   z(p) = Σ_k w_k(p) z_k + w_bg(p) z_bg,  w_k = a_k Π_{j drawn after k} (1 − a_j),  w_bg = Π_j (1 − a_j),
/// with z_k = encode(linear colour of stroke k) and z_bg = encode(background). A stroke with
/// corner colours (Stroke::corners) has z_k(p) = Σ_i b_i(s, v) encode(corner i), b the bilinear
/// weights (strokes::cornerWeights) at the pixel's ribbon coordinates. The GL painter mixes the
/// corners at the ribbon's vertices and interpolates those latents over its triangles, which
/// agrees with the bilinear mix where the corners' twist (c00 − c10 − c01 + c11) is small
/// against the segment count (difference ≤ |twist| Δs / 4). The GL painter's
/// transparent style computes the same; this is its oracle and the colour optimisation's model.
#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "paint/pigment.h"
#include "strokes/raster.h"
#include "strokes/stroke.h"
#include "util/image.h"
#include "util/run_context.h"

namespace plume::paint {

/// The over-compositing weights of a stroke list on a canvas, both ways round.
struct TransparentLayers {
  int width = 0, height = 0;
  /// Pixel p's layers are entries [pixelStart[p], pixelStart[p+1]) in draw order.
  std::vector<std::uint32_t> pixelStart;
  std::vector<std::uint32_t> layerStroke;  ///< stroke index of each layer
  std::vector<float> layerWeight;          ///< w_k(p) of each layer
  std::vector<float> layerArc;             ///< the ribbon arc fraction s ∈ [0, 1] of each layer
  std::vector<float> layerAcross;          ///< the ribbon coordinate v ∈ [0, 1] across, of each layer
  std::vector<float> backgroundWeight;     ///< w_bg(p) per pixel
  /// Stroke k's layers are strokeLayers[strokeStart[k] .. strokeStart[k+1]) (indices into the
  /// layer arrays), and their pixels strokePixel[...] likewise.
  std::vector<std::uint32_t> strokeStart;
  std::vector<std::uint32_t> strokeLayers;
  std::vector<std::uint32_t> strokePixel;

  std::size_t coveredPixels() const;  ///< pixels with at least one layer
};

/// Rasterises the strokes (in parallel, results independent of the thread count) and builds the
/// weights. `opacity` ∈ (0, 1]. Throws InputError for a non-positive canvas or opacity outside (0, 1].
TransparentLayers buildTransparentLayers(const std::vector<strokes::Stroke>& strokes, const strokes::BrushAtlas& brush,
                                         int canvasWidth, int canvasHeight, double opacity, const RunContext& ctx);

/// Every stroke's latents at its four corners (strokes::cornerWeights order; a one-coloured
/// stroke's are equal).
struct StrokeLatents {
  std::vector<std::array<PigmentLatent, 4>> corners;
};

/// Encodes the strokes' colours (read as sRGB-encoded, strokes/stroke.h).
StrokeLatents encodeStrokeColors(const std::vector<strokes::Stroke>& strokes, const PigmentModel& model);

/// The composite latent at pixel p given every stroke's latents and the background's.
PigmentLatent compositeLatent(const TransparentLayers& layers, std::size_t pixel, const StrokeLatents& strokeLatents,
                              const PigmentLatent& background);

/// The transparent composite as a linear RGBA image (RGB decoded from the composite latent; A =
/// 1 − w_bg, the strokes' combined coverage, RGB not premultiplied: the background is included).
/// Stroke colours are read as sRGB-encoded (strokes/stroke.h); `background` is linear RGB.
Image compositeTransparent(const std::vector<strokes::Stroke>& strokes, const strokes::BrushAtlas& brush,
                           int canvasWidth, int canvasHeight, glm::vec3 background, double opacity,
                           const RunContext& ctx);

/// CIE L*a*b* (D65 white) of a linear sRGB colour.
glm::vec3 linearRgbToLab(glm::vec3 rgb);

}  // namespace plume::paint
