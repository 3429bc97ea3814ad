/// Training a project's style and transferring it (core/project/train.h): a project whose
/// exemplar colour is a known function of the lightness and whose strokes run left to right
/// trains, saves a style, and transfers finite attribute maps that reproduce the painting on the
/// exemplar frame and keep the stroke direction; unpainted projects are clear input errors.
#include <doctest/doctest.h>

#include <cmath>

#include "attribute_checks.h"
#include "features/feature_io.h"
#include "features/feature_run.h"
#include "learn/orientation_smoothing.h"
#include "learn/style.h"
#include "project/project.h"
#include "project/train.h"
#include "scene/scene.h"
#include "support/test_support.h"
#include "util/error.h"
#include "util/fs.h"
#include "util/json_reader.h"
#include "util/image.h"

using namespace plume;
using namespace plume::project;

namespace {

const char* kScene = "builtin:rising-smoke?res=16&frames=12&width=48&height=48";

/// The project's features for `frames`, computed the way trainProject computes them.
void computeFeatures(const std::filesystem::path& dir, const std::vector<int>& frames, const char* scene = kScene) {
  features::FeatureRunOptions o;
  o.preset = "draft";
  o.settings = features::presetSettings("draft");
  o.settings.width = 48;
  o.frames = frames;
  o.outDir = dir / "features";
  features::computeFeatureSequence(scene::openScene(scene, {}), o, {});
}

Project paintedProject(const std::filesystem::path& dir, const char* scene = kScene) {
  Project p;
  p.scene = scene;
  p.featureQuality = "draft";
  p.featureSettings["width"] = "48";
  computeFeatures(dir, {6}, scene);
  int w = 0, h = 0;
  const auto st = features::readStandardizedFrame(dir / "features", 6, &w, &h);
  learn::ExemplarAnnotation e;
  e.frame = 6;
  e.width = w;
  e.height = h;
  e.color = Image(w, h, 4);
  const auto& l = st.at("intensity_l");
  for (std::size_t i = 0; i < l.size(); ++i) {
    const float x = std::clamp(0.5f * (l[i] + 1.0f), 0.0f, 1.0f);
    e.color.pixels[i * 4 + 0] = 0.2f + 0.6f * x;
    e.color.pixels[i * 4 + 1] = 0.5f;
    e.color.pixels[i * 4 + 2] = 0.8f - 0.6f * x;
    e.color.pixels[i * 4 + 3] = 1.0f;
  }
  for (double y : {0.2, 0.4, 0.6, 0.8}) e.strokes.push_back({{{0.1, y}, {0.5, y + 0.02}, {0.9, y}}, 0.03});
  p.exemplars.push_back(std::move(e));
  return p;
}

}  // namespace

TEST_CASE("a painted project trains a style and transfers finite attributes that follow the painting") {
  test::TempDir dir;
  saveProject(dir.path(), paintedProject(dir.path()));
  const TrainReport r = trainProject(dir.path(), {}, {});
  CHECK(std::filesystem::exists(dir.path() / "style.json"));
  CHECK(r.style.learnFrames == std::vector<int>{6});
  CHECK_FALSE(r.style.features.empty());

  test::TempDir out;
  const json::Json s = transferProject(dir.path(), {6, 9}, out.path(), {}, {});
  CHECK(s["all_finite"].get<bool>());
  const Image a6 = readImage(out.path() / "attributes_0006.exr");
  REQUIRE(a6.channels == 10);  // colour 4, width, length, orientation.x/.y, orientation_raw.x/.y
  // On the exemplar frame the colour reproduces the painting (nearest neighbours of itself).
  const Project p = loadProject(dir.path());
  const Image& painted = p.exemplars.front().color;
  const char* names[3] = {"color.R", "color.G", "color.B"};
  double err = 0.0;
  for (int c = 0; c < 3; ++c) {
    const std::vector<float> v = test::channelOf(a6, names[c]);
    for (std::size_t i = 0; i < v.size(); ++i) err += std::abs(v[i] - painted.pixels[i * 4 + std::size_t(c)]);
  }
  err /= double(a6.width) * a6.height * 3;
  INFO("mean |colour − painting| on the exemplar frame " << err);
  CHECK(err < 0.02);
  // Strokes ran left to right: inside the medium (where the model was trained) the transferred
  // orientation points right on average.
  const auto mask = features::readStandardizedFrame(dir.path() / "features", 6).at("mask");
  const std::vector<float> ox = test::channelOf(a6, "orientation.x");
  double sum = 0.0, count = 0.0;
  for (std::size_t i = 0; i < ox.size(); ++i)
    if (mask[i] > 0.5f) {
      sum += ox[i];
      count += 1.0;
    }
  REQUIRE(count > 20);
  INFO("mean orientation x inside the mask " << sum / count);
  CHECK(sum / count > 0.5);
  CHECK(std::filesystem::exists(out.path() / "attributes_color_0009.png"));

  // The transfer computed of frame 9 only what the style reads (never object_id, which no model
  // uses); the exemplar frame holds everything. A view of frame 9 completes it.
  const scene::Scene scene = scene::openScene(kScene, {});
  CHECK(missingFeatures(dir.path(), p, scene, 6).empty());
  const features::FeatureRequest lack = missingFeatures(dir.path(), p, scene, 9);
  CHECK(lack.channels.count("object_id") == 1);
  CHECK(missingFeatures(dir.path(), p, scene, 9, transferRequest(r.style)).empty());
  ensureFeatures(dir.path(), p, scene, {9}, {});
  CHECK(missingFeatures(dir.path(), p, scene, 9).empty());
  CHECK(features::readFeatureFrame(dir.path() / "features", 9).has("object_id"));
}

TEST_CASE("training an unpainted project or transferring without a style are input errors") {
  test::TempDir dir;
  Project p;
  p.scene = kScene;
  learn::ExemplarAnnotation e;
  e.frame = 6;
  e.width = e.height = 48;
  p.exemplars.push_back(e);
  saveProject(dir.path(), p);
  try {
    trainProject(dir.path(), {}, {});
    FAIL("an unpainted project trained");
  } catch (const InputError& err) {
    CHECK(std::string(err.what()).find("no painted colour layer") != std::string::npos);
  }
  test::TempDir out;
  CHECK_THROWS_AS(transferProject(dir.path(), {6}, out.path(), {}, {}), InputError);
}

TEST_CASE("transfer smooths the orientation over ±w native frames: a farm slice equals the full run") {
  const char* scene = "builtin:rising-smoke?res=16&frames=40&width=48&height=48";
  test::TempDir dir;
  saveProject(dir.path(), paintedProject(dir.path(), scene));
  trainProject(dir.path(), {}, {});
  test::TempDir slice, full;
  std::vector<int> part, all;
  for (int f = 10; f <= 20; ++f) part.push_back(f);
  for (int f = 1; f <= 40; ++f) all.push_back(f);
  const json::Json s = transferProject(dir.path(), part, slice.path(), {}, {});
  CHECK(s["all_finite"].get<bool>());
  CHECK(s["smoothing"]["window_radius"] == 11);
  CHECK(s["smoothing"]["raw_frames_transferred"] == 31);  // frames 1…31, each once
  const json::Json t = transferProject(dir.path(), all, full.path(), {}, {});
  CHECK(t["smoothing"]["raw_frames_transferred"] == 40);
  MESSAGE("40 frames at 48²: transfer " << t["transfer_seconds_per_frame"].get<double>() << " s/frame, smoothing "
                                        << t["smoothing"]["smoothing_seconds_per_frame"].get<double>()
                                        << " s/frame, neighbour orientation "
                                        << t["smoothing"]["neighbour_orientation_seconds"].get<double>() << " s");
  double worst = 0.0;
  for (int f : part) {
    const Image a = readImage(slice.path() / fmt::format("attributes_{:04d}.exr", f));
    const Image b = readImage(full.path() / fmt::format("attributes_{:04d}.exr", f));
    for (const char* c : {"orientation.x", "orientation.y"}) {
      const std::vector<float> va = test::channelOf(a, c), vb = test::channelOf(b, c);
      for (std::size_t i = 0; i < va.size(); ++i) worst = std::max(worst, double(std::abs(va[i] - vb[i])));
    }
  }
  CHECK(worst <= 1e-5);
  // Smoothing improves temporal coherence: consecutive frames' orientations change less.
  auto frameOf = [&](int f, bool raw) {
    const Image a = readImage(full.path() / fmt::format("attributes_{:04d}.exr", f));
    return learn::OrientationFrame{test::channelOf(a, raw ? "orientation_raw.x" : "orientation.x"),
                                   test::channelOf(a, raw ? "orientation_raw.y" : "orientation.y")};
  };
  double rawChange = 0.0, smoothChange = 0.0;
  for (int f = 5; f < 35; ++f) {
    rawChange += learn::meanAngleChange(frameOf(f, true), frameOf(f + 1, true));
    smoothChange += learn::meanAngleChange(frameOf(f, false), frameOf(f + 1, false));
  }
  MESSAGE("mean angle change between consecutive frames: raw " << rawChange / 30 << " rad, smoothed "
                                                               << smoothChange / 30 << " rad");
  CHECK(smoothChange < rawChange);
}

TEST_CASE("train does not overwrite a style of a newer version, or a file that is not a style") {
  test::TempDir dir;
  saveProject(dir.path(), paintedProject(dir.path()));
  trainProject(dir.path(), {}, {});
  trainProject(dir.path(), {}, {});  // its own style: replaced
  const std::filesystem::path style = dir.path() / "style.json";
  json::Json j = json::parseFile(style, json::kStyleFile);
  j["version"] = learn::kStyleVersion + 1;
  fs::writeTextAtomically(style, j.dump());
  const std::string newer = fs::readText(style);
  CHECK_THROWS_WITH_AS(trainProject(dir.path(), {}, {}), doctest::Contains("newer Plume"), InputError);
  CHECK(fs::readText(style) == newer);
  fs::writeTextAtomically(style, R"({"my": "own notes"})");
  CHECK_THROWS_WITH_AS(trainProject(dir.path(), {}, {}), doctest::Contains("not a Plume style"), InputError);
  CHECK(fs::readText(style) == R"({"my": "own notes"})");
}
