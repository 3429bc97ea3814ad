#pragma once
/// The stroke as the generator (core/strokes) hands it to the painter (core/paint): a centre
/// line in canvas units with a constant width, one colour (or, optionally, colours at the
/// ribbon's corners mixed bilinearly) and a brush tile (paper §9; spec strokes.md §5.1, §6).
///
/// Canvas units: x ∈ [0, W/M], y ∈ [0, H/M], M = max(W, H) of the canvas, **y up** (the image's
/// top row is y = H/M). Widths and lengths are in the same units, so a stroke set is
/// independent of the canvas resolution it is rasterised at.
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace plume::strokes {

/// RGB at the four corners of a stroke's ribbon, in the order of cornerWeights.
using CornerColors = std::array<glm::vec3, 4>;

/// Bilinear weights of the corners (s, v) = (0, 0), (1, 0), (0, 1), (1, 1) at (s, v) ∈ [0, 1]².
inline std::array<float, 4> cornerWeights(float s, float v) {
  return {(1.0f - s) * (1.0f - v), s * (1.0f - v), (1.0f - s) * v, s * v};
}

struct Stroke {
  std::uint64_t anchorId = 0;     ///< the anchor the stroke grows from (stable across frames)
  std::vector<glm::vec2> points;  ///< centre line, ≥ 2 points, from the backward to the forward end
  float width = 0.0f;             ///< canvas units, > 0
  glm::vec4 color{0.0f};          ///< straight RGBA, sRGB-encoded as transferred (display-referred)
  /// Optional colour variation over the ribbon (ours): the sRGB-encoded RGB at its four corners
  /// (s, v) = (0, 0), (1, 0), (0, 1), (1, 1) — s the arc fraction, v across (strokes/stroke.h
  /// Ribbon) — mixed bilinearly (in the pigment latent for the transparent style, in linear RGB
  /// otherwise); `color` then holds the centre's colour, and its alpha stays the stroke's one
  /// alpha. Absent: one colour.
  std::optional<CornerColors> corners;
  float length = 0.0f;            ///< traced arc length, canvas units
  int texId = 0;                  ///< brush variant (vertical atlas tile), from the anchor's r3
  int mipLevel = 0;               ///< brush length level (horizontal atlas tile)
  float texStart = 0.0f;          ///< o_s: the brush starts at u = texStart
  float texEnd = 0.0f;            ///< o_e: the brush ends at u = 1 − texEnd
};

/// The stroke's straight sRGB RGBA colour at (s, v), an sRGB-space bilerp of its corners (for
/// statistics such as the draw order's luminance; the painters mix as `corners` says).
inline glm::vec4 colorAt(const Stroke& stroke, float s, float v) {
  if (!stroke.corners) return stroke.color;
  const auto w = cornerWeights(s, v);
  glm::vec3 c(0.0f);
  for (int i = 0; i < 4; ++i) c += w[std::size_t(i)] * (*stroke.corners)[std::size_t(i)];
  return {c, stroke.color.a};
}

/// The triangles of a stroke's ribbon (spec §6.1): for each polyline segment two triangles, six
/// vertices; `uv` is (arc fraction s ∈ [0, 1] along, v ∈ {0, 1} across; v = 0 on the −B side,
/// B = T rotated by −90°).
struct Ribbon {
  std::vector<glm::vec2> positions;  ///< canvas units, triangle list
  std::vector<glm::vec2> uv;
  glm::vec2 boundsMin{0.0f};
  glm::vec2 boundsMax{0.0f};
};

/// Builds the ribbon of `stroke` (averaged tangents, constant width, no caps). Requires ≥ 2
/// points; coincident consecutive points are skipped.
Ribbon makeRibbon(const Stroke& stroke);

}  // namespace plume::strokes
