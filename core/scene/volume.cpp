#include "scene/volume.h"

#include <algorithm>
#include <cmath>

namespace plume::scene {

GridInfo describeDenseGrid(const std::string& name, const std::string& channel, const DenseGrid& g,
                           const std::string& gridClass, const std::string& storage) {
  GridInfo info;
  info.name = name;
  info.channel = channel;
  info.type = "float";
  info.gridClass = gridClass;
  info.storage = storage;
  info.voxelSize = g.voxelSize();
  const glm::ivec3 n = g.dims();
  const float bg = g.background();
  bool any = false;
  for (int k = 0; k < n.z; ++k)
    for (int j = 0; j < n.y; ++j)
      for (int i = 0; i < n.x; ++i) {
        const float v = g.at(i, j, k);
        if (!std::isfinite(v)) {
          ++info.nonFinite;
          continue;
        }
        if (v == bg) continue;
        if (!any) {
          info.min = info.max = v;
          info.indexMin = info.indexMax = glm::ivec3(i, j, k);
          any = true;
        }
        info.min = std::min(info.min, double(v));
        info.max = std::max(info.max, double(v));
        info.indexMin = glm::min(info.indexMin, glm::ivec3(i, j, k));
        info.indexMax = glm::max(info.indexMax, glm::ivec3(i, j, k));
        ++info.activeVoxels;
      }
  if (any) {
    for (int c = 0; c < 8; ++c) {
      const glm::dvec3 corner((c & 1) ? info.indexMax.x + 0.5 : info.indexMin.x - 0.5,
                              (c & 2) ? info.indexMax.y + 0.5 : info.indexMin.y - 0.5,
                              (c & 4) ? info.indexMax.z + 0.5 : info.indexMin.z - 0.5);
      info.worldBounds.extend(glm::dvec3(g.indexToWorld() * glm::dvec4(corner, 1.0)));
    }
  }
  return info;
}

}  // namespace plume::scene
