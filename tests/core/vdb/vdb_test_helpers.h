#pragma once
/// Fixture builders for the VDB tests: raw grids filled from a function of the VDB voxel index,
/// and a log sink that records warnings.
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/vdb_raw_io.h"
#include "util/log.h"

namespace plume::test {

/// Float grid over [origin, origin + dims) with value f(x, y, z) at VDB voxel (x, y, z).
inline scene::VdbRawGrid scalarGrid(const std::string& name, glm::ivec3 origin, glm::ivec3 dims,
                                    const std::function<float(int, int, int)>& f,
                                    const glm::dmat4& indexToWorld = glm::scale(glm::dmat4(1.0), glm::dvec3(0.1))) {
  scene::VdbRawGrid g;
  g.name = name;
  g.origin = origin;
  g.dims = dims;
  g.indexToWorld = indexToWorld;
  for (int z = 0; z < dims.z; ++z)
    for (int y = 0; y < dims.y; ++y)
      for (int x = 0; x < dims.x; ++x) g.values.push_back(f(origin.x + x, origin.y + y, origin.z + z));
  return g;
}

/// Vec3 grid over [origin, origin + dims) with value f(x, y, z) at VDB voxel (x, y, z).
inline scene::VdbRawGrid vectorGrid(const std::string& name, glm::ivec3 origin, glm::ivec3 dims,
                                    const std::function<glm::dvec3(int, int, int)>& f,
                                    const std::string& gridClass = "unknown",
                                    const glm::dmat4& indexToWorld = glm::scale(glm::dmat4(1.0), glm::dvec3(0.1))) {
  scene::VdbRawGrid g;
  g.name = name;
  g.components = 3;
  g.gridClass = gridClass;
  g.origin = origin;
  g.dims = dims;
  g.indexToWorld = indexToWorld;
  for (int z = 0; z < dims.z; ++z)
    for (int y = 0; y < dims.y; ++y)
      for (int x = 0; x < dims.x; ++x) {
        const glm::dvec3 v = f(origin.x + x, origin.y + y, origin.z + z);
        g.values.insert(g.values.end(), {float(v.x), float(v.y), float(v.z)});
      }
  return g;
}

/// Records log messages at warning level and above while alive.
class WarningCapture {
 public:
  WarningCapture() {
    previous_ = log::setSink([this](log::Level level, std::string_view message) {
      if (level < log::Level::Warning) return;
      std::lock_guard<std::mutex> lock(mutex_);
      messages_.emplace_back(message);
    });
  }
  ~WarningCapture() { log::setSink(previous_); }
  WarningCapture(const WarningCapture&) = delete;
  WarningCapture& operator=(const WarningCapture&) = delete;

  std::string all() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::string s;
    for (const auto& m : messages_) s += m + "\n";
    return s;
  }
  std::size_t count() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return messages_.size();
  }

 private:
  log::Sink previous_;
  mutable std::mutex mutex_;
  std::vector<std::string> messages_;
};

}  // namespace plume::test
