/// Import of the released code's exemplars (core/project/release_exemplars.h): annotation_NNN.json
/// + exemplar_NNN.png + alpha_NNN.png written by the test become the project's exemplar of frame
/// NNN (strokes, colour as painted, mask from the alpha channel), the project trains on it, and
/// missing or mismatched files are input errors naming the file.
#include <doctest/doctest.h>

#include <cmath>

#include "learn/annotation.h"
#include "project/project.h"
#include "project/release_exemplars.h"
#include "project/train.h"
#include "support/test_support.h"
#include "util/error.h"
#include "util/image.h"

using namespace plume;
using namespace plume::project;

namespace {

const char* kScene = "builtin:rising-smoke?res=16&frames=12&width=48&height=48";

/// Writes a release exemplar of `frame` (size w × h) into dir; the colour is a left-to-right
/// ramp, the alpha a disc.
void writeRelease(const std::filesystem::path& dir, int frame, int w, int h, int alphaW = -1) {
  std::vector<learn::StrokeAnnotation> strokes;
  for (double y : {0.25, 0.5, 0.75}) strokes.push_back({{{0.1, y}, {0.5, y + 0.01}, {0.9, y}}, 0.03});
  learn::writeReleaseAnnotations(dir / fmt::format("annotation_{:03d}.json", frame), strokes);
  Image color(w, h, 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      color.at(x, y, 0) = float(x) / float(w - 1);
      color.at(x, y, 1) = float(y) / float(h - 1);
      color.at(x, y, 2) = 0.5f;
      color.at(x, y, 3) = 254.0f / 255.0f;
    }
  writeImage(dir / fmt::format("exemplar_{:03d}.png", frame), color);
  const int aw = alphaW > 0 ? alphaW : w;
  Image alpha(aw, h, 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < aw; ++x) {
      const bool in = std::hypot(x - aw / 2.0, y - h / 2.0) < 0.35 * h;
      for (int c = 0; c < 3; ++c) alpha.at(x, y, c) = in ? color.at(std::min(x, w - 1), y, c) : 0.0f;
      alpha.at(x, y, 3) = in ? 1.0f : 0.0f;
    }
  writeImage(dir / fmt::format("alpha_{:03d}.png", frame), alpha);
}

std::filesystem::path newProject(const std::filesystem::path& dir) {
  Project p;
  p.scene = kScene;
  p.featureQuality = "draft";
  p.featureSettings["width"] = "48";
  saveProject(dir, p);
  return dir;
}

}  // namespace

TEST_CASE("the release's annotation, exemplar and alpha files become a project exemplar that trains") {
  test::TempDir release, dir;
  writeRelease(release.path(), 7, 48, 48);
  newProject(dir.path());
  const std::vector<int> frames = importReleaseExemplars(dir.path(), release.path(), {});
  CHECK(frames == std::vector<int>{7});
  const Project p = loadProject(dir.path());
  const learn::ExemplarAnnotation* e = p.exemplar(7);
  REQUIRE(e);
  CHECK(e->width == 48);
  CHECK(e->strokes.size() == 3);
  CHECK(e->strokes[1].points[1].y == doctest::Approx(0.51).epsilon(1e-9));
  REQUIRE(e->color.channels == 4);
  CHECK(e->color.at(47, 0, 0) == doctest::Approx(1.0).epsilon(1e-6));
  CHECK(e->color.at(0, 47, 1) == doctest::Approx(1.0).epsilon(1e-6));
  CHECK(e->color.at(10, 10, 3) == doctest::Approx(254.0 / 255.0).epsilon(1e-6));
  REQUIRE(e->mask.channels == 1);
  CHECK(e->mask.at(24, 24, 0) == 1.0f);  // inside the disc (row 0 at the top, unflipped)
  CHECK(e->mask.at(0, 0, 0) == 0.0f);
  const TrainReport r = trainProject(dir.path(), {}, {});
  CHECK(r.style.learnFrames == std::vector<int>{7});
  // Re-importing replaces the exemplar (no duplicate frame).
  importReleaseExemplars(dir.path(), release.path(), {});
  CHECK(loadProject(dir.path()).exemplars.size() == 1);
}

TEST_CASE("release import: a folder holding exemplar/ works; missing and mismatched files name the file") {
  test::TempDir root, dir;
  std::filesystem::create_directories(root.path() / "exemplar");
  writeRelease(root.path() / "exemplar", 114, 48, 48);
  newProject(dir.path());
  CHECK(importReleaseExemplars(dir.path(), root.path(), {}) == std::vector<int>{114});

  auto errorFile = [&](const std::filesystem::path& from) {
    try {
      importReleaseExemplars(dir.path(), from, {});
    } catch (const InputError& err) {
      return std::filesystem::path(err.context().file).filename().string();
    }
    return std::string("no error");
  };
  test::TempDir badAlpha;
  writeRelease(badAlpha.path(), 8, 48, 48, 40);
  CHECK(errorFile(badAlpha.path()) == "alpha_008.png");
  test::TempDir noImage;
  writeRelease(noImage.path(), 9, 48, 48);
  std::filesystem::remove(noImage.path() / "exemplar_009.png");
  CHECK(errorFile(noImage.path()) == "exemplar_009.png");
  test::TempDir noAnnotation;
  writeRelease(noAnnotation.path(), 9, 48, 48);
  writeRelease(noAnnotation.path(), 10, 48, 48);
  std::filesystem::remove(noAnnotation.path() / "annotation_010.json");
  CHECK(errorFile(noAnnotation.path()) == "annotation_010.json");
  test::TempDir empty;
  CHECK_THROWS_AS(importReleaseExemplars(dir.path(), empty.path(), {}), InputError);
  // Another size than the project's exemplar of that frame.
  test::TempDir bigger;
  writeRelease(bigger.path(), 114, 64, 64);
  CHECK(errorFile(bigger.path()) == "exemplar_114.png");
  // Nothing was saved by the failed imports.
  CHECK(loadProject(dir.path()).exemplars.size() == 1);
}
