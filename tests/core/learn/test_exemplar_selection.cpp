// Exemplar-frame selection (core/learn/exemplar_selection.h, paper §6) on synthetic feature
// sequences built in code: one frame per regime, λ sensitivity, the criterion against a direct
// evaluation, determinism, degenerate input, options and the plot.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <set>

#include "learn/criterion_plot.h"
#include "learn/exemplar_selection.h"
#include "learn/selection_features.h"
#include "learn_test_data.h"
#include "support/test_support.h"
#include "util/error.h"

using namespace plume;
using namespace plume::learn;
using plume::test::regimeOf;
using plume::test::regimeSequence;

namespace {

RunContext threads(int n) {
  RunContext ctx;
  ctx.threads = n;
  return ctx;
}

constexpr int kRegimes = 3, kPerRegime = 5, kSamples = 800, kDims = 4;
constexpr double kDrift = 3.0;

const SelectionData& threeRegimes() {
  static const SelectionData data = regimeSequence(kRegimes, kPerRegime, kSamples, kDims, kDrift);
  return data;
}

void checkFinite(const SelectionResult& r) {
  for (const SelectionStep& s : r.steps) {
    INFO("frame " << s.frame);
    CHECK(std::isfinite(s.criterion));
  }
}

}  // namespace

TEST_CASE("three regimes: exactly one frame from each, in a stable order") {
  SelectionSettings s;
  SelectionResult r = selectExemplars(threeRegimes(), s, threads(0));
  REQUIRE(r.exemplars.size() == 3);
  std::set<int> regimes;
  for (int f : r.exemplars) regimes.insert(regimeOf(f, kPerRegime));
  CHECK(regimes.size() == 3);
  CHECK(r.stopReason == "criterion increased");
  REQUIRE(r.validationFrame.has_value());
  CHECK(r.steps.size() == 4);
  CHECK_FALSE(r.steps.back().accepted);
  for (std::size_t i = 1; i + 1 < r.steps.size(); ++i) CHECK(r.steps[i].criterion < r.steps[i - 1].criterion);
  CHECK(r.steps.back().criterion > r.steps[2].criterion);
  checkFinite(r);
  for (const SelectionStep& step : r.steps) {
    REQUIRE(step.runnerUp.has_value());
    CHECK(*step.runnerUp != step.frame);
    CHECK(step.runnerUpCriterion >= step.criterion);
  }
  CHECK(r.dims == kDims);
  CHECK(r.lambdaMax == doctest::Approx(0.5 * 14 * 4 * 7));
  CHECK(r.lambda == doctest::Approx(r.lambdaMax / 35.0));
  CHECK(r.samples == kRegimes * kPerRegime * kSamples);
  MESSAGE("exemplars " << r.exemplars[0] << ", " << r.exemplars[1] << ", " << r.exemplars[2] << "; validation "
                       << *r.validationFrame);

  // Stable: the same frames in the same order for 1 and 2 threads and a repeated run.
  SelectionResult one = selectExemplars(threeRegimes(), s, threads(1));
  SelectionResult again = selectExemplars(threeRegimes(), s, threads(2));
  CHECK(one.exemplars == r.exemplars);
  CHECK(again.exemplars == r.exemplars);
  CHECK(one.validationFrame == r.validationFrame);
  for (std::size_t i = 0; i < r.steps.size(); ++i) CHECK(one.steps[i].criterion == r.steps[i].criterion);
}

TEST_CASE("lowering λ ten-fold adds exemplars within the maximum; raising it gives one") {
  SelectionSettings s;
  SelectionResult base = selectExemplars(threeRegimes(), s, threads(0));
  s.lambdaDivisor = 350.0;
  SelectionResult low = selectExemplars(threeRegimes(), s, threads(0));
  CHECK(low.exemplars.size() > base.exemplars.size());
  CHECK(int(low.exemplars.size()) <= s.maxExemplars);
  // Greedy: the first picks do not depend on λ (λ only enters the penalty, linear in |𝓔|).
  for (std::size_t i = 0; i < base.exemplars.size(); ++i) CHECK(low.exemplars[i] == base.exemplars[i]);
  checkFinite(low);

  s.lambdaDivisor = 1e6;  // practically no penalty: capped by maxExemplars
  s.maxExemplars = 3;
  SelectionResult capped = selectExemplars(threeRegimes(), s, threads(0));
  CHECK(capped.exemplars.size() <= 3);

  s = SelectionSettings{};
  s.lambdaDivisor = 0.05;  // a penalty far above any gain
  SelectionResult high = selectExemplars(threeRegimes(), s, threads(0));
  CHECK(high.exemplars.size() == 1);
  CHECK(high.validationFrame.has_value());
  checkFinite(high);
}

TEST_CASE("the incremental criterion equals a direct evaluation of eqs. 19–22") {
  SelectionSettings s;
  s.components = 4;
  const SelectionData& data = threeRegimes();
  SelectionResult r = selectExemplars(data, s, threads(0));
  REQUIRE(r.steps.size() >= 2);
  // Re-fit each frame's GMM exactly as the selection does and evaluate E from scratch.
  std::vector<std::vector<float>> logq;
  std::int64_t n = r.samples;
  for (const SelectionFrame& f : data.frames) {
    GmmFit g = fitGmm(f.samples, s.gmmSettings(), threads(0), std::uint64_t(f.frame));
    std::vector<float> column;
    for (const SelectionFrame& other : data.frames) {
      std::vector<double> lp(std::size_t(other.samples.rows()));
      g.model.logDensity(other.samples, lp, threads(0));
      double lf = std::log(s.components * s.densityFloor);
      for (double v : lp) column.push_back(float(std::max(v, lf) + std::log1p(std::exp(-std::abs(v - lf)))));
    }
    REQUIRE(std::int64_t(column.size()) == n);
    logq.push_back(std::move(column));
  }
  std::vector<int> set;
  for (const SelectionStep& step : r.steps) {
    std::vector<int> trial = set;
    trial.push_back(step.frame - 1);  // frames are numbered 1.. in data order
    double e = selectionCriterion(logq, trial, r.dims, r.components, r.lambda);
    CHECK(step.criterion == doctest::Approx(e).epsilon(1e-9));
    set.push_back(step.frame - 1);
  }
  // And the first step really is the argmin over single frames.
  double best = std::numeric_limits<double>::infinity();
  int arg = -1;
  for (int c = 0; c < int(logq.size()); ++c) {
    double e = selectionCriterion(logq, {c}, r.dims, r.components, r.lambda);
    if (e < best) best = e, arg = c;
  }
  CHECK(r.exemplars.front() == arg + 1);
}

TEST_CASE("allowRepeats restores the released code's multiset search") {
  SelectionSettings s;
  s.allowRepeats = true;
  s.lambdaDivisor = 1e6;
  s.maxExemplars = 6;
  SelectionResult r = selectExemplars(threeRegimes(), s, threads(0));
  CHECK(int(r.exemplars.size()) <= 6);
  checkFinite(r);
  s.allowRepeats = false;
  s.maxExemplars = 20;
  SelectionResult all = selectExemplars(threeRegimes(), s, threads(0));
  // Without repeats the search ends when every candidate is used at the latest.
  CHECK(all.exemplars.size() <= 15);
  std::set<int> unique(all.exemplars.begin(), all.exemplars.end());
  CHECK(unique.size() == all.exemplars.size());
}

TEST_CASE("degenerate input: constant features") {
  SelectionData data;
  data.features = {"a", "b", "c"};
  for (int f = 1; f <= 4; ++f) data.frames.push_back({f, SampleMatrix::Constant(300, 3, 0.5f)});
  SelectionResult r = selectExemplars(data, SelectionSettings{}, threads(0));
  CHECK(r.exemplars == std::vector<int>{1});  // all frames tie: the earliest wins, a second only adds cost
  CHECK(r.validationFrame == 2);
  checkFinite(r);
}

TEST_CASE("degenerate input: empty and nearly empty frames are skipped, not candidates") {
  SelectionData data = regimeSequence(2, 3, 400, 3, 0.0);
  data.frames[1].samples.resize(0, 3);              // frame 2 fully masked out
  data.frames[4].samples.conservativeResize(7, 3);  // frame 5: fewer valid pixels than components
  SelectionResult r = selectExemplars(data, SelectionSettings{}, threads(0));
  CHECK(r.skipped.size() == 2);
  CHECK(r.candidates == std::vector<int>{1, 3, 4, 6});
  for (int f : r.exemplars) CHECK((f != 2 && f != 5));
  CHECK(r.samples == 400 * 4 + 7);
  checkFinite(r);

  SelectionData empty;
  empty.features = {"a"};
  empty.frames.push_back({6, SampleMatrix(0, 1)});
  empty.frames.push_back({12, SampleMatrix(0, 1)});
  CHECK_THROWS_WITH_AS(selectExemplars(empty, SelectionSettings{}, threads(0)),
                       doctest::Contains("no valid sample in any frame"), InputError);
  SelectionData tiny;
  tiny.features = {"a"};
  tiny.frames.push_back({6, SampleMatrix::Random(5, 1)});
  CHECK_THROWS_WITH_AS(selectExemplars(tiny, SelectionSettings{}, threads(0)),
                       doctest::Contains("no frame has at least 15 valid samples"), InputError);
}

TEST_CASE("degenerate input: NaN in a feature names the frame and the feature") {
  SelectionData data = regimeSequence(2, 2, 200, 3, 0.0);
  data.features = {"intensity_l", "transmittance", "mean_free_path"};
  data.frames[2].samples(17, 1) = std::numeric_limits<float>::quiet_NaN();
  try {
    selectExemplars(data, SelectionSettings{}, threads(0));
    FAIL("no exception");
  } catch (const InputError& e) {
    CHECK(e.context().frame == 3);
    CHECK(e.context().key == "transmittance");
    CHECK(std::string(e.what()).find("transmittance") != std::string::npos);
  }
  data.frames[2].samples(17, 1) = std::numeric_limits<float>::infinity();
  CHECK_THROWS_AS(selectExemplars(data, SelectionSettings{}, threads(0)), InputError);
}

TEST_CASE("degenerate input: mismatched feature counts") {
  SelectionData data = regimeSequence(1, 2, 100, 3, 0.0);
  data.frames[1].samples = SampleMatrix::Random(100, 2);
  CHECK_THROWS_WITH_AS(selectExemplars(data, SelectionSettings{}, threads(0)), doctest::Contains("frame 2 has 2"),
                       InputError);
}

TEST_CASE("SelectionSettings: validate names the member; JSON round trip is strict") {
  auto member = [](auto edit) {
    SelectionSettings s;
    edit(s);
    try {
      s.validate();
    } catch (const InputError& e) {
      return e.context().key;
    }
    return std::string("(valid)");
  };
  CHECK(member([](SelectionSettings&) {}) == "(valid)");
  CHECK(member([](SelectionSettings& s) { s.lambdaDivisor = 0.0; }) == "lambdaDivisor");
  CHECK(member([](SelectionSettings& s) { s.maxExemplars = 0; }) == "maxExemplars");
  CHECK(member([](SelectionSettings& s) { s.components = 0; }) == "components");
  CHECK(member([](SelectionSettings& s) { s.frameStep = 0; }) == "frameStep");
  CHECK(member([](SelectionSettings& s) { s.resolution = 2; }) == "resolution");
  CHECK(member([](SelectionSettings& s) { s.features.clear(); }) == "features");
  CHECK(member([](SelectionSettings& s) { s.featureQuality = "fast"; }) == "featureQuality");
  CHECK(member([](SelectionSettings& s) { s.densityFloor = -1.0; }) == "densityFloor");
  CHECK(member([](SelectionSettings& s) { s.emTolerance = std::nan(""); }) == "emTolerance");

  SelectionSettings s;
  s.lambdaDivisor = 3.5;
  s.features = {"a", "b"};
  nlohmann::json j = s;
  SelectionSettings back = j.get<SelectionSettings>();
  CHECK(back.lambdaDivisor == 3.5);
  CHECK(back.features == s.features);
  j["lamda"] = 1;
  try {
    j.get<SelectionSettings>();
    FAIL("no exception");
  } catch (const InputError& e) {
    CHECK(e.context().key == "/lamda");
  }
}

TEST_CASE("candidate frames are every k-th frame") {
  CHECK(candidateFrames(1, 120, 6).size() == 20);
  CHECK(candidateFrames(1, 120, 6).front() == 6);
  CHECK(candidateFrames(1, 120, 6).back() == 120);
  CHECK(candidateFrames(1, 240, 6).size() == 40);
  CHECK(candidateFrames(1, 4, 6) == std::vector<int>{4});
  CHECK(candidateFrames(10, 20, 1).size() == 11);
}

TEST_CASE("criterion plot: size, ink and a PNG") {
  SelectionResult r = selectExemplars(threeRegimes(), SelectionSettings{}, threads(0));
  Image img = plotCriterion(r, 480, 300);
  CHECK(img.width == 480);
  CHECK(img.height == 300);
  CHECK(img.channels == 3);
  int red = 0, dark = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      if (img.at(x, y, 0) > 0.7f && img.at(x, y, 1) < 0.3f) ++red;
      if (img.at(x, y, 0) < 0.2f && img.at(x, y, 1) < 0.2f && img.at(x, y, 2) < 0.2f) ++dark;
    }
  CHECK(red > 20);    // the rejected step
  CHECK(dark > 500);  // axes and labels
  CHECK(plotCriterion(SelectionResult{}, 200, 150).width == 200);
  CHECK_THROWS_AS(plotCriterion(r, 10, 10), InputError);
  plume::test::TempDir dir("plume-selection");
  writeCriterionPlot(dir / "e.png", r);
  Image back = readImage(dir / "e.png");
  CHECK(back.width == 640);
}

TEST_CASE("scene: a sphere with three density stages gives one exemplar per stage") {
  // 18 frames, density ×0.05, ×1, ×20 in three stages of 6 frames; every 3rd frame is a candidate.
  // Three features keep the BIC penalty (∝ d²) small enough for the few samples of a small image.
  scene::Scene scene =
      scene::openScene("builtin:sphere?res=24&frames=18&schedule=0.05,1,20&profile=gaussian", threads(0));
  SelectionSettings s;
  s.features = {"transmittance", "intensity_l", "mean_free_path"};
  s.resolution = 64;
  s.frameStep = 3;
  s.featureQuality = "draft";
  SelectionData data = computeSelectionData(scene, s, threads(0));
  CHECK(data.frames.size() == 6);
  CHECK(data.frames.front().frame == 3);
  CHECK(data.features == s.features);
  for (const auto& f : data.frames) CHECK(f.samples.rows() > 100);
  SelectionResult r = selectExemplars(data, s, threads(0));
  checkFinite(r);
  std::set<int> stages;
  for (int f : r.exemplars) stages.insert((f - 1) / 6);
  for (const auto& step : r.steps) MESSAGE("step: frame " << step.frame << " E " << step.criterion);
  CHECK(stages.size() == r.exemplars.size());
  CHECK(r.exemplars.size() == 3);
}
