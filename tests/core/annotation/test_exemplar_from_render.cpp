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
  s.colors = ExemplarColors::Palette;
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
  s.colors = ExemplarColors::Palette;
  s.basis = "apparent_normal_perp";
  try {
    exemplarFromRender(c, 64, 64, 1, s);
    FAIL("missing basis accepted");
  } catch (const InputError& e) {
    CHECK(e.context().key == "apparent_normal_perp.x");
  }
  for (float& m : c["mask"]) m = 0.0f;
  CHECK_THROWS_AS(exemplarFromRender(c, 64, 64, 1, RenderExemplarSettings{.colors = ExemplarColors::Palette}), InputError);
  // The render colours need the rendered frame.
  CHECK_THROWS_WITH_AS(exemplarFromRender(diskChannels(), 64, 64, 1, RenderExemplarSettings{}),
                       doctest::Contains("intensity"), InputError);
}

TEST_CASE("an exemplar in the render's own colours: the frame through sRGB, no undercoat at the edge") {
  // A green smoke disk over a dark blue world: the colour layer is the render, everywhere.
  RenderedFrame r;
  const glm::vec3 smoke(0.05f, 0.4f, 0.1f);
  r.background = {0.01f, 0.01f, 0.05f};
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const bool in = glm::length(glm::dvec2(x, y) - glm::dvec2(32.0)) < 20.0;
      r.r.push_back(in ? smoke.r : 0.0f);
      r.g.push_back(in ? smoke.g : 0.0f);
      r.b.push_back(in ? smoke.b : 0.0f);
      r.transmittance.push_back(in ? 0.2f : 1.0f);
    }
  CHECK(renderExposure({&r}) == 1.0);  // nothing clips, nothing is nearly black: the render as it is
  const ExemplarAnnotation e = exemplarFromRender(diskChannels(), 64, 64, 3, RenderExemplarSettings{}, &r);
  auto rgb = [&](int x, int y, int k) { return e.color.pixels[(std::size_t(y) * 64 + x) * 4 + std::size_t(k)]; };
  for (int k = 0; k < 3; ++k) {
    CHECK(rgb(32, 32, k) == doctest::Approx(linearToSrgb(smoke[k] + 0.2f * r.background[k])));
    CHECK(rgb(0, 0, k) == doctest::Approx(linearToSrgb(r.background[k])));  // the world, not an undercoat
  }
  CHECK(rgb(32, 32, 1) > rgb(32, 32, 0));  // green stays green
  // A frame that would clip is exposed down so its brightest pixels reach 0.8.
  RenderedFrame bright = r;
  for (float& v : bright.g) v *= 10.0f;
  const double x = renderExposure({&bright});
  CHECK(x < 1.0);
  CHECK(x * (0.7152 * (10.0 * smoke.g + 0.2 * r.background.g) + 0.2126 * (smoke.r + 0.2 * r.background.r) +
             0.0722 * (smoke.b + 0.2 * r.background.b)) == doctest::Approx(0.8).epsilon(0.01));
  // A nearly black one is lifted to a dim 0.2; a dark one (as two_colours renders) is left.
  RenderedFrame dark = r;
  for (auto* ch : {&dark.r, &dark.g, &dark.b}) for (float& v : *ch) v *= 0.01f;
  dark.background *= 0.01f;
  CHECK(renderExposure({&dark}) > 10.0);
  RenderedFrame dim = r;
  for (auto* ch : {&dim.r, &dim.g, &dim.b}) for (float& v : *ch) v *= 0.2f;
  CHECK(renderExposure({&dim}) == 1.0);
}
