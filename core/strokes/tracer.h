#pragma once
/// Centre-line tracing and stroke assembly from one anchor (paper §9; spec strokes.md §5).
///
/// From the anchor c two half-strokes are traced along ±R(θ)·o(p) (o the bilinear orientation,
/// R(θ) a clockwise rotation by the anchor's angular jitter) with TVD-RK3 steps whose dt is
/// bisected until the step's chord length is h ± a·h (h = stroke_step_length, a = its accuracy).
/// Each half stops when its arc length reaches half the running mean of length × length_factor
/// along the path, at a mask < ½ or region-label change (the point that crossed is kept), when
/// the field is (near) zero (dt would exceed 1e4) or non-finite; it is discarded whole when the
/// bisection converges without an acceptable step (an abrupt change of the field).
#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>

#include "strokes/fields.h"
#include "strokes/raster.h"
#include "strokes/stroke.h"
#include "strokes/stroke_settings.h"

namespace plume::strokes {

/// The six random values of an anchor, uniform in [0, 1), drawn once from hash(seed, anchor id)
/// (spec §3). They are stored unscaled and scaled by the current settings when used:
/// r0 → angle (2u − 1)·angular_random_offset_deg·random_offset_factor, r1/r2 → length/width
/// jitter (2u − 1)·max, r3 → brush variant, r4/r5 → texture start/end offsets u·max.
using AnchorRandoms = std::array<float, 6>;
AnchorRandoms anchorRandoms(const StrokeSettings& settings, std::uint64_t anchorId);

/// One half-stroke: points from the start (included) and its arc length.
struct HalfStroke {
  std::vector<glm::dvec2> points;
  double length = 0.0;
};

/// Traces one half-stroke from `start` in direction `sign` (±1) with rotation `thetaRad` and
/// target-length multiplier `k` (= ½·length_factor·(1 − jitter)); `label0` is the anchor's region.
HalfStroke traceHalfStroke(const FieldSampler& fields, const StrokeSettings& settings, glm::dvec2 start, double sign,
                           double thetaRad, double k, int label0);

/// Builds the stroke of the anchor at `position` (spec §5.1) into `out`; false when the anchor
/// is degenerate: outside the mask (< ½), zero width, or fewer than two centre-line points.
/// `brush` gives the tile aspect (for the length level) and the counts of variants and levels.
bool buildStroke(const FieldSampler& fields, const StrokeSettings& settings, const BrushAtlas& brush,
                 glm::vec2 position, const AnchorRandoms& random, std::uint64_t anchorId, Stroke& out);

}  // namespace plume::strokes
