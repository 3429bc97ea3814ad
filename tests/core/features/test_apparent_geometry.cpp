/// Geometric and motion features: the surface limit of apparent normals and curvatures on a
/// dense ball (paper §4.4, Figs. 3–4), analytic apparent relative velocity of a translating
/// medium and of an orbiting camera, and finite / exact channels at extreme extinction and in
/// vacuum.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <glm/gtc/constants.hpp>

#include "feature_checks.h"
#include "features/apparent_geometry.h"
#include "features/frame_features.h"
#include "features_test_scenes.h"
#include "scene/builtin/builtin_scenes.h"

using namespace plume;
using plume::features::computeFrameFeatures;
using plume::features::FeatureSettings;
using plume::test::testContext;

namespace {

/// Front intersection of a ray with a sphere; false when it misses.
bool hitSphere(const scene::Ray& ray, const glm::dvec3& c, double r, glm::dvec3* x) {
  glm::dvec3 oc = ray.origin - c;
  double b = glm::dot(oc, ray.dir);
  double disc = b * b - (glm::dot(oc, oc) - r * r);
  if (disc < 0.0) return false;
  *x = ray.origin + (-b - std::sqrt(disc)) * ray.dir;
  return true;
}

/// Distance from `c` to the line of the ray.
double lineDistance(const scene::Ray& ray, const glm::dvec3& c) {
  glm::dvec3 oc = c - ray.origin;
  return glm::length(oc - glm::dot(oc, ray.dir) * ray.dir);
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
  return v[v.size() / 2];
}

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / double(v.size());
}

struct LimitErrors {
  double normalDeg = 0.0;  ///< mean angle error of the apparent normal, degrees
  double meanRel = 0.0;    ///< median |κ_m R − 1|
  double gaussRel = 0.0;   ///< median |κ_G R² − 1|
  double opacity = 0.0;    ///< mean 1 − transmittance
  std::size_t pixels = 0;
};

/// Errors of the apparent geometry of builtin:sphere against the analytic ball on the pixels
/// whose ray passes within 0.8 R of the centre.
LimitErrors sphereLimitErrors(int res, double extinction, int width) {
  RunContext ctx = testContext();
  const double R = 0.6;
  scene::Scene s = scene::openScene("builtin:sphere?res=" + std::to_string(res) +
                                        "&radius=0.6&profile=smooth&extinction_scale=" + std::to_string(extinction),
                                    ctx);
  s.lights.clear();  // the geometry does not depend on the lights
  FeatureSettings set = test::truthSettings();
  set.width = width;
  features::FrameFeatures f = computeFrameFeatures(s, 1, set, ctx);
  CHECK_FALSE(f.has("apparent_relative_velocity_u"));
  const scene::Camera cam = features::featureCamera(s, 1, set);
  const features::ViewFrame view(cam);
  const glm::dvec3 c(0.0, 0.0, 1.0);
  std::vector<double> angle, meanRel, gaussRel, opacity;
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      scene::Ray ray = cam.ray(x + 0.5, y + 0.5);
      glm::dvec3 hit;
      if (lineDistance(ray, c) > 0.8 * R || !hitSphere(ray, c, R, &hit)) continue;
      glm::dvec3 truth = view.toView((hit - c) / R);
      glm::dvec3 n(f.at("apparent_normal_x", x, y), f.at("apparent_normal_y", x, y), f.at("apparent_normal_z", x, y));
      double len = glm::length(n);
      double cosine = len > 0.0 ? std::clamp(glm::dot(n / len, truth), -1.0, 1.0) : -1.0;
      angle.push_back(std::acos(cosine) * 180.0 / glm::pi<double>());
      meanRel.push_back(std::abs(f.at("mean_curvature", x, y) * R - 1.0));
      gaussRel.push_back(std::abs(f.at("gaussian_curvature", x, y) * R * R - 1.0));
      opacity.push_back(1.0 - f.at("transmittance", x, y));
    }
  LimitErrors e;
  e.normalDeg = mean(angle);
  e.meanRel = median(meanRel);
  e.gaussRel = median(gaussRel);
  e.opacity = mean(opacity);
  e.pixels = angle.size();
  return e;
}

/// A smooth-profile ball of radius 0.5 at the origin on a `res`³ lattice over [-1, 1]³ with a constant
/// velocity field (none when `velocity` is null).
scene::VolumeFrame ballFrame(int res, const glm::dvec3* velocity) {
  scene::Box3 domain;
  domain.lo = glm::dvec3(-1.0);
  domain.hi = glm::dvec3(1.0);
  scene::VolumeFrame f;
  scene::DenseGrid d = scene::builtin::makeBallDensity(res, glm::dvec3(0.0), 0.5, "smooth", domain);
  if (velocity) {
    scene::VectorGrid v{d, d, d};
    for (float& x : v.x.data()) x = float(velocity->x);
    for (float& x : v.y.data()) x = float(velocity->y);
    for (float& x : v.z.data()) x = float(velocity->z);
    f.velocity = v;
  }
  f.scalars[scene::channel::kDensity] = std::move(d);
  return f;
}

}  // namespace

TEST_CASE("features: apparent normals and curvatures reach the sphere's in the dense limit") {
  // 128³ lattice (R = 38 voxels), 64 × 64 pixels, draft preset: normal error is the mean angle,
  // curvature errors the median relative error over the pixels within 0.8 R of the centre.
  // The smooth profile (density 1 − r²/R², zero at R, as the field of the paper's Fig. 3) keeps
  // the limiting surface at R: with the one-voxel anti-aliased "hard" ball, σ of the lattice is
  // non-zero up to about two voxels outside R, and as σ → ∞ the limiting surface of the
  // discretised medium sits there (curvature bias about 5 % at 1e4 on 128³).
  const int res = 128, width = 64;
  const double scales[] = {1.0, 10.0, 100.0, 1e3, 1e4};
  std::vector<LimitErrors> errs;
  std::printf("\nsurface limit, builtin:sphere res=%d radius=0.6, %d px, draft preset\n", res, width);
  std::printf("%10s %8s %14s %16s %18s %8s\n", "extinction", "opacity", "normal_mean_deg", "mean_curv_median",
              "gauss_curv_median", "pixels");
  for (double sc : scales) {
    LimitErrors e = sphereLimitErrors(res, sc, width);
    std::printf("%10g %8.4f %14.3f %16.4f %18.4f %8zu\n", sc, e.opacity, e.normalDeg, e.meanRel, e.gaussRel, e.pixels);
    errs.push_back(e);
  }
  REQUIRE(errs[0].pixels > 400);
  for (std::size_t i = 1; i < 4; ++i) {
    INFO("extinction " << scales[i]);
    CHECK(errs[i].normalDeg < errs[i - 1].normalDeg);
    CHECK(errs[i].meanRel < errs[i - 1].meanRel);
    CHECK(errs[i].gaussRel < errs[i - 1].gaussRel);
  }
  CHECK(errs[4].opacity > 0.999);
  CHECK(errs[4].normalDeg <= 2.0);
  CHECK(errs[4].meanRel <= 0.05);
  CHECK(errs[4].gaussRel <= 0.05);
}

TEST_CASE("features: a translating medium has the analytic screen velocity") {
  // Dense ball seen along +y; velocity along +x (perpendicular to the view), so the front
  // surface point at depth d moves at u = v_x / (d · 2 tan(hfov/2)) image widths per second.
  const glm::dvec3 velocity(0.6, 0.0, 0.0);
  scene::VolumeFrame frame = ballFrame(32, &velocity);
  scene::Scene s = test::makeVolumeScene(frame, {0, -4, 0}, {0, 0, 0}, 48, 48);
  s.extinctionScale = 1e4;
  s.frameEnd = 10;
  FeatureSettings set = test::truthSettings();
  set.width = 48;
  features::FrameFeatures f = computeFrameFeatures(s, frame, 1, set, testContext());
  REQUIRE(f.has("apparent_relative_velocity_u"));
  REQUIRE(f.has("apparent_relative_velocity_norm"));
  const scene::Camera cam = features::featureCamera(s, 1, set);
  const double tanX = cam.tanHalfExtent().x;
  std::vector<double> relU, absV;
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      scene::Ray ray = cam.ray(x + 0.5, y + 0.5);
      glm::dvec3 hit;
      if (lineDistance(ray, glm::dvec3(0.0)) > 0.4 || !hitSphere(ray, glm::dvec3(0.0), 0.5, &hit)) continue;
      double depth = glm::dot(hit - cam.position(), cam.forward());
      double u = velocity.x / (depth * 2.0 * tanX);
      relU.push_back(std::abs(f.at("apparent_relative_velocity_u", x, y) / u - 1.0));
      absV.push_back(std::abs(f.at("apparent_relative_velocity_v", x, y)) / u);
      CHECK(f.at("apparent_relative_velocity_norm", x, y) ==
            doctest::Approx(
                std::hypot(f.at("apparent_relative_velocity_u", x, y), f.at("apparent_relative_velocity_v", x, y))));
    }
  REQUIRE(relU.size() > 200);
  std::printf("translating medium: mean |u/u_true - 1| = %.4f, mean |v|/u_true = %.4f over %zu px\n", mean(relU),
              mean(absV), relU.size());
  CHECK(mean(relU) < 0.02);
  CHECK(mean(absV) < 0.02);
}

TEST_CASE("features: an orbiting camera gives the camera-induced apparent velocity") {
  // Static dense ball (zero velocity grid); the camera orbits a vertical axis through (0, 20, 0),
  // far behind the ball, moving toward +x, so the ball (nearer than the orbit centre) slides
  // left. (Orbiting the ball's own centre would make the velocity ∝ 1/d − 1/4 hang on the exact
  // depth of the discretised limiting surface.)
  const glm::dvec3 still(0.0);
  scene::VolumeFrame frame = ballFrame(32, &still);
  scene::Scene s = test::makeVolumeScene(frame, {0, -4, 0}, {0, 0, 0}, 48, 48);
  s.extinctionScale = 1e4;
  s.frameStart = 1;
  s.frameEnd = 3;
  s.fps = 24.0;
  std::vector<std::pair<int, scene::Camera>> keys;
  for (int k = 1; k <= 3; ++k) {
    double a = 0.004 * (k - 1);
    glm::dvec3 centre(0.0, 20.0, 0.0);
    glm::dvec3 eye = centre + 24.0 * glm::dvec3(std::sin(a), -std::cos(a), 0.0);
    keys.push_back({k, scene::Camera::lookAt(eye, centre, {0, 0, 1}, 30.0, 48, 48)});
  }
  s.camera = scene::CameraTrack::keyframed(keys);
  FeatureSettings set = test::truthSettings();
  set.width = 48;
  for (int fr : {1, 3}) {
    features::FrameFeatures f = computeFrameFeatures(s, frame, fr, set, testContext());
    REQUIRE(f.has("apparent_relative_velocity_u"));
    // The difference quotient of eq. (14) for the static front-surface point: frames n → n+1,
    // and n−1 → n at the last frame.
    features::MotionCameras cams{features::featureCamera(s, fr == 3 ? 2 : fr, set),
                                 features::featureCamera(s, fr == 3 ? 3 : fr + 1, set), 1.0 / 24.0};
    const scene::Camera cam = features::featureCamera(s, fr, set);
    std::vector<double> err;
    double scale = 0.0, meanU = 0.0;
    for (int y = 0; y < f.height; ++y)
      for (int x = 0; x < f.width; ++x) {
        scene::Ray ray = cam.ray(x + 0.5, y + 0.5);
        glm::dvec3 hit;
        if (lineDistance(ray, glm::dvec3(0.0)) > 0.4 || !hitSphere(ray, glm::dvec3(0.0), 0.5, &hit)) continue;
        glm::dvec2 truth = cams.velocity(hit, hit);
        glm::dvec2 got(f.at("apparent_relative_velocity_u", x, y), f.at("apparent_relative_velocity_v", x, y));
        err.push_back(glm::length(got - truth));
        scale += glm::length(truth);
        meanU += got.x;
      }
    REQUIRE(err.size() > 200);
    scale /= double(err.size());
    meanU /= double(err.size());
    std::printf("orbiting camera, frame %d: mean |v - v_true| / mean |v_true| = %.4f (mean u %.4f)\n", fr,
                mean(err) / scale, meanU);
    INFO("frame " << fr);
    CHECK(scale > 0.0);
    CHECK(mean(err) / scale < 0.05);
    CHECK(meanU < 0.0);
  }
}

TEST_CASE("features: geometric and motion channels are finite at extreme extinction and exact in vacuum") {
  const glm::dvec3 velocity(0.2, -0.1, 0.3);
  for (double scale : {1e-6, 1e8}) {
    scene::VolumeFrame frame = ballFrame(24, &velocity);
    scene::Scene s = test::makeVolumeScene(frame, {0.3, -4, 0.5}, {0, 0, 0}, 24, 24);
    s.extinctionScale = scale;
    s.frameEnd = 4;
    FeatureSettings set = test::truthSettings();
    set.width = 24;
    // Normals from the shared T̃ (default) and from the released code's unfiltered T.
    for (double normalFilter : {set.curvatureFilterVoxels, 0.0}) {
      set.normalFilterVoxels = normalFilter;
      features::FrameFeatures f = computeFrameFeatures(s, frame, 1, set, testContext());
      INFO("extinction " << scale << " normal filter " << normalFilter);
      REQUIRE(f.has("apparent_relative_velocity_norm"));
      REQUIRE(f.has("gaussian_curvature"));
      test::checkChannelsFinite(f);
    }
  }
  scene::VolumeFrame vacuum;
  vacuum.scalars[scene::channel::kDensity] = test::makeGrid({8, 8, 8}, 0.25, {-1.0, -1.0, -1.0}, 0.0f);
  scene::DenseGrid vg = test::makeGrid({8, 8, 8}, 0.25, {-1.0, -1.0, -1.0}, 0.5f);
  vacuum.velocity = scene::VectorGrid{vg, vg, vg};
  scene::Scene s = test::makeVolumeScene(vacuum, {0, -5, 0.2}, {0, 0, 0}, 16, 16);
  FeatureSettings set = test::truthSettings();
  set.width = 16;
  features::FrameFeatures f = computeFrameFeatures(s, vacuum, 1, set, testContext());
  REQUIRE(f.has("apparent_relative_velocity_u"));
  for (const char* name :
       {"apparent_normal_x", "apparent_normal_y", "apparent_normal_z", "gaussian_curvature", "mean_curvature",
        "apparent_relative_velocity_u", "apparent_relative_velocity_v", "apparent_relative_velocity_norm"}) {
    std::size_t wrong = 0;
    for (float v : f.channel(name)) wrong += v == 0.0f ? 0 : 1;
    INFO("channel " << name);
    CHECK(wrong == 0);
  }
}

TEST_CASE("features: a surface's apparent normal faces the camera and its velocity follows the mesh") {
  RunContext ctx = testContext();
  scene::Scene s = scene::openScene("builtin:surface?frames=4&width=32&height=32", ctx);
  FeatureSettings set = test::truthSettings();
  set.width = 32;
  features::FrameFeatures f = computeFrameFeatures(s, 2, set, ctx);
  REQUIRE(f.has("apparent_relative_velocity_u"));
  test::checkChannelsFinite(f);
  const scene::Camera cam = features::featureCamera(s, 2, set);
  const features::ViewFrame view(cam);
  std::size_t hits = 0, facing = 0;
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      if (f.at("mask", x, y) < 0.5f || f.at("transmittance", x, y) > 0.0f) continue;
      ++hits;
      // Unit normals facing the pixel's ray (n_z > 0 on the optical axis; perspective lets
      // oblique faces off-axis have n_z slightly below 0 while still facing their ray).
      glm::dvec3 n(f.at("apparent_normal_x", x, y), f.at("apparent_normal_y", x, y), f.at("apparent_normal_z", x, y));
      glm::dvec3 toEye = -view.toView(cam.ray(x + 0.5, y + 0.5).dir);
      facing += glm::dot(n, toEye) > 0.0 && std::abs(glm::length(n) - 1.0) < 1e-3 ? 1 : 0;
    }
  REQUIRE(hits > 50);
  CHECK(facing == hits);
  // Static camera: the static box (object 2) has no apparent motion, the deforming blob
  // (object 1) does.
  std::size_t boxMoving = 0, boxPixels = 0, blobMoving = 0, blobPixels = 0;
  for (std::size_t p = 0; p < f.channel("object_id").size(); ++p) {
    const float id = f.channel("object_id")[p], speed = f.channel("apparent_relative_velocity_norm")[p];
    if (id == 2.0f) {
      ++boxPixels;
      boxMoving += speed != 0.0f ? 1 : 0;
    } else if (id == 1.0f) {
      ++blobPixels;
      blobMoving += speed > 0.0f ? 1 : 0;
    }
  }
  REQUIRE(boxPixels > 10);
  REQUIRE(blobPixels > 10);
  CHECK(boxMoving == 0);
  CHECK(blobMoving > blobPixels / 2);
}
