#pragma once
/// Densification of stroke annotations into dense orientation, width and length maps (spec
/// learning.md §2.2–2.4, guards §2.6).
///
/// Per stroke (m distinct vertices P_i): chord-length parameters t_i ∈ [0, 1]; x(t) and y(t)
/// interpolated with degree min(m − 1, 3) — the segment, the quadratic, the cubic through the
/// points, and for m ≥ 5 the not-a-knot cubic spline (FITPACK's interpolating spline with
/// interior knots t_2 … t_{m−3}); 2m samples at uniform parameters; tangent by the central
/// difference ±0.001 in t (one-sided at the ends, in drawing direction), normalised (eps
/// 1e-10); length = arc length of the resampled polyline; every sample carries the stroke's
/// width and length. The samples (at most maxSamples, a seeded subset beyond) are the centres of
/// multiquadric radial basis functions φ(r) = √((r/ε)² + 1), ε the average node spacing
/// (Π nonzero extents / N)^(1/#nonzero), one interpolant per target (u_x, u_y, L, W), weights
/// solving (Φ − smooth·I)c = y by LU. Evaluated at half resolution and bilinearly upsampled
/// (OpenCV INTER_LINEAR semantics), as the released code does, or at every pixel.
/// Orientation is normalised (eps 1e-10); width and length are clipped to [3/max(W, H), 10].
///
/// Guards: vertices closer than 1e-9 to their predecessor are dropped; strokes with fewer than
/// 2 distinct vertices or a non-positive width are skipped with a warning; coincident centres
/// (strokes sharing a vertex) are merged, their targets averaged, with a warning. No usable
/// stroke: InputError.
#include <string>
#include <vector>

#include "learn/annotation.h"
#include "util/error.h"
#include "util/run_context.h"

namespace plume::learn {

struct DensifySettings {
  /// Most RBF centres; a seeded random subset beyond (default 1000, the released code's).
  int maxSamples = 1000;
  /// Diagonal shift of Φ, ≥ 0 (default 1e-9; subtracted, as SciPy's Rbf does).
  double smooth = 1e-9;
  /// Evaluate at ⌊W/2⌋ × ⌊H/2⌋ and upsample (default true, the released code's); false: every pixel.
  bool halfResolution = true;
  /// Lower clip of width and length in pixels of the longer side (default 3).
  double minPixels = 3.0;
  /// Upper clip of width and length in normalised units (default 10).
  double maxValue = 10.0;
  std::uint64_t seed = 0;  ///< subset seed

  /// Throws InputError naming the first member out of range.
  void validate() const;
};

/// One stroke resampled (spec §2.2), in normalised image coordinates (y down).
struct StrokeSamples {
  std::vector<glm::dvec2> positions;
  std::vector<glm::dvec2> tangents;  ///< unit, drawing direction, y down
  double length = 0.0;               ///< arc length of the resampled polyline
  double width = 0.0;
};

/// Resamples one stroke; returns false (and says why in *reason) when it has fewer than two
/// distinct vertices or a non-positive width.
bool resampleStroke(const StrokeAnnotation& stroke, StrokeSamples& out, std::string* reason = nullptr);

/// Dense maps at W × H, row 0 at the top.
struct DenseAnnotation {
  int width = 0;
  int height = 0;
  std::vector<float> orientationX;  ///< unit orientation, x right
  std::vector<float> orientationY;  ///< y up (the drawn direction with y negated)
  std::vector<float> strokeWidth;   ///< in the annotations' normalised unit
  std::vector<float> strokeLength;  ///< in the annotations' normalised unit
  int strokesUsed = 0;              ///< strokes that passed the guards
  int centres = 0;                  ///< RBF centres after merging and subsetting
  std::vector<std::string> warnings;
};

/// Densifies the strokes of an exemplar of W × H pixels. Throws InputError (with `where`: the
/// exemplar's file and frame) when no stroke is usable, the strokes cannot be interpolated or the
/// size is bad.
DenseAnnotation densifyAnnotations(const std::vector<StrokeAnnotation>& strokes, int width, int height,
                                   const DensifySettings& settings, const RunContext& ctx,
                                   const ErrorContext& where = {});

/// Bilinear resize with OpenCV INTER_LINEAR semantics (source position (d + ½)·s/d' − ½,
/// clamped), one channel, row-major.
std::vector<float> resizeLinear(const std::vector<float>& src, int srcW, int srcH, int dstW, int dstH);

}  // namespace plume::learn
