#pragma once
/// The per-frame inputs of stroke generation (paper §9; spec strokes.md §1, §4.1) and their
/// samplers.
///
/// Fields have their own resolution W × H (may differ from the canvas) with row 0 = the top image
/// row; a canvas point p = (x, y) (canvas units, y up, see stroke.h) is addressed through the
/// field's own M_f = max(W, H), so fields and canvas only need the same aspect ratio.
///
/// Sampling (spec §1.1, with one deviation, docs/deviations.md): samplers never return
/// "outside" — beyond the border they repeat the border value.
/// - nearest (colour, width, length, mask, label): the pixel containing p, column
///   i = floor(M_f·x), row from the bottom j = floor(M_f·y), clamped;
/// - bilinear (orientation, velocity): pixel values sit at pixel **centres**
///   ((i + ½)/M_f, (j + ½)/M_f) (the released code puts them on pixel corners, a half-pixel
///   shift of the whole flow), neighbours clamped.
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include "util/error.h"

namespace plume::strokes {

struct StrokeFields {
  int width = 0, height = 0;                      ///< field resolution (pixels), ≥ 1 each
  std::vector<float> color;                       ///< W·H·4 straight RGBA (sRGB-encoded), row 0 = top
  std::vector<float> strokeWidth, strokeLength;   ///< W·H canvas units (fraction of max(W,H)), ≥ 0
  std::vector<float> orientationX, orientationY;  ///< W·H, x right, y UP, unit or 0
  std::vector<float> velocityU, velocityV;        ///< W·H canvas units per second, y up (both empty = static)
  std::vector<float> mask;                        ///< W·H in [0, 1], empty = everywhere 1
  std::vector<int> labels;                        ///< W·H region labels, empty = one region

  /// Throws InputError (with `ctx`'s file/frame, key = the field's name, and the pixel) when a
  /// size is wrong (W·H, colour W·H·4; velocity and mask/labels may be empty), a value is NaN or
  /// infinite, or a width/length is negative.
  void validate(const ErrorContext& ctx) const;
};

/// Samplers over a validated StrokeFields (a view: the fields must outlive it).
class FieldSampler {
 public:
  explicit FieldSampler(const StrokeFields& fields);

  glm::vec4 color(glm::dvec2 p) const;
  float strokeWidth(glm::dvec2 p) const { return fields_->strokeWidth[nearest(p)]; }
  float strokeLength(glm::dvec2 p) const { return fields_->strokeLength[nearest(p)]; }
  float mask(glm::dvec2 p) const { return fields_->mask.empty() ? 1.0f : fields_->mask[nearest(p)]; }
  int label(glm::dvec2 p) const { return fields_->labels.empty() ? 0 : fields_->labels[nearest(p)]; }
  glm::dvec2 orientation(glm::dvec2 p) const { return bilinear(fields_->orientationX, fields_->orientationY, p); }
  /// Zero when the fields have no velocity.
  glm::dvec2 velocity(glm::dvec2 p) const;

  /// Index (row-major, row 0 = top) of the field pixel containing p, clamped.
  std::size_t nearest(glm::dvec2 p) const;

 private:
  glm::dvec2 bilinear(const std::vector<float>& fx, const std::vector<float>& fy, glm::dvec2 p) const;

  const StrokeFields* fields_;
  double m_;
};

}  // namespace plume::strokes
