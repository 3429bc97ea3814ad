#pragma once
/// Which feature channels a scene yields, and why (`plume-cli features --list`). "Model only
/// what the scene requires": no temperature without a temperature grid, no velocity where
/// nothing can move on screen, no surface pass without surfaces.
#include <string>
#include <vector>

#include "scene/scene.h"

namespace plume::features {

struct ChannelEntry {
  std::string name;
  std::string paper;    ///< paper section / equation
  std::string meaning;  ///< one sentence
  bool yielded = false;
  std::string reason;  ///< why it is (not) computed for this scene
};

/// Every channel the engine knows, marked yielded or not for this scene, in a stable order.
std::vector<ChannelEntry> featureCatalog(const scene::Scene& scene);

}  // namespace plume::features
