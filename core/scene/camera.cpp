#include "scene/camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/gtc/quaternion.hpp>

#include "util/error.h"

namespace plume::scene {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

bool finite(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

/// The fit axis Blender uses for a sensor fit and image size (true: horizontal).
bool fitsHorizontally(SensorFit fit, int width, int height) {
  switch (fit) {
    case SensorFit::Horizontal: return true;
    case SensorFit::Vertical: return false;
    case SensorFit::Auto: break;
  }
  return width >= height;
}

/// Rigid camera frame: orthonormal axes (Gram–Schmidt on the matrix columns, forward kept
/// exact) and the position. Cameras with scaled or slightly skewed matrices still give a
/// consistent pinhole model for ray() and project().
struct Frame {
  glm::dvec3 right, up, back, position;
};

Frame rigidFrame(const glm::dmat4& m) {
  Frame f;
  f.back = glm::normalize(glm::dvec3(m[2]));
  glm::dvec3 up = glm::dvec3(m[1]);
  f.up = glm::normalize(up - glm::dot(up, f.back) * f.back);
  f.right = glm::cross(f.up, f.back);
  f.position = glm::dvec3(m[3]);
  return f;
}

glm::dmat4 frameMatrix(const glm::dvec3& right, const glm::dvec3& up, const glm::dvec3& back,
                       const glm::dvec3& position) {
  glm::dmat4 m(1.0);
  m[0] = glm::dvec4(right, 0.0);
  m[1] = glm::dvec4(up, 0.0);
  m[2] = glm::dvec4(back, 0.0);
  m[3] = glm::dvec4(position, 1.0);
  return m;
}

}  // namespace

Camera Camera::lookAt(const glm::dvec3& position, const glm::dvec3& target, const glm::dvec3& up, double verticalFovDeg,
                      int width, int height) {
  const glm::dvec3 view = target - position;
  const double viewLength = glm::length(view);
  if (!finite(position) || !finite(target) || !(viewLength > 0.0))
    throw InputError(
        fmt::format("camera target equals the camera position ({}, {}, {})", position.x, position.y, position.z));
  const double upLength = glm::length(up);
  if (!finite(up) || !(upLength > 0.0)) throw InputError("camera up vector is zero");
  const glm::dvec3 forward = view / viewLength;
  const glm::dvec3 side = glm::cross(forward, up / upLength);
  if (glm::length(side) < 1e-9) throw InputError("camera up vector is parallel to the viewing direction");
  Camera cam;
  const glm::dvec3 right = glm::normalize(side);
  cam.cameraToWorld = frameMatrix(right, glm::cross(right, forward), -forward, position);
  cam.fovDeg = verticalFovDeg;
  cam.fit = SensorFit::Vertical;
  cam.width = width;
  cam.height = height;
  cam.validate();
  return cam;
}

void Camera::validate(const std::string& where) const {
  auto fail = [&](const std::string& message) { throw InputError(message, {.key = where}); };
  if (width <= 0 || height <= 0) fail(fmt::format("camera image size {}x{} is empty", width, height));
  if (width > kMaxImageSide || height > kMaxImageSide)
    fail(fmt::format("camera image size {}x{} is over {} pixels a side", width, height, kMaxImageSide));
  if (!std::isfinite(fovDeg) || fovDeg <= 0.0 || fovDeg >= 180.0)
    fail(fmt::format("camera field of view {} degrees is outside (0, 180)", fovDeg));
  if (!std::isfinite(shift.x) || !std::isfinite(shift.y)) fail("camera lens shift is not finite");
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(cameraToWorld[c][r])) fail("camera matrix has non-finite entries");
  const glm::dvec3 x(cameraToWorld[0]), y(cameraToWorld[1]), z(cameraToWorld[2]);
  const double lx = glm::length(x), ly = glm::length(y), lz = glm::length(z);
  if (!(lx > 1e-12) || !(ly > 1e-12) || !(lz > 1e-12)) fail("camera matrix has a zero axis");
  const double skew = std::max({std::abs(glm::dot(x, y)) / (lx * ly), std::abs(glm::dot(y, z)) / (ly * lz),
                                std::abs(glm::dot(x, z)) / (lx * lz)});
  if (skew > 1e-3) fail(fmt::format("camera matrix axes are not orthogonal (largest axis cosine {:.3g})", skew));
  if (glm::dot(glm::cross(x, y), z) <= 0.0) fail("camera matrix is mirrored (left-handed axes)");
  if (!(clipNear > 0.0) || !(clipFar > clipNear) || !std::isfinite(clipFar))
    fail(fmt::format("camera clip range [{}, {}] is not 0 < near < far", clipNear, clipFar));
}

glm::dmat4 Camera::worldToCamera() const {
  const Frame f = rigidFrame(cameraToWorld);
  glm::dmat4 m(1.0);
  // Rows of the rotation are the camera axes; translation is −Rᵀ·position.
  for (int c = 0; c < 3; ++c) {
    m[c][0] = f.right[c];
    m[c][1] = f.up[c];
    m[c][2] = f.back[c];
  }
  m[3] = glm::dvec4(-glm::dot(f.right, f.position), -glm::dot(f.up, f.position), -glm::dot(f.back, f.position), 1.0);
  return m;
}

glm::dvec2 Camera::tanHalfExtent() const {
  const double t = std::tan(0.5 * fovDeg * kDegToRad);
  const double aspect = double(width) / double(height);
  if (fitsHorizontally(fit, width, height)) return {t, t / aspect};
  return {t * aspect, t};
}

glm::dvec2 Camera::shiftOffset() const {
  // Blender expresses shift in units of the fit axis's image dimension (the larger one with
  // Auto); on the unit-distance plane that dimension spans 2·tan(fov/2).
  const double fullExtent = 2.0 * std::tan(0.5 * fovDeg * kDegToRad);
  return shift * fullExtent;
}

Ray Camera::ray(double px, double py) const {
  const glm::dvec2 half = tanHalfExtent();
  const glm::dvec2 offset = shiftOffset();
  const double ndcX = 2.0 * px / double(width) - 1.0;
  const double ndcY = 1.0 - 2.0 * py / double(height);
  const glm::dvec3 local(ndcX * half.x + offset.x, ndcY * half.y + offset.y, -1.0);
  const Frame f = rigidFrame(cameraToWorld);
  Ray r;
  r.origin = f.position;
  r.dir = glm::normalize(local.x * f.right + local.y * f.up + local.z * f.back);
  return r;
}

std::optional<glm::dvec3> Camera::project(const glm::dvec3& world) const {
  const Frame f = rigidFrame(cameraToWorld);
  const glm::dvec3 q = world - f.position;
  const double depth = -glm::dot(q, f.back);
  if (!(depth > 0.0)) return std::nullopt;
  const glm::dvec2 half = tanHalfExtent();
  const glm::dvec2 offset = shiftOffset();
  const double planeX = glm::dot(q, f.right) / depth;
  const double planeY = glm::dot(q, f.up) / depth;
  const double ndcX = (planeX - offset.x) / half.x;
  const double ndcY = (planeY - offset.y) / half.y;
  return glm::dvec3(0.5 * (ndcX + 1.0) * width, 0.5 * (1.0 - ndcY) * height, depth);
}

CameraTrack::CameraTrack(Camera fixed) {
  keys_.push_back({0, std::move(fixed)});
}

CameraTrack CameraTrack::perFrame(int firstFrame, std::vector<Camera> cameras) {
  if (cameras.empty()) throw InputError("camera track has no cameras");
  CameraTrack track;
  track.stepwise_ = true;
  track.keys_.reserve(cameras.size());
  for (std::size_t i = 0; i < cameras.size(); ++i) track.keys_.push_back({firstFrame + int(i), std::move(cameras[i])});
  return track;
}

CameraTrack CameraTrack::keyframed(std::vector<std::pair<int, Camera>> keys) {
  if (keys.empty()) throw InputError("camera track has no keyframes");
  std::stable_sort(keys.begin(), keys.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (std::size_t i = 1; i < keys.size(); ++i)
    if (keys[i].first == keys[i - 1].first)
      throw InputError(fmt::format("camera track has two keyframes at frame {}", keys[i].first));
  CameraTrack track;
  track.keys_ = std::move(keys);
  return track;
}

Camera CameraTrack::at(double frame) const {
  if (keys_.empty()) return Camera{};
  if (keys_.size() == 1 || frame <= keys_.front().first) return keys_.front().second;
  if (frame >= keys_.back().first) return keys_.back().second;
  // First key strictly after `frame`; the interval is [hi−1, hi).
  auto hi =
      std::upper_bound(keys_.begin(), keys_.end(), frame, [](double f, const auto& key) { return f < key.first; });
  const auto lo = hi - 1;
  if (stepwise_ || frame == lo->first) return lo->second;
  const Camera& a = lo->second;
  const Camera& b = hi->second;
  const double s = (frame - lo->first) / double(hi->first - lo->first);

  const Frame fa = rigidFrame(a.cameraToWorld);
  const Frame fb = rigidFrame(b.cameraToWorld);
  glm::dquat qa = glm::quat_cast(glm::dmat3(fa.right, fa.up, fa.back));
  glm::dquat qb = glm::quat_cast(glm::dmat3(fb.right, fb.up, fb.back));
  if (glm::dot(qa, qb) < 0.0) qb = -qb;
  const glm::dmat3 r = glm::mat3_cast(glm::normalize(glm::slerp(qa, qb, s)));

  Camera out = a;
  out.cameraToWorld = frameMatrix(r[0], r[1], r[2], glm::mix(fa.position, fb.position, s));
  out.fovDeg = glm::mix(a.fovDeg, b.fovDeg, s);
  out.shift = glm::mix(a.shift, b.shift, s);
  out.clipNear = glm::mix(a.clipNear, b.clipNear, s);
  out.clipFar = glm::mix(a.clipFar, b.clipFar, s);
  return out;
}

}  // namespace plume::scene
