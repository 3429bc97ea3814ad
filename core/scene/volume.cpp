#include "scene/volume.h"

#include <algorithm>
#include <cmath>

namespace plume::scene {
namespace {

/// World box of the cells' outer faces over an inclusive index range.
Box3 worldBoxOfCells(const glm::dmat4& indexToWorld, const glm::ivec3& lo, const glm::ivec3& hi) {
  Box3 box;
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 corner((c & 1) ? hi.x + 0.5 : lo.x - 0.5, (c & 2) ? hi.y + 0.5 : lo.y - 0.5,
                            (c & 4) ? hi.z + 0.5 : lo.z - 0.5);
    box.extend(glm::dvec3(indexToWorld * glm::dvec4(corner, 1.0)));
  }
  return box;
}

}  // namespace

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
  if (any) info.worldBounds = worldBoxOfCells(g.indexToWorld(), info.indexMin, info.indexMax);
  return info;
}

GridInfo describeVectorGrid(const std::string& name, const std::string& channel, const VectorGrid& v,
                            const std::string& gridClass, const std::string& storage) {
  GridInfo info;
  info.name = name;
  info.channel = channel;
  info.type = "vec3";
  info.gridClass = gridClass;
  info.storage = storage;
  info.voxelSize = v.x.voxelSize();
  bool any = false;
  const glm::ivec3 n = v.dims();
  for (int k = 0; k < n.z; ++k)
    for (int j = 0; j < n.y; ++j)
      for (int i = 0; i < n.x; ++i) {
        const glm::dvec3 u = v.at(i, j, k);
        if (!std::isfinite(u.x) || !std::isfinite(u.y) || !std::isfinite(u.z)) {
          ++info.nonFinite;
          continue;
        }
        if (u == glm::dvec3(0.0)) continue;
        const double speed = glm::length(u);
        if (!any) {
          info.minVec = info.maxVec = u;
          info.min = info.max = speed;
          info.indexMin = info.indexMax = glm::ivec3(i, j, k);
          any = true;
        }
        info.minVec = glm::min(info.minVec, u);
        info.maxVec = glm::max(info.maxVec, u);
        info.min = std::min(info.min, speed);
        info.max = std::max(info.max, speed);
        info.indexMin = glm::min(info.indexMin, glm::ivec3(i, j, k));
        info.indexMax = glm::max(info.indexMax, glm::ivec3(i, j, k));
        ++info.activeVoxels;
      }
  if (any) info.worldBounds = worldBoxOfCells(v.x.indexToWorld(), info.indexMin, info.indexMax);
  return info;
}

}  // namespace plume::scene
