#include "scene/light.h"

#include <algorithm>

#include "util/error.h"

namespace plume::scene {

LightTrack LightTrack::keyframed(std::vector<std::pair<int, Light>> keys) {
  if (keys.empty()) throw InputError("light track has no keyframes");
  std::stable_sort(keys.begin(), keys.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (std::size_t i = 1; i < keys.size(); ++i) {
    if (keys[i].first == keys[i - 1].first)
      throw InputError(fmt::format("light '{}' has two keyframes at frame {}", keys[i].second.name, keys[i].first));
    if (keys[i].second.type != keys[0].second.type)
      throw InputError(fmt::format("light '{}' changes type at frame {}", keys[i].second.name, keys[i].first));
  }
  LightTrack track;
  track.keys_ = std::move(keys);
  return track;
}

Light LightTrack::at(double frame) const {
  if (keys_.empty()) return Light{};
  if (keys_.size() == 1 || frame <= keys_.front().first) return keys_.front().second;
  if (frame >= keys_.back().first) return keys_.back().second;
  auto hi =
      std::upper_bound(keys_.begin(), keys_.end(), frame, [](double f, const auto& key) { return f < key.first; });
  const auto lo = hi - 1;
  if (frame == lo->first) return lo->second;
  const Light& a = lo->second;
  const Light& b = hi->second;
  const double s = (frame - lo->first) / double(hi->first - lo->first);

  Light out = a;
  out.position = glm::mix(a.position, b.position, s);
  out.color = glm::mix(a.color, b.color, s);
  out.intensity = glm::mix(a.intensity, b.intensity, s);
  // Normalised lerp; opposite directions have no midpoint, so keep the earlier key's there.
  const glm::dvec3 d = glm::mix(a.direction, b.direction, s);
  const double length = glm::length(d);
  out.direction = length > 1e-12 ? d / length : a.direction;
  return out;
}

}  // namespace plume::scene
