#pragma once
/// What an artist paints on an exemplar frame (paper §7.1; spec learning.md §2.1): a colour
/// layer (the colour target), directed strokes (polylines with a width; orientation is the
/// drawing direction, length the arc length), an optional region-label layer and an optional
/// mask.
///
/// Coordinates: stroke vertices are in normalised image coordinates, x right and y down from
/// the top-left pixel centre, divided by (max(W, H) − 1) of the exemplar image (the released
/// code's convention, so its files read unchanged); widths are in the same unit. Images are
/// Plume images (row 0 at the top, floats in [0, 1], sRGB-encoded colour as painted).
#include <filesystem>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include "util/image.h"

namespace plume::learn {

/// One drawn stroke.
struct StrokeAnnotation {
  std::vector<glm::dvec2> points;  ///< ≥ 2 distinct vertices to be usable, in drawing order
  double width = 0.02;             ///< stroke width, normalised like the points, > 0
};

/// The annotations of one exemplar frame.
struct ExemplarAnnotation {
  int frame = 0;
  int width = 0;  ///< exemplar image size in pixels (the colour layer's, or the feature size)
  int height = 0;
  Image color;  ///< RGBA painted colour layer (empty: not painted yet)
  std::vector<StrokeAnnotation> strokes;
  Image regions;  ///< optional region-label layer: RGB(A), each distinct colour one label
  Image mask;     ///< optional single-channel mask in [0, 1] (1 = medium)
  /// For exemplars made from a render (learn/exemplar_from_render.h): the input hash of the
  /// feature frame they were made from, so training can warn when the scene has changed since.
  /// Empty for painted exemplars.
  std::string madeFrom;
};

/// Reads the released code's annotation_NNN.json: an array of {"x": [...], "y": [...],
/// "width": w} (an optional "v" on the first element), or the legacy {"ix", "iy", "w"} with w
/// in pixels of a 1024 image. Throws InputError naming the file and the element's key path.
std::vector<StrokeAnnotation> readReleaseAnnotations(const std::filesystem::path& file);

/// Writes strokes in the released code's array schema (version "1.0" on the first element).
void writeReleaseAnnotations(const std::filesystem::path& file, const std::vector<StrokeAnnotation>& strokes);

}  // namespace plume::learn
