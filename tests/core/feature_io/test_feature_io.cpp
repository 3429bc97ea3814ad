// The feature cache round-trips every channel exactly; previews map values sensibly.
#include <doctest/doctest.h>

#include "features/feature_io.h"
#include "support/test_support.h"

using namespace plume;
using namespace plume::features;

namespace {

FrameFeatures makeFrame() {
  FrameFeatures f;
  f.frame = 7;
  f.width = 5;
  f.height = 3;
  auto& a = f.channels["transmittance"];
  auto& b = f.channels["mean_curvature"];
  auto& m = f.channels["mask"];
  for (int i = 0; i < 15; ++i) {
    a.push_back(0.1f * float(i));
    b.push_back(float(i) - 7.0f + 1e-3f * float(i));
    m.push_back(i % 2 ? 1.0f : 0.0f);
  }
  return f;
}

}  // namespace

TEST_CASE("feature frames round-trip through EXR and JSON exactly") {
  test::TempDir dir;
  FrameFeatures f = makeFrame();
  writeFeatureFrame(dir.path(), f, {{"preset", "draft"}});
  json::Json meta;
  FrameFeatures g = readFeatureFrame(dir.path(), 7, &meta);
  CHECK(g.width == 5);
  CHECK(g.height == 3);
  REQUIRE(g.channels.size() == 3);
  for (const auto& [name, values] : f.channels) CHECK(g.channel(name) == values);
  CHECK(meta["preset"] == "draft");
  CHECK(meta["channels"].size() == 3);
  CHECK_THROWS_WITH_AS(readFeatureFrame(dir.path(), 8), doctest::Contains("features_0008"), InputError);
}

TEST_CASE("a damaged feature image is an input error naming it") {
  test::TempDir dir;
  writeFeatureFrame(dir.path(), makeFrame(), {{"preset", "draft"}});
  const auto exr = featureImagePath(dir.path(), 7);
  SUBCASE("truncated") { std::filesystem::resize_file(exr, std::filesystem::file_size(exr) / 2); }
  SUBCASE("not an EXR") { test::writeFile(exr, "not an image"); }
  CHECK_THROWS_WITH_AS(readFeatureFrame(dir.path(), 7), doctest::Contains("features_0007.exr"), InputError);
}

TEST_CASE("previews: signed channels diverge about zero, others are sequential") {
  FrameFeatures f = makeFrame();
  CHECK(colorMapFor("mean_curvature") == ColorMap::Diverging);
  CHECK(colorMapFor("apparent_normal_x") == ColorMap::Diverging);
  CHECK(colorMapFor("transmittance") == ColorMap::Sequential);
  Image img = previewChannel(f, "mean_curvature");
  REQUIRE(img.channels == 3);
  // Value ≈ 0 (pixel 7) maps to the neutral middle of the diverging map.
  CHECK(img.at(2, 1, 0) == doctest::Approx(img.at(2, 1, 2)).epsilon(0.05));
  for (float v : img.pixels) {
    CHECK(v >= 0.0f);
    CHECK(v <= 1.0f);
  }
}
