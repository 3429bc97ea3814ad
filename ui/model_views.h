#pragma once
/// What the style transfers to an exemplar frame, as views beside the feature views, so the
/// artist sees where the model disagrees with what was painted: the transferred colour, the
/// stroke width and length through the colour map (with their legends), the orientation as a
/// line-integral view or arrows. Made from the transferred attributes of the frame's quick
/// preview (project::FramePreview::attributes).
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "features/frame_features.h"
#include "learn/transfer.h"
#include "ui/feature_views.h"

namespace plume::ui {

/// The model views' names, in menu order: model_colour, model_width, model_length, model_orientation.
const std::vector<std::string>& modelViewNames();
bool isModelView(const std::string& name);

struct ModelViews {
  int frame = 0;
  std::uint64_t version = 0;  ///< of the preview they were made from
  /// The attributes as channels (model_width, model_length, model_orientation.x/.y, mask), for
  /// arrows and the values under the cursor.
  std::shared_ptr<const features::FrameFeatures> fields;
  std::map<std::string, std::shared_ptr<const FeatureView>> views;
};

/// Makes every model view of `frame`. `mask` (the frame's medium mask, W·H) may be empty.
ModelViews makeModelViews(int frame, std::uint64_t version, const learn::TransferredFields& attributes,
                          const std::vector<float>& mask);

}  // namespace plume::ui
