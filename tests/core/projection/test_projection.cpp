// Acceptance: Plume's camera and VDB placement put the plume where Cycles rendered it.
// The screen-space bounding box of the voxels above a small density threshold, projected with
// Plume's camera, must match the extent of the plume in the Cycles renders of ../shared/data
// (pixels clearly above the background) within 3 pixels.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "scene/scene.h"
#include "support/test_support.h"
#include "util/image.h"

using namespace plume;
using namespace plume::scene;

namespace {

struct PixelBox {
  double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
  void extend(double x, double y) {
    x0 = std::min(x0, x);
    y0 = std::min(y0, y);
    x1 = std::max(x1, x);
    y1 = std::max(y1, y);
  }
};

/// Pixels whose luminance clearly differs from the background (the median of the border
/// pixels): by more than a quarter of the background's own luminance (lit smoke is brighter,
/// shadowed smoke can be darker than what it hides). Box in pixel-edge units.
PixelBox renderedExtent(const Image& img) {
  auto lum = [&](int x, int y) {
    return 0.2126 * img.at(x, y, 0) + 0.7152 * img.at(x, y, 1) + 0.0722 * img.at(x, y, 2);
  };
  std::vector<double> border;
  for (int x = 0; x < img.width; ++x) border.push_back(lum(x, 0)), border.push_back(lum(x, img.height - 1));
  for (int y = 0; y < img.height; ++y) border.push_back(lum(0, y)), border.push_back(lum(img.width - 1, y));
  std::nth_element(border.begin(), border.begin() + border.size() / 2, border.end());
  double bg = border[border.size() / 2];
  double threshold = 0.25 * bg;
  PixelBox box;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if (std::abs(lum(x, y) - bg) > threshold) box.extend(x, y), box.extend(x + 1, y + 1);
  return box;
}

/// Projects the region where the trilinearly interpolated density (what a renderer such as
/// Cycles integrates) exceeds `threshold`, sampled at quarter-voxel spacing.
PixelBox projectedExtent(const DenseGrid& density, const Camera& cam, double threshold) {
  PixelBox box;
  glm::ivec3 d = density.dims();
  const int n = 4;
  for (int k = -n; k < d.z * n + n; ++k)
    for (int j = -n; j < d.y * n + n; ++j)
      for (int i = -n; i < d.x * n + n; ++i) {
        glm::dvec3 p((i + 0.5) / n - 0.5, (j + 0.5) / n - 0.5, (k + 0.5) / n - 0.5);
        if (density.sampleTrilinear(p) <= threshold) continue;
        glm::dvec3 w = glm::dvec3(density.indexToWorld() * glm::dvec4(p, 1.0));
        if (auto q = cam.project(w)) box.extend(q->x, q->y);
      }
  return box;
}

void checkScene(const std::string& name, int frame) {
  auto dir = test::sharedScene(name);
  if (!dir) return;
  Scene s = openScene(dir->string(), {});
  VolumeFrame vf = s.volume->load(frame, {});
  const DenseGrid* density = vf.find(channel::kDensity);
  REQUIRE(density);
  Camera cam = s.camera.at(frame);
  Image img = readImage(*dir / "render" / fmt::format("{}_{:04d}.exr", name, frame));
  REQUIRE(img.width == cam.width);
  REQUIRE(img.height == cam.height);
  PixelBox rendered = renderedExtent(img);
  // Density threshold: an optical depth of 0.01 per voxel (σ_t = extinction scale × density,
  // times the voxel size), the faintest smoke that shifts a pixel by a quarter of the
  // background's luminance under the scenes' sun.
  const double opticalDepthPerVoxel = 0.01;
  PixelBox projected =
      projectedExtent(*density, cam, opticalDepthPerVoxel / (s.extinctionScale * density->voxelSize().x));
  INFO(name << " frame " << frame << ": rendered x " << rendered.x0 << "–" << rendered.x1 << " y " << rendered.y0 << "–"
            << rendered.y1 << ", projected x " << projected.x0 << "–" << projected.x1 << " y " << projected.y0 << "–"
            << projected.y1);
  std::cerr << name << " frame " << frame << ": rendered [" << rendered.x0 << ", " << rendered.x1 << "] × ["
            << rendered.y0 << ", " << rendered.y1 << "], projected [" << projected.x0 << ", " << projected.x1 << "] × ["
            << projected.y0 << ", " << projected.y1 << "]\n";
  CHECK(std::abs(projected.x0 - rendered.x0) <= 3.0);
  CHECK(std::abs(projected.x1 - rendered.x1) <= 3.0);
  CHECK(std::abs(projected.y0 - rendered.y0) <= 3.0);
  CHECK(std::abs(projected.y1 - rendered.y1) <= 3.0);
}

}  // namespace

TEST_CASE("projected plume matches the Cycles render of offset_plume") {
  checkScene("offset_plume", 12);
  checkScene("offset_plume", 24);
}

TEST_CASE("projected plume matches the Cycles render of small_fire") {
  checkScene("small_fire", 12);
  checkScene("small_fire", 24);
}
