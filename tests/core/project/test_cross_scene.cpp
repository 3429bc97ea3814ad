/// Styles are reusable across scenes (paper Fig. 12): a style trained on a builtin smoke shot
/// transfers to a Mantaflow scene of ../shared/data, standardised with that scene's own shot
/// statistics, without error and with finite attribute maps.
#include <doctest/doctest.h>

#include <cmath>

#include "project/project.h"
#include "project/train.h"
#include "support/test_support.h"
#include "util/image.h"

using namespace plume;
using namespace plume::project;

TEST_CASE("a style trained on builtin smoke transfers to a shared Mantaflow scene") {
  const auto shared = test::sharedScene("offset_plume");
  if (!shared) return;  // sharedScene printed why
  test::TempDir source, target, out;
  Project p;
  p.scene = "builtin:rising-smoke?res=32&frames=48&width=64&height=64";
  p.featureQuality = "draft";
  p.featureSettings["width"] = "64";
  learn::ExemplarAnnotation e;
  e.frame = 42;
  e.width = e.height = 64;
  p.exemplars.push_back(e);
  saveProject(source.path(), p);
  exemplarsFromRender(source.path(), {}, {});
  trainProject(source.path(), {}, {});

  Project t;
  t.scene = shared->string();
  t.featureQuality = "draft";
  t.featureSettings["width"] = "64";
  saveProject(target.path(), t);
  const json::Json s = transferProject(target.path(), {24}, out.path(), source.path() / "style.json", {});
  CHECK(s["all_finite"].get<bool>());
  const Image a = readImage(out.path() / "attributes_0024.exr");
  CHECK(a.width == 64);
  for (float v : a.pixels) REQUIRE(std::isfinite(v));
}
