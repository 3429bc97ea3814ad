/// Exemplars made from a render (core/learn/exemplar_from_render.h): strokes stay inside the mask
/// and run along the chosen basis, the colour layer is the palette of the colour feature, the
/// result densifies, and missing channels are input errors naming the channel.
#include <doctest/doctest.h>

#include <cmath>

#include <glm/glm.hpp>

#include "learn/densify.h"
#include "learn/exemplar_from_render.h"
#include "util/error.h"

using namespace plume;
using namespace plume::learn;

namespace {

/// A disk of radius 20 px in a 64 × 64 frame, a lightness ramp in x, and a tangential basis.
std::map<std::string, std::vector<float>> diskChannels() {
  const int W = 64, H = 64;
  std::map<std::string, std::vector<float>> c;
  for (const char* n :
       {"intensity_l", "mask", "mean_free_path", "silhouette_guided_para.x", "silhouette_guided_para.y"})
    c[n].resize(std::size_t(W) * H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::size_t i = std::size_t(y) * W + x;
      const double dx = x - 32.0, dy = -(y - 32.0);  // y up
      const double r = std::hypot(dx, dy);
      c["intensity_l"][i] = float(x / 31.5 - 1.0);
      c["mask"][i] = r < 20.0 ? 1.0f : 0.0f;
      c["mean_free_path"][i] = 0.0f;
      c["silhouette_guided_para.x"][i] = r > 0 ? float(-dy / r) : 1.0f;  // counter-clockwise tangent
      c["silhouette_guided_para.y"][i] = r > 0 ? float(dx / r) : 0.0f;
    }
  return c;
}

}  // namespace

TEST_CASE("strokes made from a render stay in the mask and follow the basis") {
  const auto c = diskChannels();
  RenderExemplarSettings s;
  s.spacing = 0.1;
  s.length = 0.15;
  const ExemplarAnnotation e = exemplarFromRender(c, 64, 64, 7, s);
  CHECK(e.frame == 7);
  REQUIRE(e.strokes.size() >= 5);
  const double norm = 63.0;
  for (const StrokeAnnotation& st : e.strokes) {
    for (const glm::dvec2& p : st.points) CHECK(glm::length(p * norm - glm::dvec2(32.0)) < 21.0);
    for (std::size_t k = 1; k < st.points.size(); ++k) {
      // Segment direction (y down) against the tangent at its midpoint (y up → down).
      const glm::dvec2 a = st.points[k - 1] * norm, b = st.points[k] * norm, m = 0.5 * (a + b);
      const glm::dvec2 d = glm::normalize(b - a);
      const glm::dvec2 r = m - glm::dvec2(32.0);
      const glm::dvec2 tangent = glm::normalize(glm::dvec2(r.y, -r.x));  // ccw with y up, in y-down pixels
      CHECK(std::abs(glm::dot(d, tangent)) > 0.9);
    }
    CHECK(st.width == doctest::Approx(s.width));
  }
  // Colour: the palette's ends at the ramp's ends inside the disk, the background outside.
  auto rgb = [&](int x, int y, int k) { return e.color.pixels[(std::size_t(y) * 64 + x) * 4 + std::size_t(k)]; };
  CHECK(rgb(0, 0, 2) == doctest::Approx(s.background.z));
  CHECK(rgb(13, 32, 0) < rgb(50, 32, 0));
  // It densifies into finite maps.
  const DenseAnnotation d = densifyAnnotations(e.strokes, 64, 64, {}, {});
  for (float v : d.orientationX) REQUIRE(std::isfinite(v));
}

TEST_CASE("a render without the chosen basis or with an empty mask is an input error") {
  auto c = diskChannels();
  RenderExemplarSettings s;
  s.basis = "apparent_normal_perp";
  try {
    exemplarFromRender(c, 64, 64, 1, s);
    FAIL("missing basis accepted");
  } catch (const InputError& e) {
    CHECK(e.context().key == "apparent_normal_perp.x");
  }
  for (float& m : c["mask"]) m = 0.0f;
  CHECK_THROWS_AS(exemplarFromRender(c, 64, 64, 1, RenderExemplarSettings{}), InputError);
}
