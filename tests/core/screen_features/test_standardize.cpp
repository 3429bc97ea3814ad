/// Standardisation (core/features/standardize.h): the formulas on known values, the JSON round
/// trip (identical outputs), strict parsing, and finite outputs for constant or empty inputs.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "features/standardize.h"
#include "util/error.h"

using namespace plume;
using namespace plume::features;

namespace {

using Channels = std::map<std::string, std::vector<float>>;

/// A frame of n pixels with the standardised features filled deterministically; the last
/// quarter of the pixels is vacuum (T = 1).
Channels syntheticFrame(int n, std::uint32_t seed) {
  Channels c;
  auto next = [&] {
    seed = seed * 1664525u + 1013904223u;
    return double(seed >> 8) / double(1u << 24);
  };
  const char* names[] = {"intensity_l",
                         "intensity_astar",
                         "intensity_bstar",
                         "intensity_l_gradient",
                         "gaussian_curvature",
                         "mean_curvature",
                         "apparent_normal_x",
                         "apparent_normal_y",
                         "apparent_normal_z",
                         "apparent_relative_velocity_u",
                         "apparent_relative_velocity_v",
                         "apparent_relative_velocity_norm",
                         "transmittance",
                         "mean_free_path",
                         "silhouette_distance",
                         "temperature",
                         "mask"};
  for (const char* name : names) c[name].resize(std::size_t(n));
  for (int i = 0; i < n; ++i) {
    const std::size_t p = std::size_t(i);
    const bool vacuum = i >= 3 * n / 4;
    c["intensity_l"][p] = float(120.0 * next());
    c["intensity_astar"][p] = float(60.0 * next() - 20.0);
    c["intensity_bstar"][p] = float(80.0 * next() - 50.0);
    c["intensity_l_gradient"][p] = float(5.0 * next() * next());
    c["gaussian_curvature"][p] = float(40.0 * (next() - 0.5));
    c["mean_curvature"][p] = float(6.0 * (next() - 0.5));
    c["apparent_normal_x"][p] = float(next() - 0.5);
    c["apparent_normal_y"][p] = float(next() - 0.5);
    c["apparent_normal_z"][p] = float(next());
    const double u = 3.0 * (next() - 0.5), v = 2.0 * (next() - 0.5);
    c["apparent_relative_velocity_u"][p] = float(u);
    c["apparent_relative_velocity_v"][p] = float(v);
    c["apparent_relative_velocity_norm"][p] = float(std::hypot(u, v));
    c["transmittance"][p] = vacuum ? 1.0f : float(0.99 * next());
    c["mean_free_path"][p] = vacuum ? 0.0f : float(30.0 * next());
    c["silhouette_distance"][p] = float(0.3 * next() - 0.1);
    c["temperature"][p] = float(300.0 + 900.0 * next());
    c["mask"][p] = vacuum ? 0.0f : 1.0f;
  }
  return c;
}

}  // namespace

TEST_CASE("standardisation formulas on known values") {
  StandardizationSettings set;
  CHECK(toneMappedLightness(set, 100.0) == doctest::Approx(0.6));
  CHECK(toneMappedLightness(set, 0.0) == 0.0);
  // mean_free_path 1..100 inside the mask: NumPy's 99th percentile is 99.01.
  Channels c;
  for (int i = 1; i <= 100; ++i) {
    c["mean_free_path"].push_back(float(i));
    c["transmittance"].push_back(0.5f);
    c["silhouette_distance"].push_back(float(i) / 50.0f - 1.0f);
  }
  c["mean_free_path"].push_back(1e6f);  // vacuum pixel, outside the mask
  c["transmittance"].push_back(1.0f);
  c["silhouette_distance"].push_back(-3.0f);
  StandardizationAccumulator acc;
  acc.add(c);
  StandardizationStats s = acc.finish();
  CHECK(s.frames == 1);
  CHECK(s.meanFreePathScale == doctest::Approx(99.01));
  CHECK(s.silhouetteMax == doctest::Approx(1.0));
  Channels out = standardizeChannels(c, s);
  CHECK(out["mean_free_path"][98] == doctest::Approx(2.0 * 99.0 / 99.01 - 1.0));
  CHECK(out["transmittance"][0] == doctest::Approx(0.0));
  CHECK(out["transmittance"][100] == doctest::Approx(1.0));
  CHECK(out["silhouette_distance"][99] == doctest::Approx(1.0));
  CHECK(out.count("intensity_l") == 0);
}

TEST_CASE("statistics round trip through JSON and standardise identically") {
  StandardizationAccumulator acc;
  const int n = 4000;
  const Channels a = syntheticFrame(n, 1u), b = syntheticFrame(n, 2u), c = syntheticFrame(n, 3u);
  acc.add(a);
  acc.add(b);
  acc.add(c);
  const StandardizationStats stats = acc.finish();
  CHECK(stats.frames == 3);
  const std::string text = nlohmann::json(stats).dump();
  const StandardizationStats back = nlohmann::json::parse(text).get<StandardizationStats>();
  CHECK(nlohmann::json(back).dump() == text);
  for (const Channels* frame : {&a, &b, &c}) {
    const Channels x = standardizeChannels(*frame, stats);
    const Channels y = standardizeChannels(*frame, back);
    CHECK(x == y);
  }
  const Channels out = standardizeChannels(b, stats);
  CHECK(out.size() == 16);  // every feature but the mask
  for (const auto& [name, v] : out)
    for (float x : v) CHECK(std::isfinite(x));
  // Min-max features land in [−1, 1] over the shot; the gradient is clipped there.
  for (float x : out.at("intensity_l")) {
    CHECK(x >= -1.0f - 1e-6f);
    CHECK(x <= 1.0f + 1e-6f);
  }
  for (float x : out.at("intensity_l_gradient")) {
    CHECK(x >= -1.0f);
    CHECK(x <= 1.0f);
  }
  // Shared a*/b* scale: the largest centred magnitude of the two maps to 1.
  double big = 0.0;
  for (const Channels* frame : {&a, &b, &c}) {
    const Channels s = standardizeChannels(*frame, stats);
    for (const char* name : {"intensity_astar", "intensity_bstar"})
      for (float x : s.at(name)) big = std::max(big, double(std::abs(x)));
  }
  CHECK(big == doctest::Approx(1.0));
  // Normals are copied.
  CHECK(out.at("apparent_normal_z") == b.at("apparent_normal_z"));
}

TEST_CASE("strict JSON: unknown and missing keys are errors") {
  nlohmann::json j = StandardizationStats{};
  j["extra"] = 1;
  CHECK_THROWS_AS(j.get<StandardizationStats>(), InputError);
  nlohmann::json k = StandardizationStats{};
  k.erase("silhouetteMax");
  CHECK_THROWS_AS(k.get<StandardizationStats>(), InputError);
}

TEST_CASE("constant and empty frames stay finite") {
  Channels c;
  for (const char* name :
       {"intensity_l", "intensity_astar", "intensity_bstar", "intensity_l_gradient", "gaussian_curvature",
        "mean_curvature", "apparent_relative_velocity_u", "apparent_relative_velocity_v",
        "apparent_relative_velocity_norm", "mean_free_path", "silhouette_distance", "temperature"})
    c[name].assign(64, 0.0f);
  c["transmittance"].assign(64, 1.0f);  // vacuum: the mask is empty
  StandardizationAccumulator acc;
  acc.add(c);
  StandardizationStats s = acc.finish();
  CHECK(s.velocityScale == 1.0);
  CHECK(s.curvatureScale == 1.0);
  for (const auto& [name, v] : standardizeChannels(c, s))
    for (float x : v) CHECK(std::isfinite(x));
  StandardizationStats none = StandardizationAccumulator{}.finish();
  CHECK(none.frames == 0);
  CHECK(standardizeChannels({}, none).empty());
  Channels bad = c;
  bad["mean_free_path"].resize(10);
  CHECK_THROWS_AS(acc.add(bad), InputError);
}
