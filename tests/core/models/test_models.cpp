// Learning models (paper §7; spec learning.md §3): known-answer fits, feature selection,
// extremes, style round trip and thread independence, on small synthetic stacks.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include <Eigen/SVD>

#include "learn/color_model.h"
#include "learn/feature_selection.h"
#include "learn/ridge.h"
#include "learn/style.h"
#include "learn/transfer.h"
#include "model_test_data.h"

using namespace plume;
using namespace plume::learn;
using plume::test::TargetFunctions;

namespace {

RunContext threads(int n) {
  RunContext ctx;
  ctx.threads = n;
  ctx.seed = 7;
  return ctx;
}

/// Width = 0.02 + 0.01·f1, length = 0.05 + 0.02·f4 (f_{d−1} when d ≤ 4), orientation = basis 3
/// (the last when nb ≤ 3), colour posterised in f0 only (d < 14), labels = sign of f0.
TargetFunctions simpleTargets(int d, int nb) {
  TargetFunctions fn;
  const int lf = std::min(4, d - 1), ob = std::min(3, nb - 1);
  fn.color = [](const float* f, float* rgba) { test::posterizedColor(f, 4, rgba); };
  fn.width = [](const float* f) { return 0.02f + 0.01f * f[1]; };
  fn.length = [lf](const float* f) { return 0.05f + 0.02f * f[lf]; };
  fn.orientation = [ob](const float*, const float* b, float* dir) {
    dir[0] = b[2 * ob];
    dir[1] = b[2 * ob + 1];
  };
  fn.label = [](const float* f) { return f[0] > 0.0f ? 1 : 0; };
  return fn;
}

std::vector<TrainingFrame> simpleFrames(int w, int h, int d, int nb, int count, float noise = 0.005f) {
  std::vector<TrainingFrame> frames;
  for (int c = 0; c < count; ++c) {
    TrainingFrame f;
    f.frame = 10 + c;
    f.features = test::syntheticStack(w, h, d, nb, 0.7 * c, 99, noise);
    f.targets = test::makeSyntheticTargets(f.features, simpleTargets(d, nb));
    frames.push_back(std::move(f));
  }
  return frames;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

void requireFinite(const TransferredFields& t) {
  for (float v : t.color) REQUIRE(std::isfinite(v));
  for (float v : t.strokeWidth) REQUIRE(std::isfinite(v));
  for (float v : t.strokeLength) REQUIRE(std::isfinite(v));
  for (float v : t.orientationX) REQUIRE(std::isfinite(v));
  for (float v : t.orientationY) REQUIRE(std::isfinite(v));
}

}  // namespace

TEST_CASE("kd-tree: exact search equals brute force, ties by index; approximate with all leaves is exact") {
  const int n = 3000, d = 5;
  std::vector<float> pts(n * d);
  Rng rng(3);
  for (auto& v : pts) v = float(std::round(rng.uniform(-1, 1) * 8) / 8);  // many exact ties
  KdTree tree;
  tree.build(pts, n, d);
  for (int q = 0; q < 200; ++q) {
    float x[d];
    for (float& v : x) v = float(rng.uniform(-1.2, 1.2));
    int ia[5], ib[5], ic[5];
    float da[5], db[5], dc[5];
    REQUIRE(tree.query(x, 5, 0, ia, da) == 5);
    REQUIRE(bruteForceKnn(pts, n, d, x, 5, ib, db) == 5);
    tree.query(x, 5, 1 << 30, ic, dc);
    for (int k = 0; k < 5; ++k) {
      CHECK(ia[k] == ib[k]);
      CHECK(da[k] == db[k]);
      CHECK(ic[k] == ib[k]);
    }
  }
  // Fewer points than k, and a single point.
  KdTree one;
  std::vector<float> p1 = {0.5f, 0.5f};
  one.build(p1, 1, 2);
  int idx[3];
  float dist[3];
  float q[2] = {0, 0};
  CHECK(one.query(q, 3, 0, idx, dist) == 1);
  CHECK(idx[0] == 0);
}

TEST_CASE("colour and labels: a posterised function of one feature is recovered") {
  auto frames = simpleFrames(96, 96, 4, 4, 1);
  StyleSettings st;
  st.color.search = KnnSearch::Exact;
  Style s = trainStyle(frames, st, {}, threads(2));
  CHECK(s.selection.color.chosen == std::vector<std::string>{"intensity_l"});
  // Transfer to another frame of the same "shot".
  FeatureStack other = test::syntheticStack(96, 96, 4, 4, 0.35, 99, 0.005f);
  ExemplarTargets truth = test::makeSyntheticTargets(other, simpleTargets(4, 4));
  TransferredFields t = transferFrame(s, other, threads(2));
  requireFinite(t);
  int wrong = 0, wrongLabel = 0;
  for (int i = 0; i < other.pixels(); ++i) {
    wrong += std::abs(t.color[4 * i] - truth.rgba[4 * i]) > 1e-4f;
    wrongLabel += t.labels[i] != truth.labels[i];
  }
  // Only pixels next to a level boundary may differ.
  CHECK(wrong < other.pixels() / 50);
  CHECK(wrongLabel < other.pixels() / 100);
}

TEST_CASE("width and length: exact linear functions of one feature are recovered") {
  auto frames = simpleFrames(64, 64, 6, 4, 2);
  Style s = trainStyle(frames, {}, {}, threads(2));
  REQUIRE(s.width.features == std::vector<std::string>{"intensity_astar"});
  CHECK(s.width.coef[0] == doctest::Approx(0.01).epsilon(1e-6));
  CHECK(s.width.intercept == doctest::Approx(0.02).epsilon(1e-6));
  REQUIRE(s.length.features == std::vector<std::string>{"gaussian_curvature"});
  CHECK(s.length.coef[0] == doctest::Approx(0.02).epsilon(1e-6));
  CHECK(s.length.intercept == doctest::Approx(0.05).epsilon(1e-6));
  // Selection off: every feature, the others get ≈ 0.
  StyleSettings off;
  off.selection.enabled = false;
  Style all = trainStyle(frames, off, {}, threads(2));
  REQUIRE(all.width.coef.size() == 6);
  for (int k = 0; k < 6; ++k) CHECK(all.width.coef[k] == doctest::Approx(k == 1 ? 0.01 : 0.0).epsilon(1e-5));
}

TEST_CASE("BayesianRidge from sums equals the SVD algorithm on rows") {
  // scikit-learn's algorithm written directly on the rows (thin SVD), against fitBayesianRidge.
  const int n = 500, p = 3;
  Rng rng(5);
  Eigen::MatrixXd X(n, p);
  Eigen::VectorXd y(n);
  RegressionSums sums(p, 1);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < p; ++k) X(i, k) = rng.uniform(-1, 1);
    y[i] = 0.3 * X(i, 0) - 0.7 * X(i, 2) + 0.2 + 0.3 * rng.uniform(-1, 1);
    sums.n += 1;
    sums.sx += X.row(i).transpose();
    sums.sy[0] += y[i];
    sums.sxx += X.row(i).transpose() * X.row(i);
    sums.sxy.col(0) += X.row(i).transpose() * y[i];
    sums.syy[0] += y[i] * y[i];
  }
  const Eigen::VectorXd xm = X.colwise().mean();
  const double ym = y.mean();
  const Eigen::MatrixXd Xc = X.rowwise() - xm.transpose();
  const Eigen::VectorXd yc = y.array() - ym;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Xc, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd e = svd.singularValues().array().square();
  const Eigen::MatrixXd V = svd.matrixV();
  double alpha = 1.0 / (yc.squaredNorm() / n + std::numeric_limits<double>::epsilon()), lambda = 1.0;
  Eigen::VectorXd coef, old;
  auto update = [&] {
    coef = V * (V.transpose() * (Xc.transpose() * yc)).cwiseQuotient((e.array() + lambda / alpha).matrix());
  };
  for (int it = 0; it < 300; ++it) {
    update();
    const double rmse = (yc - Xc * coef).squaredNorm();
    const double gamma = (alpha * e.array() / (lambda + alpha * e.array())).sum();
    lambda = (gamma + 2e-6) / (coef.squaredNorm() + 2e-6);
    alpha = (n - gamma + 2e-6) / (rmse + 2e-6);
    if (it != 0 && (old - coef).cwiseAbs().sum() < 1e-3) break;
    old = coef;
  }
  update();
  const LinearScalarModel m = fitBayesianRidge(sums, 0);
  for (int k = 0; k < p; ++k) CHECK(m.coef[k] == doctest::Approx(coef[k]).epsilon(1e-9));
  CHECK(m.intercept == doctest::Approx(ym - xm.dot(coef)).epsilon(1e-9));
  CHECK(m.alpha == doctest::Approx(alpha).epsilon(1e-9));
  CHECK(m.lambda == doctest::Approx(lambda).epsilon(1e-9));
}

TEST_CASE("orientation: a target equal to one basis gets weight 1 on it and 0 elsewhere") {
  auto frames = simpleFrames(64, 64, 5, 6, 2);
  StyleSettings off;
  off.selection.enabled = false;
  for (const Style& s : {trainStyle(frames, {}, {}, threads(2)), trainStyle(frames, off, {}, threads(2))}) {
    const Eigen::MatrixXd& th = s.orientation.theta;
    REQUIRE(th.rows() == 6);
    for (int j = 0; j < th.rows(); ++j)
      for (int k = 0; k < th.cols(); ++k)
        CHECK(th(j, k) == doctest::Approx(j == 3 && k == 0 ? 1.0 : 0.0).epsilon(1e-4));
    CHECK(s.orientation.trainingPixels == doctest::Approx(2 * 64 * 64));
  }
  Style s = trainStyle(frames, {}, {}, threads(2));
  CHECK(s.orientation.features.empty());  // the constant alone explains it
  TransferredFields t = transferFrame(s, frames[0].features, threads(1));
  for (int i = 0; i < frames[0].features.pixels(); ++i) {
    CHECK(t.orientationX[i] == doctest::Approx(frames[0].targets.orientationX[i]).epsilon(1e-4));
    CHECK(t.orientationY[i] == doctest::Approx(frames[0].targets.orientationY[i]).epsilon(1e-4));
  }
}

TEST_CASE("feature selection picks the informative features and drops noise") {
  // d = 8: widths depend on f1, lengths on f4; orientation = (1 + f2)·b1 + b3·f5; colour on f0.
  // f6 is pure pixel noise, f7 a smooth uninformative field.
  auto frames = simpleFrames(128, 128, 8, 4, 2);
  for (auto& f : frames) {
    Rng rng(hashValues({1, std::uint64_t(f.frame)}));
    const int d = f.features.dims();
    for (int i = 0; i < f.features.pixels(); ++i) f.features.values[std::size_t(i) * d + 6] = float(rng.uniform(-1, 1));
    TargetFunctions fn = simpleTargets(8, 4);
    fn.orientation = [](const float* x, const float* b, float* dir) {
      dir[0] = (1.0f + x[2]) * b[2] + x[5] * b[6];
      dir[1] = (1.0f + x[2]) * b[3] + x[5] * b[7];
    };
    f.targets = test::makeSyntheticTargets(f.features, fn);
  }
  Style s = trainStyle(frames, {}, {}, threads(2));
  const FeatureSelection& sel = s.selection;
  CHECK(sel.width.chosen == std::vector<std::string>{"intensity_astar"});
  CHECK(sel.length.chosen == std::vector<std::string>{"gaussian_curvature"});
  CHECK(contains(sel.orientation.chosen, "intensity_bstar"));
  CHECK(contains(sel.orientation.chosen, "mean_curvature"));
  CHECK(contains(sel.color.chosen, "intensity_l"));
  for (const auto* a : {&sel.width, &sel.length, &sel.orientation, &sel.color}) {
    CHECK_FALSE(contains(a->chosen, "apparent_normal_x"));  // noise
    CHECK_FALSE(contains(a->chosen, "apparent_normal_y"));  // smooth, uninformative
    CHECK(a->selected);
    CHECK(a->error < a->baselineError);
    REQUIRE(a->importance.size() == 8);
    for (const auto& imp : a->importance)
      if (imp.chosen) CHECK(imp.importance > 0.0);
  }
}

TEST_CASE("a feature constant in the scene (absent velocity) is never a candidate nor required") {
  auto frames = simpleFrames(64, 64, 6, 4, 1);
  for (int i = 0; i < frames[0].features.pixels(); ++i) frames[0].features.values[std::size_t(i) * 6 + 3] = 0.0f;
  Style s = trainStyle(frames, {}, {}, threads(2));
  for (const auto& imp : s.selection.width.importance)
    if (imp.name == "intensity_l_gradient") CHECK_FALSE(imp.candidate);
  CHECK_FALSE(contains(s.requiredFeatures(), "intensity_l_gradient"));
  // Transfer to a stack that lacks it entirely.
  FeatureStack lacking = frames[0].features;
  lacking.featureNames.erase(lacking.featureNames.begin() + 3);
  std::vector<float> v;
  for (int i = 0; i < lacking.pixels(); ++i)
    for (int k = 0; k < 6; ++k)
      if (k != 3) v.push_back(frames[0].features.values[std::size_t(i) * 6 + k]);
  lacking.values = v;
  TransferredFields t = transferFrame(s, lacking, threads(2));
  requireFinite(t);
}

TEST_CASE("extremes: collinear and constant features, selection off") {
  auto frames = simpleFrames(48, 48, 5, 4, 1);
  auto& fs = frames[0].features;
  for (int i = 0; i < fs.pixels(); ++i) {
    fs.values[std::size_t(i) * 5 + 2] = 2.0f * fs.values[std::size_t(i) * 5 + 1];  // collinear with f1
    fs.values[std::size_t(i) * 5 + 3] = 0.5f;                                      // constant
  }
  frames[0].targets = test::makeSyntheticTargets(fs, simpleTargets(5, 4));
  StyleSettings off;
  off.selection.enabled = false;
  Style s = trainStyle(frames, off, {}, threads(2));
  CHECK(s.width.coef[3] == 0.0);
  TransferredFields t = transferFrame(s, fs, threads(2));
  requireFinite(t);
  for (int i = 0; i < fs.pixels(); ++i)
    CHECK(t.strokeWidth[i] == doctest::Approx(frames[0].targets.strokeWidth[i]).epsilon(1e-4));
  CHECK(s.orientation.rank < s.orientation.theta.size());
}

TEST_CASE("extremes: empty alpha mask, single pixel, NaN features") {
  SUBCASE("empty alpha mask: InputError for orientation") {
    auto frames = simpleFrames(32, 32, 3, 2, 1);
    frames[0].targets.alpha.assign(32 * 32, 0.0f);
    CHECK_THROWS_AS(trainStyle(frames, {}, {}, threads(2)), InputError);
  }
  SUBCASE("single-pixel training set: selection falls back, outputs finite") {
    auto frames = simpleFrames(1, 1, 3, 2, 1);
    Style s = trainStyle(frames, {}, {}, threads(2));
    CHECK_FALSE(s.selection.width.selected);
    CHECK(s.color.size() == 1);
    FeatureStack big = test::syntheticStack(16, 16, 3, 2, 1.0, 5);
    TransferredFields t = transferFrame(s, big, threads(2));
    requireFinite(t);
    CHECK(t.color[0] == frames[0].targets.rgba[0]);
    CHECK(t.strokeWidth[7] == doctest::Approx(std::max(0.001f, frames[0].targets.strokeWidth[0])));
  }
  SUBCASE("NaN in a feature: InputError naming it, at training and at transfer") {
    auto frames = simpleFrames(16, 16, 3, 2, 1);
    Style s = trainStyle(frames, {}, {}, threads(2));
    frames[0].features.values[5 * 3 + 1] = std::numeric_limits<float>::quiet_NaN();
    try {
      trainStyle(frames, {}, {}, threads(2));
      FAIL("no error");
    } catch (const InputError& e) {
      CHECK(e.context().key == "intensity_astar");
      CHECK(std::string(e.what()).find("intensity_astar") != std::string::npos);
    }
    StyleSettings off;
    off.selection.enabled = false;
    Style all = trainStyle(simpleFrames(16, 16, 3, 2, 1), off, {}, threads(2));
    CHECK_THROWS_AS(transferFrame(all, frames[0].features, threads(2)), InputError);
  }
  SUBCASE("infinite basis at transfer") {
    auto frames = simpleFrames(16, 16, 3, 2, 1);
    Style s = trainStyle(frames, {}, {}, threads(2));
    frames[0].features.bases[3] = std::numeric_limits<float>::infinity();
    CHECK_THROWS_AS(transferFrame(s, frames[0].features, threads(2)), InputError);
  }
}

TEST_CASE("style JSON round trip is exact, and strict") {
  auto frames = simpleFrames(48, 48, 5, 4, 2);
  features::StandardizationStats stats;
  stats.frames = 3;
  stats.lightnessMax = 1.2345678901234567;
  Style s = trainStyle(frames, {}, stats, threads(2));
  const auto path = std::filesystem::temp_directory_path() / "plume_test_style.json";
  saveStyle(s, path);
  Style r = loadStyle(path);
  CHECK(styleToJson(r) == styleToJson(s));
  CHECK(r.color.points == s.color.points);
  CHECK(r.color.labels == s.color.labels);
  CHECK(r.width.coef == s.width.coef);
  CHECK(r.orientation.theta == s.orientation.theta);
  CHECK(r.standardization.lightnessMax == stats.lightnessMax);
  const TransferredFields a = transferFrame(s, frames[1].features, threads(2));
  const TransferredFields b = transferFrame(r, frames[1].features, threads(2));
  CHECK(a.color == b.color);
  CHECK(a.orientationX == b.orientationX);
  CHECK(a.strokeLength == b.strokeLength);
  CHECK(a.labels == b.labels);

  nlohmann::json j = styleToJson(s);
  j["width"]["typo"] = 1;
  try {
    styleFromJson(j, "style.json");
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(e.context().file == "style.json");
    CHECK(std::string(e.what()).find("typo") != std::string::npos);
  }
  j = styleToJson(s);
  j["color"].erase("rgba");
  CHECK_THROWS_AS(styleFromJson(j, "style.json"), InputError);
  j = styleToJson(s);
  j["color"]["points"] = "abc";
  CHECK_THROWS_AS(styleFromJson(j, "style.json"), InputError);
  j = styleToJson(s);
  j["version"] = 99;
  CHECK_THROWS_AS(styleFromJson(j, "style.json"), InputError);
  std::filesystem::remove(path);
}

TEST_CASE("same style and transfer for 1 and 2 threads") {
  auto frames = simpleFrames(64, 64, 6, 4, 2);
  Style a = trainStyle(frames, {}, {}, threads(1));
  Style b = trainStyle(frames, {}, {}, threads(2));
  CHECK(styleToJson(a) == styleToJson(b));
  const TransferredFields ta = transferFrame(a, frames[0].features, threads(1));
  const TransferredFields tb = transferFrame(b, frames[0].features, threads(2));
  CHECK(ta.color == tb.color);
  CHECK(ta.strokeWidth == tb.strokeWidth);
  CHECK(ta.orientationY == tb.orientationY);
}

TEST_CASE("featureStackFromChannels orders features and bases canonically") {
  const int w = 4, h = 3, n = w * h;
  std::map<std::string, std::vector<float>> ch;
  ch["transmittance"] = std::vector<float>(n, 0.5f);
  ch["intensity_l"] = std::vector<float>(n, 0.1f);
  ch["temperature"] = std::vector<float>(n, 0.2f);
  ch["unknown"] = std::vector<float>(n, 9.0f);
  ch["silhouette_guided_perp.x"] = std::vector<float>(n, 1.0f);
  ch["silhouette_guided_perp.y"] = std::vector<float>(n, 0.0f);
  ch["intensity_gradient_para.x"] = std::vector<float>(n, 0.0f);
  ch["intensity_gradient_para.y"] = std::vector<float>(n, -1.0f);
  ch["mask"] = std::vector<float>(n, 1.0f);
  FeatureStack s = featureStackFromChannels(ch, w, h);
  CHECK(s.featureNames == std::vector<std::string>{"intensity_l", "transmittance", "temperature"});
  CHECK(s.basisNames == std::vector<std::string>{"intensity_gradient_para", "silhouette_guided_perp"});
  CHECK(s.pixel(5)[1] == 0.5f);
  CHECK(s.basis(5)[1] == -1.0f);
  CHECK(s.basis(5)[2] == 1.0f);
  CHECK(s.mask.size() == std::size_t(n));
  ch["apparent_normal_x.x"] = std::vector<float>(n, 1.0f);  // not a basis name: ignored
  ch["mean_free_path_gradient_perp.x"] = std::vector<float>(n, 1.0f);
  CHECK_THROWS_AS(featureStackFromChannels(ch, w, h), InputError);  // .y missing
  ch.erase("mean_free_path_gradient_perp.x");
  ch["intensity_l"][3] = std::numeric_limits<float>::infinity();
  CHECK_THROWS_AS(featureStackFromChannels(ch, w, h), InputError);
}

TEST_CASE("base64 round trip") {
  for (std::size_t len : {0, 1, 2, 3, 4, 5, 100}) {
    std::vector<unsigned char> bytes(len);
    for (std::size_t i = 0; i < len; ++i) bytes[i] = static_cast<unsigned char>(i * 37 + 11);
    CHECK(base64Decode(base64Encode(bytes.data(), len)) == bytes);
  }
  CHECK(base64Encode("Man", 3) == "TWFu");
  CHECK(base64Encode("Ma", 2) == "TWE=");
  CHECK_THROWS_AS(base64Decode("TW=u"), InputError);
}
