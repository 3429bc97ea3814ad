#pragma once
/// Tiny synthetic scenes for the feature tests, built directly as typed structs.
#include <memory>
#include <string>
#include <vector>

#include "features/feature_settings.h"
#include "scene/scene.h"

namespace plume::test {

/// A volume source that returns the same frame for every frame number.
class FixedVolumeSource : public scene::VolumeSource {
 public:
  explicit FixedVolumeSource(scene::VolumeFrame frame) : frame_(std::move(frame)) {}
  std::string describe() const override { return "fixed test volume"; }
  scene::VolumeFrame load(int frame, const RunContext&) const override {
    scene::VolumeFrame f = frame_;
    f.frame = frame;
    return f;
  }
  std::vector<scene::GridInfo> inspect(int, const RunContext&) const override { return {}; }
  std::vector<std::string> channels() const override {
    std::vector<std::string> out;
    for (const auto& [name, grid] : frame_.scalars) out.push_back(name);
    return out;
  }

 private:
  scene::VolumeFrame frame_;
};

/// Grid of `dims` cells of edge `h` whose node (0,0,0) sits at `origin`.
/// The cheap settings the truth tests run on: the draft preset's steps at full render scale, so
/// every pixel is marched (the truths are per pixel).
inline features::FeatureSettings truthSettings() {
  features::FeatureSettings s = features::presetSettings("draft");
  s.renderScale = 1.0;
  return s;
}

inline scene::DenseGrid makeGrid(glm::ivec3 dims, double h, glm::dvec3 origin, float value) {
  glm::dmat4 m(1.0);
  m[0][0] = m[1][1] = m[2][2] = h;
  m[3] = glm::dvec4(origin, 1.0);
  scene::DenseGrid g(dims, m, 0.0f);
  for (float& v : g.data()) v = value;
  return g;
}

/// A scene around one volume frame with a camera looking from `eye` at `target`.
inline scene::Scene makeVolumeScene(scene::VolumeFrame frame, glm::dvec3 eye, glm::dvec3 target, int width, int height,
                                    double fovDeg = 30.0) {
  scene::Scene s;
  s.name = "test";
  s.volume = std::make_shared<FixedVolumeSource>(std::move(frame));
  glm::dvec3 forward = glm::normalize(target - eye);
  glm::dvec3 up = std::abs(forward.z) > 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
  s.camera = scene::CameraTrack(scene::Camera::lookAt(eye, target, up, fovDeg, width, height));
  return s;
}

inline scene::Light directionalLight(glm::dvec3 dir, glm::dvec3 color, double intensity) {
  scene::Light l;
  l.name = "sun";
  l.type = scene::LightType::Directional;
  l.direction = glm::normalize(dir);
  l.color = color;
  l.intensity = intensity;
  return l;
}

inline scene::Light ambientLight(glm::dvec3 color) {
  scene::Light l;
  l.name = "world";
  l.type = scene::LightType::Ambient;
  l.color = color;
  return l;
}

}  // namespace plume::test
