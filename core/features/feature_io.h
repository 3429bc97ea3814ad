#pragma once
/// The feature cache on disk and the feature views: one multi-channel EXR per frame with named
/// channels (32-bit float, linear, row 0 at the top) plus a JSON sidecar with the metadata, and
/// colour-mapped PNG previews of each channel (the "feature views" the app paints over).
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "features/frame_features.h"
#include "util/image.h"
#include "util/json_reader.h"

namespace plume::features {

/// File names of a frame in a feature folder: features_0042.exr / .json.
std::filesystem::path featureImagePath(const std::filesystem::path& dir, int frame);
std::filesystem::path featureMetadataPath(const std::filesystem::path& dir, int frame);
/// A view's preview picture in a feature folder: preview_<view>_0042.png (view: a channel, a
/// basis, or "intensity").
std::filesystem::path featurePreviewPath(const std::filesystem::path& dir, const std::string& view, int frame);

/// Writes the frame's channels (sorted by name) as one EXR and `metadata` plus the frame's
/// size, channel list and stage timings as the JSON sidecar. Both atomically.
void writeFeatureFrame(const std::filesystem::path& dir, const FrameFeatures& features, const json::Json& metadata);

/// Reads a frame written by writeFeatureFrame (channels and size; node fields are not stored):
/// every layer, or those of `layers` the file holds (the others are not decoded).
/// Throws InputError naming the file when it is missing, unreadable or inconsistent.
FrameFeatures readFeatureFrame(const std::filesystem::path& dir, int frame, json::Json* metadata = nullptr,
                               const std::set<std::string>* layers = nullptr);

/// How a channel is shown: signed channels (normals, curvatures, velocities, silhouette
/// distance) on a diverging map symmetric about 0, the others on a sequential map, both over
/// robust ranges (the 1st–99th percentile of the finite values inside the mask).
enum class ColorMap { Sequential, Diverging };
ColorMap colorMapFor(const std::string& channel);

/// The value range a channel's preview maps onto [0, 1] of its colour map (for legends).
struct PreviewRange {
  ColorMap map = ColorMap::Sequential;
  double lo = 0.0;  ///< value at the map's first colour (−hi for diverging maps)
  double hi = 1.0;  ///< value at its last colour, > lo
};
PreviewRange previewRange(const FrameFeatures& features, const std::string& channel);

/// The colour of map position t ∈ [0, 1] (clamped), RGB in [0, 1] — the same stops
/// previewChannel uses, so a legend drawn from it matches the view.
glm::dvec3 colorMapColor(ColorMap map, double t);

/// An RGB preview of one channel (values in [0,1], sRGB-ready), W×H×3.
Image previewChannel(const FrameFeatures& features, const std::string& channel);
/// The intensity channels tone-mapped to sRGB: Reinhard on the luminance normalised by its
/// 99th percentile inside the mask, hue preserved.
Image previewIntensity(const FrameFeatures& features);

/// A line-integral-convolution view of the basis field `<basis>.x/.y` (x right, y up): per-pixel
/// white noise averaged along the field's streamlines over ±`length` pixels, so the texture
/// runs along the field; the hue shows the direction (0° = right, red; 90° = up, yellow-green;
/// a colour wheel), outside the mask dimmed to 40 %, flat grey where the field is zero.
Image previewBasis(const FrameFeatures& features, const std::string& basis, int length = 12);

/// Writes preview_<channel>_NNNN.png for every scalar channel, preview_intensity_NNNN.png and
/// preview_<basis>_NNNN.png (LIC) for every basis field.
/// Returns the written paths.
std::vector<std::filesystem::path> writeFeaturePreviews(const std::filesystem::path& dir,
                                                        const FrameFeatures& features);

}  // namespace plume::features
