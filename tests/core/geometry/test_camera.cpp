#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "scene/camera.h"
#include "scene/light.h"
#include "support/test_support.h"
#include "util/error.h"
#include "util/json_reader.h"

using plume::InputError;
using plume::scene::Camera;
using plume::scene::CameraTrack;
using plume::scene::Light;
using plume::scene::LightTrack;
using plume::scene::LightType;
using plume::scene::SensorFit;

namespace {

double angleDeg(const glm::dvec3& a, const glm::dvec3& b) {
  const double c = glm::dot(glm::normalize(a), glm::normalize(b));
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

void checkVec(const glm::dvec3& a, const glm::dvec3& b, double eps) {
  CHECK(a.x == doctest::Approx(b.x).epsilon(eps));
  CHECK(a.y == doctest::Approx(b.y).epsilon(eps));
  CHECK(a.z == doctest::Approx(b.z).epsilon(eps));
}

Camera tiltedCamera(int width, int height, SensorFit fit, glm::dvec2 shift) {
  Camera cam = Camera::lookAt({3.0, -4.0, 2.0}, {0.2, 0.1, 1.0}, {0.0, 0.0, 1.0}, 35.0, width, height);
  cam.fit = fit;
  cam.fovDeg = 42.0;
  cam.shift = shift;
  return cam;
}

}  // namespace

TEST_CASE("camera ray through the image centre is the forward axis") {
  for (auto [w, h] : {std::pair{256, 256}, std::pair{640, 360}, std::pair{300, 500}}) {
    Camera cam = Camera::lookAt({1.0, 2.0, 3.0}, {-2.0, 0.5, 0.0}, {0.0, 0.0, 1.0}, 40.0, w, h);
    const auto ray = cam.ray(0.5 * w, 0.5 * h);
    checkVec(ray.dir, cam.forward(), 1e-12);
    checkVec(ray.origin, cam.position(), 1e-12);
    checkVec(cam.forward(), glm::normalize(glm::dvec3(-3.0, -1.5, -3.0)), 1e-12);
  }
}

TEST_CASE("camera project inverts ray for every sensor fit, shift and aspect") {
  for (SensorFit fit : {SensorFit::Auto, SensorFit::Horizontal, SensorFit::Vertical}) {
    for (auto [w, h] : {std::pair{320, 200}, std::pair{200, 320}, std::pair{128, 128}}) {
      for (glm::dvec2 shift : {glm::dvec2(0.0), glm::dvec2(0.15, -0.3)}) {
        const Camera cam = tiltedCamera(w, h, fit, shift);
        for (double px = 0.0; px <= w; px += w / 7.0) {
          for (double py = 0.0; py <= h; py += h / 5.0) {
            const auto ray = cam.ray(px, py);
            CHECK(glm::length(ray.dir) == doctest::Approx(1.0));
            for (double t : {0.5, 3.0, 40.0}) {
              const auto p = cam.project(ray.origin + t * ray.dir);
              REQUIRE(p.has_value());
              CHECK(p->x == doctest::Approx(px).epsilon(1e-9).scale(w));
              CHECK(p->y == doctest::Approx(py).epsilon(1e-9).scale(h));
              CHECK(p->z == doctest::Approx(t * glm::dot(ray.dir, cam.forward())));
            }
          }
        }
        CHECK_FALSE(cam.project(cam.position() - cam.forward()).has_value());
      }
    }
  }
}

TEST_CASE("camera worldToCamera inverts cameraToWorld") {
  const Camera cam = tiltedCamera(320, 200, SensorFit::Auto, glm::dvec2(0.0));
  const glm::dmat4 w2c = cam.worldToCamera();
  const glm::dmat4 identity = w2c * cam.cameraToWorld;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) CHECK(identity[c][r] == doctest::Approx(c == r ? 1.0 : 0.0).scale(1.0));
  checkVec(glm::dvec3(w2c * glm::dvec4(cam.position() + 2.0 * cam.forward(), 1.0)), {0.0, 0.0, -2.0}, 1e-12);
}

TEST_CASE("camera pixel convention: (0,0) is the top-left corner, +y down") {
  const Camera cam = Camera::lookAt({0, 0, 0}, {0, 1, 0}, {0, 0, 1}, 60.0, 200, 100);
  const auto topLeft = cam.ray(0.0, 0.0).dir;
  CHECK(glm::dot(topLeft, cam.right()) < 0.0);
  CHECK(glm::dot(topLeft, cam.up()) > 0.0);
  const auto p = cam.project(cam.position() + cam.forward() + 0.1 * cam.up());
  REQUIRE(p);
  CHECK(p->y < 50.0);
  CHECK(p->x == doctest::Approx(100.0));
}

TEST_CASE("camera FOV follows Blender's focal length and sensor formula") {
  // Blender: fov = 2·atan(sensor / (2·focal)) across the fit axis; 50 mm on 36 mm → 39.5978°.
  const double focal = 50.0, sensor = 36.0;
  const double fov = 2.0 * std::atan(sensor / (2.0 * focal)) * 180.0 / std::numbers::pi;
  CHECK(fov == doctest::Approx(39.5977));
  Camera cam = Camera::lookAt({0, -5, 0}, {0, 0, 0}, {0, 0, 1}, fov, 640, 480);
  cam.fit = SensorFit::Auto;  // wide image: the horizontal axis carries the FOV
  CHECK(angleDeg(cam.ray(0.0, 240.0).dir, cam.ray(640.0, 240.0).dir) == doctest::Approx(fov));
  CHECK(cam.tanHalfExtent().x == doctest::Approx(sensor / (2.0 * focal)));
  CHECK(cam.tanHalfExtent().y == doctest::Approx(sensor / (2.0 * focal) * 480.0 / 640.0));
  cam.fit = SensorFit::Vertical;
  CHECK(angleDeg(cam.ray(320.0, 0.0).dir, cam.ray(320.0, 480.0).dir) == doctest::Approx(fov));
  cam.width = 300;  // tall image: Auto fits the vertical axis
  cam.fit = SensorFit::Auto;
  CHECK(angleDeg(cam.ray(150.0, 0.0).dir, cam.ray(150.0, 480.0).dir) == doctest::Approx(fov));
  cam.fit = SensorFit::Horizontal;
  CHECK(angleDeg(cam.ray(0.0, 240.0).dir, cam.ray(300.0, 240.0).dir) == doctest::Approx(fov));
}

TEST_CASE("camera lens shift moves the image centre by the fit dimension as Blender does") {
  // Auto fit on a wide image: shift 0.5 puts the centre where the right edge was.
  Camera base = Camera::lookAt({0, -5, 1}, {0, 0, 1}, {0, 0, 1}, 30.0, 400, 250);
  base.fit = SensorFit::Auto;
  Camera shifted = base;
  shifted.shift = {0.5, 0.0};
  checkVec(shifted.ray(200.0, 125.0).dir, base.ray(400.0, 125.0).dir, 1e-12);
  // Vertical fit: shift is in units of the height; shift_y 0.5 reaches the old top edge.
  base.fit = SensorFit::Vertical;
  shifted = base;
  shifted.shift = {0.0, 0.5};
  checkVec(shifted.ray(200.0, 125.0).dir, base.ray(200.0, 0.0).dir, 1e-12);
  shifted.shift = {0.25, 0.0};  // 0.25 · height = 62.5 pixels to the right
  checkVec(shifted.ray(200.0, 125.0).dir, base.ray(262.5, 125.0).dir, 1e-12);
}

TEST_CASE("degenerate cameras are refused") {
  const glm::dvec3 pos(0, -5, 0), target(0, 0, 0);
  CHECK_THROWS_WITH_AS(Camera::lookAt(pos, target, {0, 0, 0}, 40, 64, 64), doctest::Contains("up vector is zero"),
                       InputError);
  CHECK_THROWS_WITH_AS(Camera::lookAt(pos, target, {0, 2, 0}, 40, 64, 64), doctest::Contains("parallel"), InputError);
  CHECK_THROWS_AS(Camera::lookAt(pos, pos, {0, 0, 1}, 40, 64, 64), InputError);
  for (double fov : {0.0, -10.0, 180.0, 200.0, std::nan("")})
    CHECK_THROWS_WITH_AS(Camera::lookAt(pos, target, {0, 0, 1}, fov, 64, 64), doctest::Contains("field of view"),
                         InputError);
  CHECK_THROWS_WITH_AS(Camera::lookAt(pos, target, {0, 0, 1}, 40, 0, 64), doctest::Contains("image size"), InputError);
  CHECK_THROWS_AS(Camera::lookAt(pos, target, {0, 0, 1}, 40, 64, -1), InputError);

  Camera cam = Camera::lookAt(pos, target, {0, 0, 1}, 40, 64, 64);
  CHECK_NOTHROW(cam.validate("/camera"));
  Camera zeroAxis = cam;
  zeroAxis.cameraToWorld[1] = glm::dvec4(0.0);
  CHECK_THROWS_WITH_AS(zeroAxis.validate("/cameras/0"), doctest::Contains("/cameras/0"), InputError);
  Camera mirrored = cam;
  mirrored.cameraToWorld[0] = -mirrored.cameraToWorld[0];
  CHECK_THROWS_AS(mirrored.validate(), InputError);
  Camera badClip = cam;
  badClip.clipFar = badClip.clipNear;
  CHECK_THROWS_AS(badClip.validate(), InputError);
}

TEST_CASE("keyframed camera track interpolates orientation by slerp, the rest linearly") {
  const Camera a = Camera::lookAt({0, 0, 0}, {0, 1, 0}, {0, 0, 1}, 30.0, 100, 100);
  Camera b = Camera::lookAt({2, 0, 0}, {1, 0, 0}, {0, 0, 1}, 50.0, 100, 100);
  b.shift = {0.2, -0.1};
  const CameraTrack track = CameraTrack::keyframed({{10, b}, {0, a}});
  CHECK(track.animated());
  const Camera mid = track.at(5.0);
  checkVec(mid.position(), {1.0, 0.0, 0.0}, 1e-12);
  CHECK(mid.fovDeg == doctest::Approx(40.0));
  CHECK(mid.shift.x == doctest::Approx(0.1));
  checkVec(mid.forward(), glm::normalize(glm::dvec3(-1.0, 1.0, 0.0)), 1e-9);
  checkVec(mid.up(), {0.0, 0.0, 1.0}, 1e-9);
  CHECK(angleDeg(track.at(2.5).forward(), a.forward()) == doctest::Approx(22.5));
  checkVec(track.at(-3.0).position(), a.position(), 1e-12);
  checkVec(track.at(99.0).position(), b.position(), 1e-12);
  CHECK_NOTHROW(mid.validate());
  CHECK_THROWS_AS(CameraTrack::keyframed({{1, a}, {1, b}}), InputError);

  const CameraTrack steps = CameraTrack::perFrame(3, {a, b});
  checkVec(steps.at(3.0).position(), a.position(), 1e-15);
  checkVec(steps.at(3.7).position(), a.position(), 1e-15);
  checkVec(steps.at(4.0).position(), b.position(), 1e-15);
  CHECK(CameraTrack(a).at(17.0).fovDeg == 30.0);
  CHECK_FALSE(CameraTrack(a).animated());
}

TEST_CASE("keyframed light track interpolates linearly, direction normalised") {
  Light a{.name = "key",
          .type = LightType::Directional,
          .position = {0, 0, 0},
          .direction = {1, 0, 0},
          .color = {1, 0, 0},
          .intensity = 2.0};
  Light b = a;
  b.position = {4, 0, 0};
  b.direction = {0, 1, 0};
  b.color = {0, 0, 1};
  b.intensity = 4.0;
  const LightTrack track = LightTrack::keyframed({{20, b}, {10, a}});
  CHECK(track.animated());
  const Light mid = track.at(15.0);
  checkVec(mid.position, {2.0, 0.0, 0.0}, 1e-12);
  checkVec(mid.color, {0.5, 0.0, 0.5}, 1e-12);
  CHECK(mid.intensity == doctest::Approx(3.0));
  CHECK(glm::length(mid.direction) == doctest::Approx(1.0));
  checkVec(mid.direction, glm::normalize(glm::dvec3(1.0, 1.0, 0.0)), 1e-12);
  CHECK(track.at(0.0).intensity == 2.0);
  CHECK(track.at(30.0).intensity == 4.0);
  CHECK(track.first().name == "key");
  Light point = a;
  point.type = LightType::Point;
  CHECK_THROWS_AS(LightTrack::keyframed({{0, a}, {5, point}}), InputError);
}

TEST_CASE("offset_plume camera: rays from matrix_world match the exported forward axis") {
  auto dir = plume::test::sharedScene("offset_plume");
  if (!dir) return;
  const auto doc = plume::json::parseFile(*dir / "scene.json", plume::json::kBlenderExport);
  const plume::json::Reader root(doc, (*dir / "scene.json").string());
  const auto camInfo = root.at("camera");
  const auto frames = camInfo.at("frames");
  std::optional<plume::json::Reader> frame12;
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (frames[i].at("frame").integer() == 12) frame12 = frames[i];
  REQUIRE(frame12.has_value());
  Camera cam;
  cam.cameraToWorld = frame12->at("matrix_world").mat4RowMajor();
  cam.fovDeg = camInfo.at("vfov_deg").number();
  cam.fit = SensorFit::Vertical;
  cam.width = camInfo.at("width").integer();
  cam.height = camInfo.at("height").integer();
  CHECK(cam.width == 256);
  CHECK(cam.height == 256);
  CHECK_NOTHROW(cam.validate());
  const glm::dvec3 forward = frame12->at("forward").vec3();
  checkVec(cam.ray(128.0, 128.0).dir, glm::normalize(forward), 1e-6);
  checkVec(cam.forward(), glm::normalize(forward), 1e-6);
  checkVec(cam.position(), frame12->at("position").vec3(), 1e-6);
  checkVec(cam.up(), glm::normalize(frame12->at("up").vec3()), 1e-6);
  // Vertical FOV: the top and bottom edge rays span vfov_deg.
  CHECK(angleDeg(cam.ray(128.0, 0.0).dir, cam.ray(128.0, 256.0).dir) == doctest::Approx(cam.fovDeg).epsilon(1e-9));
  // The orbit's look-at point projects near the image centre.
  const auto p = cam.project(camInfo.at("look_at").vec3());
  REQUIRE(p);
  CHECK(p->x == doctest::Approx(128.0).epsilon(0.01));
  CHECK(p->y == doctest::Approx(128.0).epsilon(0.01));
}
