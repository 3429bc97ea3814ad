#include "scene/surface_source.h"

#include <cmath>
#include <map>
#include <mutex>

#include <glm/gtc/constants.hpp>

#include "scene/vdb_source.h"

namespace plume::scene {
namespace {

class ObjSurface final : public SurfaceSource {
 public:
  ObjSurface(std::string path, const glm::dmat4& transform, bool sequence, int offset)
      : path_(std::move(path)), transform_(transform), sequence_(sequence), offset_(offset) {}

  std::string describe() const override { return fmt::format("{} {}", sequence_ ? "OBJ sequence" : "OBJ", path_); }
  bool animated() const override { return sequence_; }

  TriangleMesh mesh(int frame) const override {
    int key = sequence_ ? frame : 0;
    {
      std::lock_guard lock(mutex_);
      if (auto it = cache_.find(key); it != cache_.end()) return it->second;
    }
    std::filesystem::path file = sequence_ ? expandFramePattern(path_, frame + offset_) : std::filesystem::path(path_);
    TriangleMesh m;
    try {
      m = loadObj(file);
    } catch (InputError& e) {
      ErrorContext ctx = e.context();
      ctx.frame = frame;
      throw InputError(e.message(), ctx);
    }
    m.transform(transform_);
    std::lock_guard lock(mutex_);
    if (cache_.size() > 8) cache_.clear();
    cache_[key] = m;
    return m;
  }

 private:
  std::string path_;
  glm::dmat4 transform_;
  bool sequence_;
  int offset_;
  mutable std::mutex mutex_;
  mutable std::map<int, TriangleMesh> cache_;
};

class ProceduralSurface final : public SurfaceSource {
 public:
  ProceduralSurface(std::string description, std::function<TriangleMesh(int)> meshAt, bool animated)
      : description_(std::move(description)), meshAt_(std::move(meshAt)), animated_(animated) {}
  std::string describe() const override { return description_; }
  bool animated() const override { return animated_; }
  TriangleMesh mesh(int frame) const override { return meshAt_(frame); }

 private:
  std::string description_;
  std::function<TriangleMesh(int)> meshAt_;
  bool animated_;
};

}  // namespace

std::shared_ptr<const SurfaceSource> makeObjSurface(const std::string& path, const glm::dmat4& transform, bool sequence,
                                                    int fileFrameOffset) {
  return std::make_shared<ObjSurface>(path, transform, sequence, fileFrameOffset);
}

std::shared_ptr<const SurfaceSource> makeProceduralSurface(std::string description,
                                                           std::function<TriangleMesh(int frame)> meshAt,
                                                           bool animated) {
  return std::make_shared<ProceduralSurface>(std::move(description), std::move(meshAt), animated);
}

TriangleMesh makeUvSphere(const glm::dvec3& center, double radius, int rings, int segments) {
  TriangleMesh m;
  const double pi = glm::pi<double>();
  m.positions.push_back(center + glm::dvec3(0, 0, radius));  // north pole
  for (int r = 1; r < rings; ++r) {
    double theta = pi * r / rings;
    for (int s = 0; s < segments; ++s) {
      double phi = 2.0 * pi * s / segments;
      m.positions.push_back(center + radius * glm::dvec3(std::sin(theta) * std::cos(phi),
                                                         std::sin(theta) * std::sin(phi), std::cos(theta)));
    }
  }
  m.positions.push_back(center - glm::dvec3(0, 0, radius));  // south pole
  const unsigned south = unsigned(m.positions.size() - 1);
  auto ringVertex = [&](int r, int s) { return unsigned(1 + (r - 1) * segments + (s % segments)); };
  for (int s = 0; s < segments; ++s) m.triangles.push_back({0u, ringVertex(1, s), ringVertex(1, s + 1)});
  for (int r = 1; r < rings - 1; ++r) {
    for (int s = 0; s < segments; ++s) {
      unsigned a = ringVertex(r, s), b = ringVertex(r + 1, s), c = ringVertex(r + 1, s + 1), d = ringVertex(r, s + 1);
      m.triangles.push_back({a, b, c});
      m.triangles.push_back({a, c, d});
    }
  }
  for (int s = 0; s < segments; ++s)
    m.triangles.push_back({ringVertex(rings - 1, s), south, ringVertex(rings - 1, s + 1)});
  return m;
}

TriangleMesh makeBox(const glm::dvec3& lo, const glm::dvec3& hi) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.positions.push_back({(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z});
  // Faces as quads (outward, counter-clockwise seen from outside).
  const unsigned quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

}  // namespace plume::scene
