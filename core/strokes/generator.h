#pragma once
/// Temporally coherent stroke generation, one frame at a time (paper §9; spec strokes.md §3–11).
///
/// The state carried from frame to frame is the anchor list (StrokeState). Per frame,
/// generateStrokes
///  1. rebuilds the stroke of every existing anchor from the current fields (in parallel,
///     deterministic) and drops degenerate ones;
///  2. draws them (full brush) into a CPU occupancy raster; a canvas pixel is void when its
///     accumulated alpha is below occupancy_threshold and the mask there is ≥ ½;
///  3. fills the void: uniformly random void pixel from a sum pyramid, anchor at its centre,
///     trace; a new stroke marks occupancy with the **shrunk** brush; stops when no void is left
///     or after consecutive_failure_max attempts that did not shrink the void;
///  4. orders the strokes (sort_type), deletes hidden ones (§10) and measures the void ratio.
/// advectAnchors then moves the anchors to the next processed frame along the apparent relative
/// velocity with TVD-RK3 over the true time (Δframe / fps).
///
/// Determinism: results depend only on (state, fields, settings, brushes, canvas), never on the
/// thread count; a render resumed from a saved state is identical to an uninterrupted one.
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>

#include "strokes/fields.h"
#include "strokes/raster.h"
#include "strokes/stroke.h"
#include "strokes/stroke_settings.h"
#include "strokes/tracer.h"
#include "util/run_context.h"

namespace plume::strokes {

/// A persistent stroke seed (spec §3). Colour, width, length and orientation are re-sampled
/// from each frame's fields; only the position and the random values persist.
struct Anchor {
  std::uint64_t id = 0;    ///< unique, in insertion order
  int bornFrame = 0;       ///< frame of insertion
  glm::vec2 position{0.0f};  ///< canvas units, y up, valid for StrokeState::frame
  AnchorRandoms random{};  ///< unscaled uniforms in [0, 1) (tracer.h)
};

struct StrokeState {
  int frame = 0;              ///< the frame the anchor positions are valid for
  std::uint64_t nextId = 0;   ///< id of the next inserted anchor
  std::vector<Anchor> anchors;  ///< in draw order (later = on top)
};

/// The two packing footprints (spec §0.4; strokes/footprint.h) and the look of the brush:
/// `full` draws existing strokes into the occupancy raster, decides visibility and coverage;
/// `shrunk` marks occupancy of new strokes and occludes in the hidden-stroke test; `look`, the
/// painter's brush, gives each stroke its variant and length level (empty: `full` does). Atlases
/// with one variant and one level serve any settings (their one tile is used); otherwise an atlas
/// needs settings.numTextures variants and textureLengthMipmapLevel levels.
struct StrokeBrushes {
  BrushAtlas full;
  BrushAtlas shrunk;
  BrushAtlas look;
  const BrushAtlas& layout() const { return look.alpha.empty() ? full : look; }
};

struct Canvas {
  int width = 1024, height = 1024;  ///< pixels
};

/// What one frame did. Seconds are wall time per phase.
struct FrameStats {
  int frame = 0;
  std::int64_t existingKept = 0;        ///< existing anchors still present at the end
  std::int64_t inserted = 0;            ///< new anchors (before hidden-stroke removal)
  std::int64_t insertedKept = 0;        ///< new anchors still present at the end
  std::int64_t deletedHidden = 0;       ///< strokes removed as hidden (§10), existing and new
  std::int64_t deletedDegenerate = 0;   ///< existing anchors whose stroke degenerated
  std::int64_t attempts = 0;            ///< void-filling attempts (pixels drawn)
  std::int64_t strokes = 0;             ///< strokes of the frame
  /// Fraction of mask pixels (mask ≥ ½ at canvas resolution) where no kept stroke has colour α ×
  /// full-brush α ≥ ½ (gathered during the hidden-stroke pass).
  double voidRatio = 0.0;
  double meanPoints = 0.0; ///< mean centre-line points per stroke
  /// secondsHidden includes the coverage of the void ratio; secondsCoverage is the final count.
  double secondsRebuild = 0.0, secondsOccupancy = 0.0, secondsFill = 0.0, secondsOrder = 0.0,
         secondsHidden = 0.0, secondsCoverage = 0.0, secondsTotal = 0.0;
};

struct FrameStrokes {
  int frame = 0;
  Canvas canvas;
  std::vector<Stroke> strokes;  ///< in draw order, parallel to StrokeState::anchors afterwards
  FrameStats stats;
};

/// Generates frame `frame`'s strokes from `state` (whose positions must be valid for `frame`
/// unless it has no anchors) and updates it: anchors in the new draw order, next id, frame.
/// Throws InputError for invalid settings/fields/brushes (naming the frame).
FrameStrokes generateStrokes(StrokeState& state, int frame, const StrokeFields& fields, const StrokeBrushes& brushes,
                             Canvas canvas, const StrokeSettings& settings, const RunContext& ctx);

/// Moves every anchor from state.frame to `toFrame` along the fields' velocity (bilinear, not
/// clamped to the canvas): settings.advectionSubsteps TVD-RK3 steps over Δt = (toFrame −
/// state.frame)/fps — the true time between the processed frames, frame skips included.
void advectAnchors(StrokeState& state, const StrokeFields& fields, int toFrame, const StrokeSettings& settings,
                   const RunContext& ctx);

/// The hidden-stroke test (spec §10) over strokes in draw order: visiting them top to bottom, a
/// stroke is visible (1) when one of its full-brush fragments with colour α × brush α ≥
/// remove_hidden_strokes_thr_alpha sees remaining transmittance > remove_hidden_strokes_thr_contribution,
/// the transmittance being the product of (1 − colour α × shrunk-brush α) of the strokes above.
/// Strokes entirely off the canvas have no fragments and are hidden.
std::vector<std::uint8_t> findVisibleStrokes(const std::vector<const Stroke*>& strokes, const StrokeBrushes& brushes,
                                             Canvas canvas, const StrokeSettings& settings);

/// CIE L*/100 of an sRGB-encoded colour (spec §9), used by the luminance sort orders.
double strokeLuminance(const glm::vec4& color);

}  // namespace plume::strokes
