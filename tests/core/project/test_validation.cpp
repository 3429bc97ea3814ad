/// Held-out validation of the learned style (issue 5): exemplars made from the render of two
/// frames of a small smoke shot; the style trained on one predicts the other's colour, width,
/// length and orientation. The bounds are 1.5× the errors measured when the test was written
/// (printed), so a regression in features, densification or the models shows here.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "attribute_checks.h"
#include "features/feature_run.h"
#include "learn/color_model.h"
#include "learn/densify.h"
#include "project/project.h"
#include "project/train.h"
#include "support/test_support.h"
#include "util/image.h"

using namespace plume;
using namespace plume::project;

namespace {

// Errors measured when the test was written (2026-12-13); the bounds are 1.5× these.
constexpr double kMeasuredDeltaE = 2.00, kMeasuredWidth = 0.140, kMeasuredLength = 0.070, kMeasuredAngle = 31.7;

/// A project of `scene` (draft features `size` wide) with blank exemplars at `frames`.
Project blankProject(const std::string& scene, int size, std::initializer_list<int> frames) {
  Project p;
  p.scene = scene;
  p.featureQuality = "draft";
  p.featureSettings["width"] = std::to_string(size);
  for (int f : frames) {
    learn::ExemplarAnnotation e;
    e.frame = f;
    e.width = e.height = size;
    p.exemplars.push_back(e);
  }
  return p;
}

/// A small smoke shot with exemplars 36 and 42 made from its render.
void makeTwoExemplarProject(const std::filesystem::path& dir, std::optional<int> validationFrame = {}) {
  Project p = blankProject("builtin:rising-smoke?res=32&frames=48&width=96&height=96", 96, {36, 42});
  p.validationFrame = validationFrame;
  saveProject(dir, p);
  learn::RenderExemplarSettings rs;
  rs.spacing = 0.04;
  exemplarsFromRender(dir, rs, {});
}

}  // namespace

TEST_CASE("a style trained on one exemplar frame predicts a held-out frame") {
  test::TempDir dir;
  makeTwoExemplarProject(dir.path());
  // Train on frame 36 only: drop 42 from the project, keep its annotation for checking.
  Project made = loadProject(dir.path());
  const learn::ExemplarAnnotation heldOut = *made.exemplar(42);
  made.exemplars.erase(made.exemplars.begin() + 1);
  saveProject(dir.path(), made);
  trainProject(dir.path(), {}, {});
  test::TempDir out;
  learn::RelocationSettings noFluctuation;
  noFluctuation.enabled = false;
  transferProject(dir.path(), {42}, out.path(), {}, {}, noFluctuation);
  const Image a = readImage(out.path() / "attributes_0042.exr");

  const std::vector<float> r = test::channelOf(a, "color.R"), g = test::channelOf(a, "color.G"),
                           b = test::channelOf(a, "color.B");
  const std::vector<float> w = test::channelOf(a, "width"), l = test::channelOf(a, "length");
  const std::vector<float> ox = test::channelOf(a, "orientation.x"), oy = test::channelOf(a, "orientation.y");
  const learn::DenseAnnotation truth = learn::densifyAnnotations(heldOut.strokes, 96, 96, {}, {});
  double dE = 0.0, wErr = 0.0, lErr = 0.0, angle = 0.0, n = 0.0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    if (heldOut.mask.pixels[i] < 0.5f) continue;
    const float* t = &heldOut.color.pixels[i * 4];
    const float pred[3] = {r[i], g[i], b[i]};
    dE += learn::deltaE(pred, t);
    wErr += std::abs(w[i] - truth.strokeWidth[i]) / truth.strokeWidth[i];
    lErr += std::abs(l[i] - truth.strokeLength[i]) / truth.strokeLength[i];
    const double dot =
        std::clamp(double(ox[i]) * truth.orientationX[i] + double(oy[i]) * truth.orientationY[i], -1.0, 1.0);
    angle += std::acos(dot) * 180.0 / std::numbers::pi;
    n += 1.0;
  }
  REQUIRE(n > 100);
  dE /= n;
  wErr /= n;
  lErr /= n;
  angle /= n;
  MESSAGE("held-out frame 42 (trained on 36), inside the mask: colour ΔE "
          << dE << ", width relative error " << wErr << ", length " << lErr << ", orientation angle " << angle << "°");
  CHECK(dE < 1.5 * kMeasuredDeltaE);
  CHECK(wErr < 1.5 * kMeasuredWidth);
  CHECK(lErr < 1.5 * kMeasuredLength);
  CHECK(angle < 1.5 * kMeasuredAngle);
}

TEST_CASE("a painted validation frame is held out of training and its error reported") {
  test::TempDir dir;
  makeTwoExemplarProject(dir.path(), 42);
  const TrainReport r = trainProject(dir.path(), {}, {});
  CHECK(r.style.learnFrames == std::vector<int>{36});
  REQUIRE(r.validation);
  CHECK(r.validation->frame == 42);
  CHECK(r.validation->pixels > 100);
  MESSAGE("validation frame 42: colour ΔE " << r.validation->colorDeltaE << ", width " << r.validation->widthRelative
                                            << ", length " << r.validation->lengthRelative << ", orientation "
                                            << r.validation->orientationDegrees << "° (unsmoothed)");
  CHECK(r.validation->colorDeltaE < 1.5 * kMeasuredDeltaE);
  CHECK(r.validation->widthRelative < 1.5 * kMeasuredWidth);
  CHECK(r.validation->lengthRelative < 1.5 * kMeasuredLength);
  CHECK(r.validation->orientationDegrees < 1.5 * kMeasuredAngle);
  bool said = false;
  for (const std::string& w : r.warnings) said |= w.find("frame 42 is the validation frame") != std::string::npos;
  CHECK(said);
  // Painted alone, the validation frame is trained on (nothing else to learn from), unchecked.
  Project p = loadProject(dir.path());
  p.exemplars.erase(p.exemplars.begin());
  saveProject(dir.path(), p);
  const TrainReport alone = trainProject(dir.path(), {}, {});
  CHECK(alone.style.learnFrames == std::vector<int>{42});
  CHECK_FALSE(alone.validation);
}

TEST_CASE("exemplar-from-render does not replace a painted exemplar without force") {
  test::TempDir dir;
  saveProject(dir.path(), blankProject("builtin:rising-smoke?res=16&frames=12&width=32&height=32", 32, {4, 9}));
  exemplarsFromRender(dir.path(), {}, {});  // blank exemplars: nothing painted to lose
  exemplarsFromRender(dir.path(), {}, {});  // made from the render: replaced again freely
  // The artist paints over frame 9 (its layer is no longer the render's).
  Project painted = loadProject(dir.path());
  painted.exemplars[1].madeFrom.clear();
  painted.exemplars[1].color = Image(32, 32, 4, 0.25f);
  saveProject(dir.path(), painted);
  const std::vector<float> before = loadProject(dir.path()).exemplars[1].color.pixels;
  CHECK_THROWS_WITH_AS(exemplarsFromRender(dir.path(), {}, {}), doctest::Contains("frame(s) 9 are painted"),
                       InputError);
  CHECK(loadProject(dir.path()).exemplars[1].color.pixels == before);  // untouched
  exemplarsFromRender(dir.path(), {}, {}, /*force=*/true);
  CHECK_FALSE(loadProject(dir.path()).exemplars[1].madeFrom.empty());
}
