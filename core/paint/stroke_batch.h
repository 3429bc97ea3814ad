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

/// Where each stroke's vertices and indices go, after validation.
struct StrokeBatchLayout {
  int floatsPerVertex = kBaseVertexFloats;
  std::size_t vertexCount = 0, indexCount = 0;
  std::vector<std::size_t> vertexOffsets, indexOffsets;  ///< per stroke, and the total last
};

/// Validates the strokes and lays the batch out. Throws InputError naming the stroke (index and
/// anchor id) for fewer than 2 points, a non-finite point, a non-positive or non-finite width, a
/// non-finite colour or brush offset. Polls ctx.cancel.
StrokeBatchLayout planStrokeBatch(const std::vector<strokes::Stroke>& strokes, const PaintSettings& settings,
                                  const RunContext& ctx);

/// Writes the batch of `layout` (from planStrokeBatch of the same strokes and settings) in draw
/// order into `vertices` (layout.vertexCount × floatsPerVertex floats) and `indices`
/// (layout.indexCount), in parallel — e.g. straight into a mapped GL buffer. `pigments` must be
/// given for the transparent style (and only then is the pigment block written).
void writeStrokeBatch(const std::vector<strokes::Stroke>& strokes, const PaintSettings& settings,
                      const PigmentModel* pigments, const StrokeBatchLayout& layout, float* vertices,
                      std::uint32_t* indices, const RunContext& ctx);

/// planStrokeBatch + writeStrokeBatch into vectors.
StrokeBatch buildStrokeBatch(const std::vector<strokes::Stroke>& strokes, const PaintSettings& settings,
                             const PigmentModel* pigments, const RunContext& ctx);

}  // namespace plume::paint
