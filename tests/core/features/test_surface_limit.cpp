/// The δ limit of paper §4.4 across the two paths: the dense medium builtin:sphere (extinction
/// scale 1e4, smooth profile) and its surface counterpart builtin:surface?shape=sphere (a UV
/// sphere mesh of the same radius, same camera, lights and resolution) agree inside the
/// silhouette on normals, curvatures and transmittance. Intensity differs by construction (a
/// dense single-scattering medium is not a Lambertian surface); the second test measures the
/// gap per light and checks it against the two shading models' closed forms.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <glm/gtc/constants.hpp>

#include "feature_checks.h"
#include "features_test_scenes.h"
#include "features/frame_features.h"
#include "scene/scene.h"

using namespace plume;
using plume::features::computeFrameFeatures;
using plume::features::FeatureSettings;
using plume::test::testContext;

namespace {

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

/// 1 where every pixel within `radius` (Chebyshev) is in both masks.
std::vector<char> erodedIntersection(const features::FrameFeatures& a, const features::FrameFeatures& b, int radius) {
  const int w = a.width, h = a.height;
  std::vector<char> out(std::size_t(w) * h, 0);
  for (int y = radius; y < h - radius; ++y)
    for (int x = radius; x < w - radius; ++x) {
      bool all = true;
      for (int dy = -radius; dy <= radius && all; ++dy)
        for (int dx = -radius; dx <= radius && all; ++dx)
          all = a.at("mask", x + dx, y + dy) > 0.5f && b.at("mask", x + dx, y + dy) > 0.5f;
      out[std::size_t(y) * w + x] = all ? 1 : 0;
    }
  return out;
}

struct Pair {
  scene::Scene volume, surface;
};

/// builtin:sphere (dense, smooth profile, 128³) and builtin:surface?shape=sphere at `width`².
Pair openPair(int width, const RunContext& ctx, const std::string& extinction = "10000") {
  const std::string size = "&width=" + std::to_string(width) + "&height=" + std::to_string(width);
  return {
      scene::openScene("builtin:sphere?res=128&radius=0.6&profile=smooth&extinction_scale=" + extinction + size, ctx),
      scene::openScene("builtin:surface?shape=sphere&radius=0.6&rings=64&frames=1" + size, ctx)};
}

/// Unit outward normal of the analytic ball (centre (0, 0, 1), R = 0.6) where the pixel's
/// central ray meets it (the ray's closest approach when it misses).
glm::dvec3 ballNormal(const scene::Camera& cam, int x, int y) {
  const scene::Ray ray = cam.ray(x + 0.5, y + 0.5);
  const glm::dvec3 c(0.0, 0.0, 1.0), oc = ray.origin - c;
  const double b = glm::dot(oc, ray.dir), disc = b * b - (glm::dot(oc, oc) - 0.36);
  return glm::normalize(ray.origin + (-b - std::sqrt(std::max(disc, 0.0))) * ray.dir - c);
}

}  // namespace

TEST_CASE("features: a dense ball and its sphere mesh agree inside the silhouette (surface limit)") {
  // 128³ lattice (R = 38 voxels), 96 × 96 pixels (R ≈ 24 px), draft preset; the mesh is a UV
  // sphere of 64 × 128 bands. The comparison region is the intersection of both masks eroded by
  // 4 px (about 0.83 R), away from the grazing rim where the volume's prefiltered T̃ and the
  // mesh's facets differ most.
  RunContext ctx = testContext();
  const int width = 96;
  const auto [volume, surface] = openPair(width, ctx);
  // The pair shares the camera.
  const scene::Camera cv = volume.camera.at(1), cs = surface.camera.at(1);
  CHECK(cv.cameraToWorld == cs.cameraToWorld);
  CHECK(cv.fovDeg == cs.fovDeg);
  FeatureSettings set = test::truthSettings();
  set.width = width;
  const features::FrameFeatures fv = computeFrameFeatures(volume, 1, set, ctx);
  const features::FrameFeatures fs = computeFrameFeatures(surface, 1, set, ctx);
  test::checkChannelsFinite(fv);
  test::checkChannelsFinite(fs);
  REQUIRE(fv.width == fs.width);
  REQUIRE(fv.height == fs.height);

  const std::vector<char> region = erodedIntersection(fv, fs, 4);
  std::vector<double> angle, meanRel, gaussRel, lumRatio, volT, surfT;
  double meanV = 0.0, meanS = 0.0, gaussV = 0.0, gaussS = 0.0;
  for (int y = 0; y < fv.height; ++y)
    for (int x = 0; x < fv.width; ++x) {
      if (!region[std::size_t(y) * fv.width + x]) continue;
      const glm::dvec3 nv(fv.at("apparent_normal_x", x, y), fv.at("apparent_normal_y", x, y),
                          fv.at("apparent_normal_z", x, y));
      const glm::dvec3 ns(fs.at("apparent_normal_x", x, y), fs.at("apparent_normal_y", x, y),
                          fs.at("apparent_normal_z", x, y));
      const double lv = glm::length(nv), ls = glm::length(ns);
      const double cosine = lv > 0.0 && ls > 0.0 ? std::clamp(glm::dot(nv / lv, ns / ls), -1.0, 1.0) : -1.0;
      angle.push_back(std::acos(cosine) * 180.0 / glm::pi<double>());
      const double km = fs.at("mean_curvature", x, y), kg = fs.at("gaussian_curvature", x, y);
      meanRel.push_back(std::abs(fv.at("mean_curvature", x, y) / km - 1.0));
      gaussRel.push_back(std::abs(fv.at("gaussian_curvature", x, y) / kg - 1.0));
      meanV += fv.at("mean_curvature", x, y);
      meanS += km;
      gaussV += fv.at("gaussian_curvature", x, y);
      gaussS += kg;
      volT.push_back(fv.at("transmittance", x, y));
      surfT.push_back(fs.at("transmittance", x, y));
      lumRatio.push_back(fv.at("intensity_g", x, y) / std::max(1e-12f, fs.at("intensity_g", x, y)));
    }
  const std::size_t n = angle.size();
  REQUIRE(n > 800);
  const double normalDeg = mean(angle), meanMed = median(meanRel), gaussMed = median(gaussRel);
  const double meanOfMeans = meanV / meanS - 1.0, meanOfGauss = gaussV / gaussS - 1.0;
  const double maxVolT = *std::max_element(volT.begin(), volT.end());
  const double maxSurfT = *std::max_element(surfT.begin(), surfT.end());
  std::printf(
      "\nsurface limit: builtin:sphere (1e4, res 128) vs builtin:surface?shape=sphere, %d px, %zu px compared\n", width,
      n);
  std::printf("  normal angle mean %.3f° max %.3f°\n", normalDeg, *std::max_element(angle.begin(), angle.end()));
  std::printf(
      "  mean curvature |vol/surf - 1| median %.4f, ratio of region means - 1 %+.4f (surface mean %.4f, 1/R %.4f)\n",
      meanMed, meanOfMeans, meanS / double(n), 1.0 / 0.6);
  std::printf("  gaussian curvature |vol/surf - 1| median %.4f, ratio of region means - 1 %+.4f\n", gaussMed,
              meanOfGauss);
  std::printf("  transmittance max: volume %.2e surface %.2e\n", maxVolT, maxSurfT);
  std::printf("  intensity_g volume/surface: median %.4f, mean %.4f\n", median(lumRatio), mean(lumRatio));
  // The shading models differ (see the next test): a stated band around the measured 0.22.
  CHECK(median(lumRatio) > 0.15);
  CHECK(median(lumRatio) < 0.3);
  CHECK(normalDeg <= 2.5);
  CHECK(meanMed <= 0.05);
  CHECK(gaussMed <= 0.05);
  CHECK(std::abs(meanOfMeans) <= 0.05);
  CHECK(std::abs(meanOfGauss) <= 0.05);
  CHECK(maxVolT <= 1e-3);
  CHECK(maxSurfT == 0.0);
}

TEST_CASE("features: the intensity gap between a dense ball and its sphere mesh is the shading models'") {
  // A dense single-scattering medium is not a Lambertian surface. Per light, at the onset of
  // the medium (where all of 𝓘's weight lands, §4.4) the volume gives albedo · E · p(μ) · T_l
  // with the isotropic phase p = 1/4π and T_l the light transmittance interpolated from the
  // 8 nodes around the onset; the surface gives albedo · E · (N·L)/π. At extinction 1e4 with
  // the smooth profile the first node inside the ball has an optical depth of only a few per
  // voxel, so the onset (τ ≈ 1) lies about half a voxel into the cell and T_l mixes the lit
  // vacuum nodes (T_l ≈ 1) with the self-shadowed first medium nodes (T_l ≈ 0.01): measured
  // median 0.48, rising to 0.88 at 1e6 as the onset moves to the cell face. The ambient
  // visibility at the onset mixes the same way (median 0.28, against the surface's 1).
  // Together: volume / surface intensity median 0.22 under builtin:sphere's key + ambient.
  RunContext ctx = testContext();
  const int width = 96;
  FeatureSettings set = test::truthSettings();
  set.width = width;
  const double albedo = 0.9, keyG = 0.95, ambientG = 0.08;
  const glm::dvec3 toLight = -glm::normalize(glm::dvec3(0.5, 0.7, -0.5));
  double keyFactor1e4 = 0.0;
  for (const std::string extinction : {"10000", "1000000"})
    for (const bool key : {true, false}) {
      if (extinction != "10000" && !key) continue;
      auto [volume, surface] = openPair(width, ctx, extinction);
      // builtin:sphere's lights are {key, ambient}; keep one.
      volume.lights.erase(volume.lights.begin() + (key ? 1 : 0));
      surface.lights.erase(surface.lights.begin() + (key ? 1 : 0));
      const features::FrameFeatures fv = computeFrameFeatures(volume, 1, set, ctx);
      const features::FrameFeatures fs = computeFrameFeatures(surface, 1, set, ctx);
      test::checkChannelsFinite(fv);
      test::checkChannelsFinite(fs);
      const std::vector<char> region = erodedIntersection(fv, fs, 4);
      const scene::Camera cam = features::featureCamera(volume, 1, set);
      std::vector<double> volumeFactor, surfaceFactor;
      for (int y = 0; y < width; ++y)
        for (int x = 0; x < width; ++x) {
          if (!region[std::size_t(y) * width + x]) continue;
          const double iv = fv.at("intensity_g", x, y), is = fs.at("intensity_g", x, y);
          if (key) {
            const double cosine = glm::dot(ballNormal(cam, x, y), toLight);
            if (cosine < 0.1) continue;
            volumeFactor.push_back(iv / (albedo * keyG / (4.0 * glm::pi<double>())));  // T_l at the onset
            surfaceFactor.push_back(is / (albedo * keyG * cosine / glm::pi<double>()));
          } else {
            volumeFactor.push_back(iv / (albedo * ambientG));  // ambient visibility at the onset
            surfaceFactor.push_back(is / (albedo * ambientG));
          }
        }
      REQUIRE(volumeFactor.size() > 500);
      const double v = median(volumeFactor), s = median(surfaceFactor);
      std::printf(
          "\nintensity gap, extinction %s, %s light only: volume / (albedo %s) median %.4f, surface / (albedo %s) "
          "median "
          "%.4f (%zu px)\n",
          extinction.c_str(), key ? "key" : "ambient", key ? "E p" : "L_amb", v, key ? "E N.L/pi" : "L_amb", s,
          volumeFactor.size());
      // The surface is exactly Lambertian up to its facets' normals.
      CHECK(s == doctest::Approx(1.0).epsilon(0.02));
      if (key && extinction == "10000") {
        keyFactor1e4 = v;
        CHECK(v > 0.35);
        CHECK(v < 0.65);
      } else if (key) {
        // Denser: the onset moves to the lit vacuum nodes' side of the cell.
        CHECK(v > 0.8);
        CHECK(v > keyFactor1e4);
      } else {
        CHECK(v > 0.15);
        CHECK(v < 0.5);
      }
    }
}

TEST_CASE("features: surface curvature is the mesh's: the box's faces are flat, the blob is convex") {
  RunContext ctx = testContext();
  scene::Scene s = scene::openScene("builtin:surface?frames=4&width=48&height=48", ctx);
  FeatureSettings set = test::truthSettings();
  set.width = 48;
  const features::FrameFeatures f = computeFrameFeatures(s, 2, set, ctx);
  test::checkChannelsFinite(f);
  std::size_t box = 0, boxCurved = 0, blob = 0, blobConvex = 0;
  for (std::size_t p = 0; p < f.channel("object_id").size(); ++p) {
    const float id = f.channel("object_id")[p];
    const float km = f.channel("mean_curvature")[p], kg = f.channel("gaussian_curvature")[p];
    if (id == 2.0f) {
      ++box;
      boxCurved += km != 0.0f || kg != 0.0f ? 1 : 0;
    } else if (id == 1.0f) {
      ++blob;
      // The blob (radius about 0.45, waves of ±20 %) is convex toward the camera almost everywhere.
      blobConvex += km > 0.5f ? 1 : 0;
    }
  }
  REQUIRE(box > 20);
  REQUIRE(blob > 20);
  CHECK(boxCurved == 0);
  CHECK(blobConvex > blob * 9 / 10);
}
