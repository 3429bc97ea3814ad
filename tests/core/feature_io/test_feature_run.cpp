/// The feature run (core/features/feature_run.h): a frame's output — raw channels, smoothed
/// bases, standardisation — does not depend on which other frames are requested; the shot
/// statistics are reused from the folder or a given file; bad statistics files name the file.
#include <doctest/doctest.h>

#include <cmath>

#include "features/feature_io.h"
#include "features/feature_run.h"
#include "features/settings_table.h"
#include "scene/scene.h"
#include "support/test_support.h"
#include "util/fs.h"

using namespace plume;
using namespace plume::features;

namespace {

/// A small moving smoke shot (velocity, so all ten bases exist) at a cheap resolution.
scene::Scene smallSmoke(const RunContext& ctx) {
  return scene::openScene("builtin:rising-smoke?res=16&frames=14&width=40&height=40", ctx);
}

FeatureRunOptions cheapOptions(const std::filesystem::path& out) {
  FeatureRunOptions o;
  o.preset = "draft";
  o.settings = presetSettings("draft");
  o.settings.width = 40;
  o.smoothing.windowRadius = 2;
  o.statsStep = 4;
  o.outDir = out;
  return o;
}

void checkFinite(const FrameFeatures& f) {
  for (const auto& [channel, values] : f.channels) {
    const std::string& name = channel;  // doctest's macros are lambdas: clang 14 cannot capture bindings
    std::size_t bad = 0;
    for (float v : values) bad += !std::isfinite(v);
    CHECK_MESSAGE(bad == 0, name << " has " << bad << " non-finite values");
  }
}

}  // namespace

TEST_CASE("a frame's features and bases do not depend on the frames requested with it") {
  RunContext ctx;
  const scene::Scene scene = smallSmoke(ctx);
  test::TempDir alone, range;
  FeatureRunOptions a = cheapOptions(alone.path());
  a.frames = {7};
  const json::Json sa = computeFeatureSequence(scene, a, ctx);
  FeatureRunOptions r = cheapOptions(range.path());
  r.frames = {3, 4, 5, 6, 7, 8, 9, 10, 11};
  const json::Json sr = computeFeatureSequence(scene, r, ctx);

  CHECK(sa["all_finite"].get<bool>());
  CHECK(sr["all_finite"].get<bool>());
  CHECK(sa["bases"].size() == 10);
  CHECK(sa["basis_window_radius"] == 2);
  CHECK(sa["context_frames"] == json::Json({5, 6, 8, 9}));
  // Statistics come from the fixed sample 4, 8, 12 in both runs.
  CHECK(sa["stats"]["frames"] == json::Json({4, 8, 12}));
  CHECK(sa["standardization"] == sr["standardization"]);

  const FrameFeatures fa = readFeatureFrame(alone.path(), 7);
  const FrameFeatures fr = readFeatureFrame(range.path(), 7);
  checkFinite(fa);
  REQUIRE(fa.channels.size() == fr.channels.size());
  for (const auto& [channel, values] : fa.channels) {
    const std::string& name = channel;
    CAPTURE(name);
    CHECK(fr.channel(name) == values);
  }
  for (const std::string& b : basisNames(fa)) {
    // Unit vectors after smoothing (spec §6.2: smoothing fills the background too).
    const auto& x = fa.channel(b + ".x");
    const auto& y = fa.channel(b + ".y");
    const auto& mask = fa.channel("mask");
    double worst = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i)
      if (mask[i] > 0.5f) worst = std::max(worst, std::abs(std::hypot(x[i], y[i]) - 1.0));
    CHECK_MESSAGE(worst < 1e-3, b << " is not unit length inside the mask: " << worst);
  }
  const auto st = readStandardizedFrame(alone.path(), 7);
  CHECK(st.count("intensity_l"));
  CHECK(st.count("apparent_normal_perp.x"));
  CHECK(st.count("mask"));
  for (const auto& [channel, values] : st) {
    const std::string& name = channel;
    for (float v : values) REQUIRE_MESSAGE(std::isfinite(v), name);
  }
}

TEST_CASE("shot statistics are reused from the folder and from a given file") {
  RunContext ctx;
  const scene::Scene scene = smallSmoke(ctx);
  test::TempDir first, second;
  FeatureRunOptions o = cheapOptions(first.path());
  o.bases = false;
  o.frames = {2};
  const json::Json s1 = computeFeatureSequence(scene, o, ctx);
  CHECK(s1["stats"]["source"] == "computed");
  CHECK(s1["context_frames"].empty());
  CHECK(s1["bases"].empty());
  o.frames = {3};
  const json::Json s2 = computeFeatureSequence(scene, o, ctx);
  CHECK(s2["stats"]["source"].get<std::string>().find("shot_stats.json") != std::string::npos);
  CHECK(s2["stats"]["frames"].empty());
  FeatureRunOptions g = cheapOptions(second.path());
  g.bases = false;
  g.frames = {3};
  g.statsFile = first.path() / "shot_stats.json";
  const json::Json s3 = computeFeatureSequence(scene, g, ctx);
  CHECK(s3["standardization"] == s1["standardization"]);

  test::writeFile(second.path() / "broken.json", "{\"standardization\": {\"frames\": 2}}");
  g.statsFile = second.path() / "broken.json";
  try {
    computeFeatureSequence(scene, g, ctx);
    FAIL("a broken statistics file was accepted");
  } catch (const InputError& e) {
    CHECK(e.context().file.find("broken.json") != std::string::npos);
    CHECK(!e.context().key.empty());
  }
}

TEST_CASE("every feature, smoothing and standardisation setting can be set by key") {
  FeatureSettings f;
  BasisSmoothingSettings b;
  StandardizationSettings st;
  applySetting(f, b, st, "step_voxels=0.25");
  applySetting(f, b, st, "supersamples=4");
  applySetting(f, b, st, "use_color_grids=false");
  applySetting(f, b, st, "lambda_temporal=0.05");
  applySetting(f, b, st, "percentile_q=2");
  CHECK(f.stepVoxels == 0.25);
  CHECK(f.supersamples == 4);
  CHECK_FALSE(f.useColorGrids);
  CHECK(b.lambdaTemporal == 0.05);
  CHECK(st.q == 2.0);
  const json::Json j = settingsJson(f);
  CHECK(j["step_voxels"] == 0.25);
  CHECK(j.size() == featureSettingsFields().size());
  auto keyOf = [&](const std::string& a) {
    try {
      applySetting(f, b, st, a);
    } catch (const InputError& e) {
      return e.context().key;
    }
    return std::string("accepted");
  };
  CHECK(keyOf("step_voxel=1") == "step_voxel");
  CHECK(keyOf("supersamples=2.5") == "supersamples");
  CHECK(keyOf("step_voxels=fast") == "step_voxels");
  CHECK(keyOf("use_color_grids=maybe") == "use_color_grids");
  CHECK(keyOf("novalue") == "novalue");
}
