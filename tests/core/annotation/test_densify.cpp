/// Stroke annotations (core/learn/annotation.h, densify.h): resampling truths (straight strokes
/// keep their length, arcs their arc length, the drawing direction is kept), dense maps follow
/// the strokes, the released code's JSON reads (both schemas), and the guards of spec §2.6.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include <glm/glm.hpp>

#include "learn/annotation.h"
#include "learn/densify.h"
#include "support/test_support.h"
#include "util/error.h"

using namespace plume;
using namespace plume::learn;

namespace {

void checkFinite(const DenseAnnotation& d) {
  for (const std::vector<float>* v : {&d.orientationX, &d.orientationY, &d.strokeWidth, &d.strokeLength})
    for (float x : *v) REQUIRE(std::isfinite(x));
}

float at(const std::vector<float>& v, const DenseAnnotation& d, double nx, double ny) {
  // Normalised coordinates → pixel.
  const int x = int(std::lround(nx * (std::max(d.width, d.height) - 1)));
  const int y = int(std::lround(ny * (std::max(d.width, d.height) - 1)));
  return v[std::size_t(y) * d.width + x];
}

}  // namespace

TEST_CASE("a straight stroke with uneven vertices resamples onto itself with its exact length") {
  StrokeAnnotation s;
  for (double t : {0.0, 0.05, 0.3, 0.35, 0.8, 1.0}) s.points.push_back({0.2 + 0.5 * t, 0.4 + 0.2 * t});
  s.width = 0.03;
  StrokeSamples r;
  REQUIRE(resampleStroke(s, r));
  CHECK(r.positions.size() == 12);
  const double expected = std::hypot(0.5, 0.2);
  CHECK(r.length == doctest::Approx(expected).epsilon(1e-9));
  const glm::dvec2 dir = glm::dvec2(0.5, 0.2) / expected;
  for (std::size_t j = 0; j < r.positions.size(); ++j) {
    const glm::dvec2 d = r.positions[j] - glm::dvec2(0.2, 0.4);
    CHECK(std::abs(d.x * dir.y - d.y * dir.x) < 1e-9);  // on the line
    CHECK(glm::length(r.tangents[j] - dir) < 1e-6);     // drawing direction
  }
}

TEST_CASE("an arc keeps its arc length; 3 and 4 vertices use the quadratic and the cubic") {
  for (int m : {3, 4, 9}) {
    CAPTURE(m);
    StrokeAnnotation s;
    const double R = 0.25;
    for (int i = 0; i < m; ++i) {
      const double a = 0.5 * std::numbers::pi * i / (m - 1);
      s.points.push_back({0.5 + R * std::cos(a), 0.5 - R * std::sin(a)});
    }
    StrokeSamples r;
    REQUIRE(resampleStroke(s, r));
    CHECK(r.length == doctest::Approx(0.5 * std::numbers::pi * R).epsilon(m == 3 ? 0.03 : 0.01));
    // Every sample lies near the circle.
    for (const glm::dvec2& p : r.positions) CHECK(std::abs(glm::length(p - glm::dvec2(0.5)) - R) < 0.01 * R * 9 / m);
  }
}

TEST_CASE("dense maps follow the drawing direction and carry width and length") {
  RunContext ctx;
  const int W = 64, H = 48;
  StrokeAnnotation right{{{0.1, 0.3}, {0.5, 0.3}, {0.9, 0.3}}, 0.04};
  StrokeAnnotation down{{{0.5, 0.45}, {0.5, 0.6}, {0.5, 0.7}}, 0.02};
  DenseAnnotation d = densifyAnnotations({right, down}, W, H, {}, ctx);
  checkFinite(d);
  CHECK(d.strokesUsed == 2);
  CHECK(d.warnings.empty());
  // On the horizontal stroke (drawn left → right): orientation (1, 0).
  CHECK(at(d.orientationX, d, 0.3, 0.3) == doctest::Approx(1.0).epsilon(0.02));
  CHECK(std::abs(at(d.orientationY, d, 0.3, 0.3)) < 0.1);
  // On the vertical stroke drawn downward in the image: y up component −1.
  CHECK(at(d.orientationY, d, 0.5, 0.65) == doctest::Approx(-1.0).epsilon(0.02));
  CHECK(at(d.strokeWidth, d, 0.3, 0.3) == doctest::Approx(0.04).epsilon(0.05));
  CHECK(at(d.strokeWidth, d, 0.5, 0.65) == doctest::Approx(0.02).epsilon(0.1));
  CHECK(at(d.strokeLength, d, 0.3, 0.3) == doctest::Approx(0.8).epsilon(0.02));
  // Clip bounds.
  for (float v : d.strokeWidth) CHECK(v >= float(3.0 / 64.0) - 1e-7f);

  // Reversing the drawing reverses the orientation.
  StrokeAnnotation left{{{0.9, 0.3}, {0.5, 0.3}, {0.1, 0.3}}, 0.04};
  DenseAnnotation r = densifyAnnotations({left, down}, W, H, {.halfResolution = false}, ctx);
  CHECK(at(r.orientationX, r, 0.3, 0.3) == doctest::Approx(-1.0).epsilon(0.02));
}

TEST_CASE("degenerate strokes are skipped with a warning; nothing usable is an input error") {
  RunContext ctx;
  StrokeAnnotation single{{{0.5, 0.5}}, 0.02};
  StrokeAnnotation same{{{0.4, 0.4}, {0.4, 0.4}, {0.4, 0.4}}, 0.02};
  StrokeAnnotation zeroWidth{{{0.1, 0.1}, {0.2, 0.2}}, 0.0};
  StrokeAnnotation good{{{0.2, 0.2}, {0.4, 0.2}, {0.4, 0.2}, {0.6, 0.25}}, 0.02};
  StrokeAnnotation touching{{{0.6, 0.25}, {0.8, 0.5}}, 0.03};  // shares good's last vertex
  DenseAnnotation d = densifyAnnotations({single, same, zeroWidth, good, touching}, 32, 32, {}, ctx);
  checkFinite(d);
  CHECK(d.strokesUsed == 2);
  CHECK(d.warnings.size() == 4);  // three skipped strokes, one merge
  CHECK_THROWS_AS(densifyAnnotations({single, same}, 32, 32, {}, ctx), InputError);
  CHECK_THROWS_AS(densifyAnnotations({}, 32, 32, {}, ctx), InputError);
  CHECK_THROWS_AS(densifyAnnotations({good}, 1, 32, {}, ctx), InputError);
  // Coordinates outside the image are fine: the interpolant extrapolates, values stay finite.
  StrokeAnnotation outside{{{-0.5, 1.2}, {1.5, 1.4}}, 0.05};
  checkFinite(densifyAnnotations({outside}, 16, 16, {}, ctx));
}

TEST_CASE("strokes that cannot be interpolated are an input error naming the exemplar's file and frame") {
  // Coordinates at the edge of a double make every basis value 1: the system is singular.
  StrokeAnnotation huge{{{1e300, 0.5}, {-1e300, 0.5}, {0.3, 0.6}}, 0.02};
  std::string message;
  try {
    densifyAnnotations({huge}, 32, 32, {}, {}, {.file = "shot/project.json", .frame = 12});
  } catch (const InputError& e) {
    message = e.what();
  }
  CHECK(message.find("shot/project.json") != std::string::npos);
  CHECK(message.find("frame 12") != std::string::npos);
  CHECK(message.find("cannot be interpolated") != std::string::npos);
}

TEST_CASE("the released code's annotation files read in both schemas; errors name the element") {
  test::TempDir dir;
  test::writeFile(dir.path() / "a.json",
                  R"([{"x": [0.58, 0.60, 0.65], "y": [0.21, 0.17, 0.17], "width": 0.022, "v": "0.0"},
                      {"x": [0.30, 0.31], "y": [0.62, 0.58], "width": 0.028}])");
  auto a = readReleaseAnnotations(dir.path() / "a.json");
  REQUIRE(a.size() == 2);
  CHECK(a[0].points.size() == 3);
  CHECK(a[0].points[1].y == 0.17);
  CHECK(a[1].width == 0.028);
  test::writeFile(dir.path() / "legacy.json", R"([{"ix": [0.1, 0.2], "iy": [0.3, 0.4], "w": 20.48}])");
  auto l = readReleaseAnnotations(dir.path() / "legacy.json");
  CHECK(l[0].width == doctest::Approx(0.02));
  writeReleaseAnnotations(dir.path() / "round.json", a);
  auto back = readReleaseAnnotations(dir.path() / "round.json");
  CHECK(back[0].points == a[0].points);
  CHECK(back[1].width == a[1].width);

  test::writeFile(dir.path() / "bad.json", R"([{"x": [0.1], "y": [0.2, 0.3], "width": 0.02}])");
  try {
    readReleaseAnnotations(dir.path() / "bad.json");
    FAIL("mismatched x/y accepted");
  } catch (const InputError& e) {
    CHECK(e.context().file.find("bad.json") != std::string::npos);
    CHECK(e.context().key.find("0") != std::string::npos);
  }
  test::writeFile(dir.path() / "typo.json", R"([{"x": [0.1, 0.2], "y": [0.2, 0.3], "widht": 0.02}])");
  CHECK_THROWS_AS(readReleaseAnnotations(dir.path() / "typo.json"), InputError);
}

TEST_CASE("resizeLinear has OpenCV INTER_LINEAR semantics") {
  std::vector<float> row(16);
  for (int i = 0; i < 16; ++i) row[std::size_t(i)] = float(i);
  // 16 → 4 averages source pixels 4i+1 and 4i+2 (spec learning.md §0, verified against OpenCV).
  CHECK(resizeLinear(row, 16, 1, 4, 1) == std::vector<float>{1.5f, 5.5f, 9.5f, 13.5f});
  // ×4 upsampling repeats the edge values at the borders.
  auto up = resizeLinear({0.0f, 4.0f}, 2, 1, 8, 1);
  CHECK(up[0] == 0.0f);
  CHECK(up[1] == 0.0f);
  CHECK(up[7] == 4.0f);
}
