#pragma once
/// Pinhole cameras in Blender's convention, and per-frame camera tracks.
///
/// Convention (same as Blender and OpenGL): the camera looks along its local −Z, local +Y is
/// up and +X is right. `cameraToWorld` is the camera's matrix_world. Pixel coordinates put
/// (0,0) at the top-left corner of the top-left pixel; pixel (x,y) has its centre at
/// (x+0.5, y+0.5); +y points down the image.
///
/// Field of view: `fovDeg` is the full angle across the *fit axis*: with SensorFit::Auto the
/// larger image dimension (Blender's default), Horizontal the width, Vertical the height.
/// A Blender focal length f and sensor size s give fovDeg = 2·atan(s / 2f).
/// Lens shift is Blender's shift_x/shift_y: in units of the fit axis's image dimension (the
/// larger one with SensorFit::Auto, as in Blender), +x right, +y up.
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "scene/mesh.h"
#include "util/image.h"

namespace plume::scene {

enum class SensorFit { Auto, Horizontal, Vertical };

using plume::kMaxImageSide;  // util/image.h: the largest image side a camera may ask for

struct Camera {
  glm::dmat4 cameraToWorld{1.0};
  double fovDeg = 39.6;  ///< full field of view across the fit axis, degrees, (0, 180)
  SensorFit fit = SensorFit::Auto;
  glm::dvec2 shift{0.0};  ///< Blender lens shift, units of the fit axis's image dimension
  int width = 512;        ///< pixels
  int height = 512;       ///< pixels
  double clipNear = 0.01;
  double clipFar = 1e4;

  /// Camera at `position` looking at `target` with the given up vector and vertical FOV.
  /// Throws InputError when the up vector is zero or parallel to the view, or FOV is not in (0,180).
  static Camera lookAt(const glm::dvec3& position, const glm::dvec3& target, const glm::dvec3& up,
                       double verticalFovDeg, int width, int height);

  /// Throws InputError (with `where` as the key) when the camera is degenerate.
  void validate(const std::string& where = "") const;

  glm::dvec3 position() const { return glm::dvec3(cameraToWorld[3]); }
  glm::dvec3 forward() const { return -glm::normalize(glm::dvec3(cameraToWorld[2])); }
  glm::dvec3 up() const { return glm::normalize(glm::dvec3(cameraToWorld[1])); }
  glm::dvec3 right() const { return glm::normalize(glm::dvec3(cameraToWorld[0])); }
  glm::dmat4 worldToCamera() const;

  /// Half-extents of the image plane at unit distance: (tan(hfov/2), tan(vfov/2)).
  glm::dvec2 tanHalfExtent() const;
  /// Offset of the image centre on the unit-distance plane caused by lens shift.
  glm::dvec2 shiftOffset() const;

  /// World-space ray through image position (px, py) in pixels (direction normalised).
  Ray ray(double px, double py) const;
  /// Projects a world point: (px, py, depth along the view axis); nullopt behind the camera.
  std::optional<glm::dvec3> project(const glm::dvec3& world) const;
};

/// Cameras over a frame range: one per frame, or keyframes interpolated linearly
/// (position and target/up via quaternion slerp of the orientation, FOV linearly).
class CameraTrack {
 public:
  CameraTrack() = default;
  explicit CameraTrack(Camera fixed);
  /// Explicit camera per frame: frames[i] is the camera of frame firstFrame + i.
  static CameraTrack perFrame(int firstFrame, std::vector<Camera> cameras);
  /// Keyframed camera: (frame, camera) pairs sorted by frame; held constant outside.
  static CameraTrack keyframed(std::vector<std::pair<int, Camera>> keys);

  /// Camera at a (possibly fractional) frame.
  Camera at(double frame) const;
  bool animated() const { return keys_.size() > 1; }
  /// Applies `f` to every stored camera (e.g. to set the resolution).
  template <typename F>
  void forEach(F&& f) {
    for (auto& [frame, cam] : keys_) f(cam);
  }

 private:
  std::vector<std::pair<int, Camera>> keys_;
  bool stepwise_ = false;  ///< per-frame cameras: nearest-lower frame, no interpolation
};

}  // namespace plume::scene
