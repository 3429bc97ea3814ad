/// The policy for a style input the target shot lacks (core/learn/style.h adaptStyle): a style
/// trained with temperature transfers, after one refit and a warning, to frames without it; the
/// models that did not use it are unchanged, the refitted ones equal a style trained without
/// the feature; a missing basis refits the orientation; a style without training sums says to
/// retrain.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "learn/style.h"
#include "learn/transfer.h"
#include "model_test_data.h"
#include "util/error.h"

using namespace plume;
using namespace plume::learn;

namespace {

constexpr int kTemp = 15;  // temperature: the 16th canonical feature

test::TargetFunctions fireTargets() {
  test::TargetFunctions fn;
  fn.color = [](const float* f, float* rgba) {
    test::posterizedColor(f, 4, rgba);
    rgba[1] = f[kTemp] > 0.0f ? 0.9f : 0.1f;
  };
  fn.width = [](const float* f) { return 0.03f + 0.01f * f[1] + 0.01f * f[kTemp]; };
  fn.length = [](const float* f) { return 0.05f + 0.02f * f[4]; };
  fn.orientation = [](const float* f, const float* b, float* dir) {
    dir[0] = (1.0f + 0.6f * f[kTemp]) * b[6] + 0.5f * b[2];
    dir[1] = (1.0f + 0.6f * f[kTemp]) * b[7] + 0.5f * b[3];
  };
  return fn;
}

std::vector<TrainingFrame> fireFrames(int d) {
  std::vector<TrainingFrame> frames;
  for (int c = 0; c < 2; ++c) {
    TrainingFrame f;
    f.frame = 10 + 20 * c;
    f.features = test::syntheticStack(48, 48, 16, 10, 0.9 * c, 31, 0.005f);
    f.targets = test::makeSyntheticTargets(f.features, fireTargets());
    if (d < 16) {  // the same frame without temperature
      FeatureStack s = f.features;
      s.featureNames.resize(std::size_t(d));
      s.values.clear();
      for (int i = 0; i < f.features.pixels(); ++i)
        for (int k = 0; k < d; ++k) s.values.push_back(f.features.pixel(i)[k]);
      f.features = std::move(s);
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

/// A stack without the named basis.
FeatureStack dropBasis(const FeatureStack& in, const std::string& name) {
  FeatureStack s = in;
  const int j0 = in.basisIndex(name), nb = in.basisCount();
  s.basisNames.erase(s.basisNames.begin() + j0);
  s.bases.clear();
  for (int i = 0; i < in.pixels(); ++i)
    for (int j = 0; j < nb; ++j)
      if (j != j0) s.bases.insert(s.bases.end(), {in.basis(i)[2 * j], in.basis(i)[2 * j + 1]});
  return s;
}

bool uses(const std::vector<std::string>& v, const char* name) {
  return std::find(v.begin(), v.end(), name) != v.end();
}

RunContext ctx2() {
  RunContext c;
  c.threads = 2;
  c.seed = 3;
  return c;
}

}  // namespace

TEST_CASE("a style trained with temperature transfers to a shot without it: one refit, a warning, finite") {
  const std::vector<TrainingFrame> frames = fireFrames(16);
  const Style style = trainStyle(frames, {}, {}, ctx2());
  REQUIRE(uses(style.width.features, "temperature"));
  REQUIRE(uses(style.color.features, "temperature"));
  REQUIRE_FALSE(uses(style.length.features, "temperature"));
  const FeatureStack target = fireFrames(15)[1].features;  // no temperature
  try {
    transferFrame(style, target, ctx2());
    FAIL("transfer without the feature did not fail");
  } catch (const InputError& e) {
    CHECK(e.context().key == "temperature");
  }
  const StyleAdaptation a = adaptStyle(style, target.featureNames, target.basisNames);
  CHECK(a.refitted());
  CHECK(a.missingFeatures == std::vector<std::string>{"temperature"});
  REQUIRE_FALSE(a.warnings.empty());
  for (const auto& w : a.warnings) CHECK(w.find("'temperature'") != std::string::npos);
  CHECK_FALSE(uses(a.style.requiredFeatures(), "temperature"));
  CHECK(a.style.selection.width.note.find("temperature") != std::string::npos);
  // The length model did not use temperature: unchanged.
  CHECK(a.style.length.features == style.length.features);
  CHECK(a.style.length.coef == style.length.coef);
  CHECK(a.style.length.intercept == style.length.intercept);
  const TransferredFields t = transferFrame(a.style, target, ctx2());
  for (float v : t.color) REQUIRE(std::isfinite(v));
  for (float v : t.strokeWidth) REQUIRE(std::isfinite(v));
  for (float v : t.orientationX) REQUIRE(std::isfinite(v));
  const TransferredFields full = transferFrame(style, fireFrames(16)[1].features, ctx2());
  CHECK(t.strokeLength == full.strokeLength);
  // A shot that has every input: nothing refitted, no warning.
  const StyleAdaptation same = adaptStyle(style, frames[0].features.featureNames, frames[0].features.basisNames);
  CHECK_FALSE(same.refitted());
  CHECK(same.warnings.empty());
  CHECK(styleToJson(same.style) == styleToJson(style));
}

TEST_CASE("the refit from the style's training sums equals training without the feature") {
  StyleSettings off;
  off.selection.enabled = false;
  const Style with = trainStyle(fireFrames(16), off, {}, ctx2());
  const Style without = trainStyle(fireFrames(15), off, {}, ctx2());
  const FeatureStack target = fireFrames(15)[1].features;
  const StyleAdaptation a = adaptStyle(with, target.featureNames, target.basisNames);
  CHECK(a.warnings.size() == 4);  // colour, width, length, orientation all used it
  REQUIRE(a.style.width.features == without.width.features);
  CHECK((a.style.width.coef - without.width.coef).norm() <= 1e-8 * (1.0 + without.width.coef.norm()));
  CHECK(std::abs(a.style.length.intercept - without.length.intercept) < 1e-8);
  REQUIRE(a.style.orientation.features == without.orientation.features);
  CHECK((a.style.orientation.theta - without.orientation.theta).norm() <=
        1e-7 * (1.0 + without.orientation.theta.norm()));
  CHECK(a.style.color.points == without.color.points);  // the same subsample, the column dropped
  const TransferredFields x = transferFrame(a.style, target, ctx2()), y = transferFrame(without, target, ctx2());
  CHECK(x.color == y.color);
}

TEST_CASE("a missing basis refits the orientation; a style without training sums asks for a retrain") {
  const Style style = trainStyle(fireFrames(16), {}, {}, ctx2());
  const FeatureStack full = fireFrames(16)[1].features;
  FeatureStack target =
      dropBasis(dropBasis(full, "apparent_relative_velocity_para"), "apparent_relative_velocity_perp");
  CHECK_THROWS_AS(transferFrame(style, target, ctx2()), InputError);
  const StyleAdaptation a = adaptStyle(style, target.featureNames, target.basisNames);
  CHECK(a.missingBases.size() == 2);
  CHECK(a.style.orientation.bases.size() == 8);
  CHECK(a.style.color.features == style.color.features);  // colour untouched
  const TransferredFields t = transferFrame(a.style, target, ctx2());
  for (float v : t.orientationX) REQUIRE(std::isfinite(v));

  // Round trip keeps the sums (version 2); without them the file is version 1 and cannot refit.
  const Style r = styleFromJson(styleToJson(style));
  CHECK(r.sums.orientation.m == style.sums.orientation.m);
  CHECK(r.sums.scalar.sxx == style.sums.scalar.sxx);
  nlohmann::json j = styleToJson(style);
  CHECK(j["version"] == 2);
  j.erase("training_sums");
  j["version"] = 1;
  const Style old = styleFromJson(j, "old.json");
  CHECK(old.sums.empty());
  CHECK(styleToJson(old)["version"] == 1);
  const FeatureStack noTemp = fireFrames(15)[1].features;
  try {
    adaptStyle(old, noTemp.featureNames, noTemp.basisNames);
    FAIL("refit without sums");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("retrain") != std::string::npos);
    CHECK(e.context().key == "temperature");
  }
  j["version"] = 2;
  CHECK_THROWS_AS(styleFromJson(j, "v2.json"), InputError);  // version 2 requires the sums
}
