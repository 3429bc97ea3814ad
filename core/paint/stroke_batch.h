#pragma once
/// All strokes of a paint pass as one interleaved vertex array (one buffer, one draw call), built
/// on the CPU in parallel from the strokes' ribbons (strokes::makeRibbon, spec strokes.md §6.1).
/// Also where stroke input is validated and stroke colours are linearised.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "paint/paint_settings.h"
#include "strokes/stroke.h"
#include "util/run_context.h"

namespace plume::paint {

class PigmentModel;

/// Interleaved vertices with a triangle index list (two vertices per centre-line point, two
/// triangles per segment: the ribbon of spec §6.1). Per vertex (floats): position (2, canvas units), uv (2,
/// u = brush coordinate after the texStart/texEnd remap, v across), colour (4, *linear* straight
/// RGBA: the strokes' sRGB colours are decoded here, corner colours mixed at the vertex's (s, v); transparent style: (pigment residual,
/// alpha)), tile (2: variant, level, clamped to the atlas), tangent (2, the averaged unit
/// tangent), and for the transparent style pigment concentrations (4).
struct StrokeBatch {
  std::vector<float> data;
  std::vector<std::uint32_t> indices;  ///< triangle list into the vertices
  int floatsPerVertex = 12;
  std::size_t vertexCount = 0;
};

inline constexpr int kBaseVertexFloats = 12;
inline constexpr int kPigmentVertexFloats = 16;

/// Builds the batch in draw order. `pigments` must be given for the transparent style (and only
/// then is the pigment block written). Throws InputError naming the stroke (index and anchor id)
/// for fewer than 2 points, a non-finite point, a non-positive or non-finite width, a
/// non-finite colour or brush offset. Polls ctx.cancel.
StrokeBatch buildStrokeBatch(const std::vector<strokes::Stroke>& strokes, const PaintSettings& settings,
                             const PigmentModel* pigments, const RunContext& ctx);

}  // namespace plume::paint
