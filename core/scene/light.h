#pragma once
/// Lights: point, directional (sun) and ambient (uniform world light), optionally per frame.
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace plume::scene {

enum class LightType {
  Point,        ///< radiant intensity `color × intensity` from `position`
  Directional,  ///< parallel light travelling along `direction` (a sun), irradiance `color × intensity`
  Ambient,      ///< uniform radiance `color × intensity` from every direction (world light)
};

struct Light {
  std::string name;
  LightType type = LightType::Point;
  glm::dvec3 position{0.0};              ///< world units (point)
  glm::dvec3 direction{0.0, 0.0, -1.0};  ///< unit vector the light travels along (directional)
  glm::dvec3 color{1.0};                 ///< linear RGB
  double intensity = 1.0;                ///< scalar multiplier of colour
  bool inverseSquare = false;            ///< point lights: 1/r² falloff (off: constant, as the paper's scenes)

  glm::dvec3 radiance() const { return color * intensity; }
};

/// A light that may change per frame: keys sorted by frame, linear interpolation between keys.
class LightTrack {
 public:
  LightTrack() = default;
  explicit LightTrack(Light fixed) { keys_.push_back({0, std::move(fixed)}); }
  static LightTrack keyframed(std::vector<std::pair<int, Light>> keys);
  Light at(double frame) const;
  const Light& first() const { return keys_.front().second; }
  bool animated() const { return keys_.size() > 1; }

 private:
  std::vector<std::pair<int, Light>> keys_;
};

}  // namespace plume::scene
