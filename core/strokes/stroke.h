#pragma once
/// The stroke as the generator (core/strokes) hands it to the painter (core/paint): a centre
/// line in canvas units with a constant width, one colour and a brush tile (paper §9; spec
/// strokes.md §5.1, §6).
///
/// Canvas units: x ∈ [0, W/M], y ∈ [0, H/M], M = max(W, H) of the canvas, **y up** (the image's
/// top row is y = H/M). Widths and lengths are in the same units, so a stroke set is
/// independent of the canvas resolution it is rasterised at.
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

namespace plume::strokes {

struct Stroke {
  std::uint64_t anchorId = 0;     ///< the anchor the stroke grows from (stable across frames)
  std::vector<glm::vec2> points;  ///< centre line, ≥ 2 points, from the backward to the forward end
  float width = 0.0f;             ///< canvas units, > 0
  glm::vec4 color{0.0f};          ///< straight RGBA, sRGB-encoded as transferred (display-referred)
  float length = 0.0f;            ///< traced arc length, canvas units
  int texId = 0;                  ///< brush variant (vertical atlas tile), from the anchor's r3
  int mipLevel = 0;               ///< brush length level (horizontal atlas tile)
  float texStart = 0.0f;          ///< o_s: the brush starts at u = texStart
  float texEnd = 0.0f;            ///< o_e: the brush ends at u = 1 − texEnd
};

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
