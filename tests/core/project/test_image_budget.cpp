/// Images sized by a camera or a setting are sized and checked against the memory budget before
/// they are allocated (issue 17): over it, an error naming the size; absurd sizes are refused.
#include <doctest/doctest.h>

#include "features/frame_features.h"
#include "features/feature_settings.h"
#include "project/frame_render.h"
#include "scene/camera.h"
#include "scene/scene.h"
#include "util/error.h"
#include "util/memory_budget.h"

using namespace plume;

namespace {

/// Restores the default budget when a test ends, however it ends.
struct BudgetOf {
  explicit BudgetOf(std::uint64_t bytes) { memory::setBudget(bytes); }
  ~BudgetOf() { memory::setBudget(0); }
};

}  // namespace

TEST_CASE("feature images over the memory budget are refused before they are allocated, naming their size") {
  const scene::Scene s = scene::openScene("builtin:sphere?res=8&frames=1", {});
  features::FeatureSettings fs = features::presetSettings("draft");
  fs.width = 1024;
  {
    BudgetOf budget(std::uint64_t(64) << 20);
    CHECK_THROWS_WITH_AS(features::featureCamera(s, 1, fs), doctest::Contains("computing 1024×1024 feature images needs 768 MiB, over the memory budget of 64 MiB"),
                         InputError);
  }
  CHECK(features::featureCamera(s, 1, fs).height == 1024);
}

TEST_CASE("a canvas over the memory budget, or of an absurd aspect, is refused naming its size") {
  paint::PaintSettings ps;
  ps.canvasWidth = 4096;
  {
    BudgetOf budget(std::uint64_t(64) << 20);
    CHECK_THROWS_WITH_AS(project::renderCanvas(ps, 512, 512), doctest::Contains("painting on a 4096×4096 canvas needs"),
                         InputError);
  }
  CHECK(project::renderCanvas(ps, 512, 256).height == 2048);
  CHECK_THROWS_WITH_AS(project::renderCanvas(ps, 1, 100000), doctest::Contains("over 65536 pixels a side"), InputError);
}

TEST_CASE("a camera image over 65536 pixels a side is a damaged file, not an allocation") {
  scene::Camera c;
  c.width = 70000;
  CHECK_THROWS_WITH_AS(c.validate("camera"), doctest::Contains("camera image size 70000x512 is over 65536"), InputError);
}
