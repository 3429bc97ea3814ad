#pragma once
/// What the feature engine computes for a frame, derived from what its consumers read (issue 19,
/// "model only what a scene requires"): a trained style's chosen features and orientation bases,
/// what the stroke stage needs (the mask and, for advection, the velocity), what a user asked to
/// see (`features --channels`, the app's views).
///
/// A FeatureRequest names raw channels and basis fields. planFeatures turns it into the engine's
/// passes through a dependency table — each channel belongs to one pass, each pass needs
/// others — and the scene still decides what exists (featureCatalog: no temperature without a
/// temperature grid, no velocity where nothing moves). A pass computes all of its channels:
///
/// | pass | channels | needs |
/// |---|---|---|
/// | core (always) | transmittance, mask | the extinction march |
/// | light | intensity_r/g/b, intensity_l, intensity_astar, intensity_bstar, intensity_l_tonemapped | light depths, ambient visibility, scattered emission, node radiance, the surface gather |
/// | gradient | intensity_l_gradient | light |
/// | mean free path | mean_free_path | — |
/// | temperature | temperature | — |
/// | object ids | object_id | — |
/// | normals | apparent_normal_x/y/z | camera optical depth, the T̃ spline field's gradient |
/// | curvatures | gaussian_curvature, mean_curvature | camera optical depth, the T̃ spline field's Hessian |
/// | velocity | apparent_relative_velocity_u/v/norm | node screen velocities |
/// | silhouette | silhouette_distance | the context margin's transmittance march |
///
/// Adaptive sampling (adaptive_samples > supersamples) finds its edge pixels from the intensity,
/// so it needs the light pass whatever is requested. Bases need their pair's input channel:
/// intensity_gradient ← intensity_l_tonemapped, silhouette_guided ← silhouette_distance,
/// apparent_normal ← apparent_normal_x/y, apparent_relative_velocity ← the velocity,
/// mean_free_path_gradient ← mean_free_path.
///
/// A channel's values do not depend on which other channels are computed: a subset is bit-identical
/// to the same channels of a full computation (tests/core/features/test_feature_request.cpp).
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "features/feature_catalog.h"
#include "features/feature_settings.h"

namespace plume::features {

struct FeatureRequest {
  bool everything = true;          ///< every channel and basis the scene yields (the default)
  std::set<std::string> channels;  ///< raw channel names (when not everything)
  std::set<std::string> bases;     ///< basis pair names: intensity_gradient, silhouette_guided, …

  /// Every channel and basis (training frames, `features` without --channels).
  static FeatureRequest all();
  /// The named raw channels and bases: a basis by its pair (`silhouette_guided`) or by a field
  /// (`silhouette_guided_perp`, `silhouette_guided_para`). Throws InputError for a name the
  /// engine does not know.
  static FeatureRequest of(const std::vector<std::string>& channels, const std::vector<std::string>& bases = {});
  /// Names given as one list, each a channel or a basis (`features --channels`).
  static FeatureRequest named(const std::vector<std::string>& names);

  /// Asks for nothing (a request of what a frame lacks, when it lacks nothing).
  bool empty() const { return !everything && channels.empty() && bases.empty(); }
  /// This request and `other` together.
  void add(const FeatureRequest& other);
  /// {"everything": true} or {"channels": […], "bases": […]}.
  nlohmann::json toJson() const;
};

/// One catalog channel in a plan: computed or skipped, and why.
struct ChannelPlan {
  std::string name;
  bool computed = false;
  std::string reason;
};

/// The engine's passes for a request on a scene, with every channel's decision.
struct FeaturePlan {
  bool light = false;
  bool gradient = false;
  bool meanFreePath = false;
  bool temperature = false;
  bool objectId = false;
  bool normals = false;
  bool curvatures = false;
  bool geometry() const { return normals || curvatures; }  ///< either needs the camera's optical depth
  bool velocity = false;
  bool silhouette = false;
  std::set<std::string> basisPairs;  ///< pairs to compute and smooth
  std::vector<ChannelPlan> channels;  ///< every raw channel and basis field of the catalog

  bool computes(const std::string& channel) const;
  /// The layers a frame computed by this plan holds: raw channel names and `<basis>.x/.y`.
  std::set<std::string> layers() const;
  /// {"computed": {name: why}, "skipped": {name: why}} — for `features --list` and run.json.
  nlohmann::json toJson() const;
};

/// The passes `request` needs on a scene with this catalog and these settings.
/// (`catalog`: featureCatalog of the scene, which decides what exists.)
FeaturePlan planFeatures(const FeatureRequest& request, const FeatureSettings& settings,
                         const std::vector<ChannelEntry>& catalog);

/// The raw channel names every pass of the engine can output, in catalog order.
const std::vector<std::string>& knownChannels();
/// The basis pair names (§5.4), in catalog order.
const std::vector<std::string>& knownBasisPairs();

}  // namespace plume::features
