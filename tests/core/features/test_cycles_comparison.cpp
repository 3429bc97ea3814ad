/// The intensity feature against Cycles: the shared Mantaflow scenes' renders (volume bounces
/// 0: single scattering of the sun and the shadowed uniform world, plus in small_fire blackbody
/// emission and that emission scattered once, which Cycles keeps at volume bounces 0) at the
/// camera's 256×256. Plume's intensity plus background × transmittance is
/// compared with the linear EXR by relative RMSE over the pixels where either image exceeds 1%
/// of its maximum, and Plume's time is printed beside Cycles' render time from scene.json. Skipped
/// with a message when ../shared is absent. A truth test of the scattered-emission term on a
/// synthetic ball always runs.
#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "features/frame_features.h"
#include "features/radiance.h"
#include "features/settings_table.h"
#include "features/volume_fields.h"
#include "support/test_support.h"
#include "util/image.h"
#include "util/json_reader.h"

using namespace plume;

namespace {

struct Comparison {
  double rmse = 0.0;
  double seconds = 0.0;
  double cyclesSeconds = 0.0;
};

double luminance(double r, double g, double b) {
  return 0.2126 * r + 0.7152 * g + 0.0722 * b;
}

/// With PLUME_CYCLES_PICTURES=DIR: Plume's and Cycles' frames (sRGB) and their difference
/// (red: Plume brighter, blue: darker; 4× gain) as PNGs, to see where an error lies.
void writePictures(const std::filesystem::path& dir, const std::string& name, int frame, int w, int h,
                   const std::vector<double>& mine, const std::vector<double>& theirs) {
  std::filesystem::create_directories(dir);
  Image a(w, h, 3), b(w, h, 3), d(w, h, 3);
  for (std::size_t p = 0; p < std::size_t(w) * h; ++p)
    for (int c = 0; c < 3; ++c) {
      a.pixels[3 * p + c] = linearToSrgb(float(mine[3 * p + c]));
      b.pixels[3 * p + c] = linearToSrgb(float(theirs[3 * p + c]));
    }
  for (std::size_t p = 0; p < std::size_t(w) * h; ++p) {
    const double diff = luminance(mine[3 * p], mine[3 * p + 1], mine[3 * p + 2]) -
                        luminance(theirs[3 * p], theirs[3 * p + 1], theirs[3 * p + 2]);
    d.pixels[3 * p + 0] = float(std::clamp(4.0 * diff, 0.0, 1.0));
    d.pixels[3 * p + 2] = float(std::clamp(-4.0 * diff, 0.0, 1.0));
  }
  const std::string stem = fmt::format("{}_{:04d}", name, frame);
  writeImage(dir / (stem + "_plume.png"), a);
  writeImage(dir / (stem + "_cycles.png"), b);
  writeImage(dir / (stem + "_difference.png"), d);
}

Comparison compareWithCycles(const std::filesystem::path& dir, const std::string& name, int frame) {
  RunContext ctx;
  ctx.threads = 2;
  scene::Scene scene = scene::openScene(dir.string(), ctx);
  features::FeatureSettings set = features::presetSettings("standard");
  scene::Camera cam = scene.camera.at(frame);
  set.width = cam.width;
  set.height = cam.height;  // everything else the defaults, colour grids included
  // PLUME_CYCLES_SET="key=value key=value": settings to try (the figures printed, not the bounds).
  if (const char* extra = std::getenv("PLUME_CYCLES_SET")) {
    features::BasisSmoothingSettings smoothing;
    features::StandardizationSettings standardization;
    std::istringstream words(extra);
    for (std::string kv; words >> kv;) features::applySetting(set, smoothing, standardization, kv);
  }
  auto start = std::chrono::steady_clock::now();
  features::FrameFeatures f = features::computeFrameFeatures(scene, frame, set, ctx);
  Comparison c;
  c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  Image ref = readImage(dir / "render" / fmt::format("{}_{:04d}.exr", name, frame));
  REQUIRE(ref.width == f.width);
  REQUIRE(ref.height == f.height);
  REQUIRE(ref.channels >= 3);
  const std::size_t n = std::size_t(f.width) * f.height;
  std::vector<double> mine(3 * n), theirs(3 * n);
  const char* names[3] = {"intensity_r", "intensity_g", "intensity_b"};
  const auto& tr = f.channel("transmittance");
  double maxMine = 0.0, maxTheirs = 0.0;
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      std::size_t p = std::size_t(y) * f.width + x;
      for (int ch = 0; ch < 3; ++ch) {
        mine[3 * p + ch] = double(f.channel(names[ch])[p]) + scene.background[ch] * double(tr[p]);
        theirs[3 * p + ch] = ref.at(x, y, ch);
      }
      maxMine = std::max(maxMine, luminance(mine[3 * p], mine[3 * p + 1], mine[3 * p + 2]));
      maxTheirs = std::max(maxTheirs, luminance(theirs[3 * p], theirs[3 * p + 1], theirs[3 * p + 2]));
    }
  double num = 0.0, den = 0.0;
  std::size_t used = 0;
  for (std::size_t p = 0; p < n; ++p) {
    double lm = luminance(mine[3 * p], mine[3 * p + 1], mine[3 * p + 2]);
    double lt = luminance(theirs[3 * p], theirs[3 * p + 1], theirs[3 * p + 2]);
    if (lm <= 0.01 * maxMine && lt <= 0.01 * maxTheirs) continue;
    ++used;
    for (int ch = 0; ch < 3; ++ch) {
      double d = mine[3 * p + ch] - theirs[3 * p + ch];
      num += d * d;
      den += theirs[3 * p + ch] * theirs[3 * p + ch];
    }
  }
  REQUIRE(used > 0);
  c.rmse = std::sqrt(num / den);
  if (const char* out = std::getenv("PLUME_CYCLES_PICTURES")) writePictures(out, name, frame, f.width, f.height, mine, theirs);

  const json::Json raw = json::parseFile(dir / "scene.json", json::kBlenderExport);
  json::Reader doc(raw, (dir / "scene.json").string());
  c.cyclesSeconds = doc.at("render").at("seconds_per_frame").at(std::to_string(frame)).number();
  std::printf(
      "cycles comparison %s frame %d: relative RMSE %.4f over %zu pixels; Plume %.3f s (standard, 2 threads), "
      "Cycles %.2f s (128 samples, scene.json): %.1fx\n",
      name.c_str(), frame, c.rmse, used, c.seconds, c.cyclesSeconds, c.cyclesSeconds / c.seconds);
  return c;
}

}  // namespace

// Bounds: relative RMSE met today (standard preset, 2 threads) plus margin. offset_plume 0.018 /
// 0.025 (frames 12 / 24); small_fire 0.014 / 0.015 with the Cycles-compatible blackbody mode,
// which includes the emission scattered once by the smoke (volume_fields.h scatteredEmission;
// without it 0.24 / 0.22, Plume's flame at 0.73× Cycles'). The residual is Cycles' 128-sample
// noise and the scattering error seen on offset_plume.
TEST_CASE("features: intensity matches Cycles on the shared Mantaflow scenes") {
  struct Case {
    std::string name;
    double bound;
  };
  for (const Case& sc : {Case{"offset_plume", 0.03}, Case{"small_fire", 0.03}, Case{"two_colours", 0.03}, Case{"shelf_plume", 0.05}}) {
    auto dir = test::sharedScene(sc.name);
    if (!dir) return;
    for (int frame : {12, 24}) {
      Comparison c = compareWithCycles(*dir, sc.name, frame);
      INFO(sc.name << " frame " << frame << " relative RMSE " << c.rmse);
      CHECK(c.rmse < sc.bound);
    }
  }
}

// Truth of the scattered-emission term: at the centre of a uniform emitting ball of radius R
// with uniform extinction σ, L(ω) = ε(1 − e^{−σR})/σ in every direction, so S = ε(1 − e^{−σR})/σ
// for any normalised phase function (isotropic and forward-scattering alike).
TEST_CASE("features: scattered emission of a uniform ball (Cycles blackbody mode)") {
  const int n = 33;
  const double h = 1.0 / 16.0, radius = 12.0 * h, sigma = 2.0;
  const glm::dvec3 origin(-16.0 * h);
  scene::DenseGrid density(glm::ivec3(n), glm::dmat4(1.0), 0.0f);
  glm::dmat4 m(1.0);
  m[0][0] = m[1][1] = m[2][2] = h;
  m[3] = glm::dvec4(origin, 1.0);
  density.setIndexToWorld(m);
  scene::DenseGrid flame = density;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        glm::dvec3 x = origin + h * glm::dvec3(i, j, k);
        bool inside = glm::length(x) <= radius;
        density.at(i, j, k) = inside ? 1.0f : 0.0f;
        flame.at(i, j, k) = inside ? 1.0f : 0.0f;
      }
  scene::VolumeFrame vf;
  vf.frame = 1;
  vf.scalars["density"] = density;
  vf.scalars["flame"] = flame;
  scene::Scene s;
  s.extinctionScale = sigma;
  s.medium.emission = scene::Medium::Emission::CyclesBlackbody;
  s.medium.emissionChannel = "flame";
  s.medium.blackbodyOffset = 1500.0;
  s.medium.blackbodyScale = 1500.0;
  s.medium.emissionThreshold = 0.01;
  features::FeatureSettings set = features::presetSettings("standard");
  // prepareVolume reads the medium only when the scene has a volume source; any will do.
  struct Source : scene::VolumeSource {
    std::string describe() const override { return "ball"; }
    scene::VolumeFrame load(int, const RunContext&) const override { return {}; }
    std::vector<scene::GridInfo> inspect(int, const RunContext&) const override { return {}; }
    std::vector<std::string> channels() const override { return {}; }
  };
  s.volume = std::make_shared<Source>();
  features::PreparedVolume vol = features::prepareVolume(s, vf, set);
  REQUIRE(!vol.blackbodyTemperature.empty());
  const std::vector<std::uint32_t> active = features::activeNodes(vol);
  const std::size_t centre = vol.index(16, 16, 16);
  const glm::dvec3 eps = features::cyclesBlackbodyEmission(3000.0, 1.0);
  RunContext ctx;
  ctx.threads = 2;
  // The voxelised edge (trilinear σ and temperature fall to 0 within a voxel) puts the effective
  // radius between R − h and R.
  const double lo = eps.r * -std::expm1(-sigma * (radius - h)) / sigma;
  const double hi = eps.r * -std::expm1(-sigma * radius) / sigma;
  for (double g : {0.0, 0.5}) {
    s.medium.g1 = g;
    std::vector<glm::vec3> sc =
        features::scatteredEmission(vol, active, s.medium, glm::dvec3(0.0, -5.0, 0.0), 64, 0.25, ctx);
    INFO("g " << g << " S " << sc[centre].r << " expected in [" << lo << ", " << hi << "]");
    CHECK(sc[centre].r >= 0.97 * lo);
    CHECK(sc[centre].r <= 1.03 * hi);
    // Colour: the 3000 K colour, shifted slightly red by the cooler interpolated edge.
    CHECK(sc[centre].g / sc[centre].r == doctest::Approx(eps.g / eps.r).epsilon(0.01));
  }
  // Outside Cycles' mode there is nothing to scatter.
  s.medium.emission = scene::Medium::Emission::None;
  features::PreparedVolume plain = features::prepareVolume(s, vf, set);
  CHECK(features::scatteredEmission(plain, active, s.medium, glm::dvec3(0.0, -5.0, 0.0), 16, 1.0, ctx).empty());
}
