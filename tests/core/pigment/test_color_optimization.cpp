#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "paint/color_optimization.h"
#include "paint/transparent.h"
#include "support/synthetic_strokes.h"

using namespace plume;

namespace {

using test::randomStrokes;
using test::smoothField;
using test::softBrush;

/// `count` strokes of 6 × 16 pixels on a `canvas`² canvas along a smooth direction field.
std::vector<strokes::Stroke> alignedStrokes(int count, int canvas, const Image& field) {
  return test::alignedStrokes(count, 8.0f / float(canvas), 6.0f / float(canvas), field);
}

/// 650 aligned strokes on a 128² canvas over a crop of the smooth field.
struct CropCase {
  strokes::BrushAtlas brush = softBrush();
  Image field = smoothField(64, 64, 0.125f, 0.4f, 0.3f);
  std::vector<strokes::Stroke> original = alignedStrokes(650, 128, field);
  paint::ColorOptimizationSettings settings;
  RunContext ctx;
};

}  // namespace

TEST_CASE("transparent composite: one opaque-ish stroke over white mixes as the pigment model says") {
  const auto brush = softBrush();
  strokes::Stroke s;
  s.points = {{0.2f, 0.5f}, {0.8f, 0.5f}};
  s.width = 0.3f;
  s.length = 0.6f;
  s.color = glm::vec4(0.0f, 0.0f, 1.0f, 1.0f);
  RunContext ctx;
  const Image out = paint::compositeTransparent({s}, brush, 32, 32, glm::vec3(1.0f), 0.5, ctx);
  REQUIRE(out.channels == 4);
  // Far corner: background only.
  CHECK(out.at(0, 0, 0) == doctest::Approx(1.0f).epsilon(1e-4));
  CHECK(out.at(0, 0, 3) == doctest::Approx(0.0f));
  // Centre: brush alpha 1 there (u = v = 0.5 → 1.5·1 clamped), so a = 0.5: the 50 % mix.
  const auto& model = paint::PigmentModel::standard();
  const glm::vec3 expected = model.mix(glm::vec3(1.0f), glm::vec3(0, 0, 1), 0.5f);
  CHECK(out.at(16, 16, 3) == doctest::Approx(0.5f).epsilon(1e-3));
  for (int c = 0; c < 3; ++c) CHECK(out.at(16, 16, c) == doctest::Approx(expected[c]).epsilon(1e-3));
}

TEST_CASE("colour optimisation at least halves the mean ΔE and never raises the objective") {
  // A 128² crop of the production frame of bench_pigment: 6 px × 16 px strokes (the 1024² frame's
  // 0.006 × 0.016 canvas units) along a smooth direction field, ≈ 3 layers per pixel, opacity 0.35,
  // white ground, the colour field varying on the frame's scale (one eighth of it in the crop).
  const auto brush = softBrush();
  const int canvas = 128;
  const Image field = smoothField(64, 64, 0.125f, 0.4f, 0.3f);
  const auto original = alignedStrokes(650, canvas, field);
  auto strokes = original;
  paint::ColorOptimizationSettings settings;
  RunContext ctx;
  const auto report =
      paint::optimizeStrokeColors(strokes, brush, canvas, canvas, field, glm::vec3(1.0f), settings, ctx);
  MESSAGE("mean ΔE before " << report.meanDeltaEBefore << " after " << report.meanDeltaEAfter << " ("
                            << 100.0 * report.meanDeltaEAfter / report.meanDeltaEBefore << " %) in "
                            << report.iterations << " iterations, " << report.seconds << " s, " << report.pixels
                            << " px");
  CHECK(report.pixels > std::size_t(canvas * canvas * 9 / 10));
  CHECK(report.meanDeltaEBefore > 5.0);  // the pale, muddy composite the optimisation is for
  CHECK(report.meanDeltaEAfter < 0.45 * report.meanDeltaEBefore);
  CHECK(report.objectiveAfter < report.objectiveBefore);
  for (const auto& s : strokes) {
    CHECK(s.color.a == 1.0f);
    for (int c = 0; c < 3; ++c) CHECK((s.color[c] >= 0.0f && s.color[c] <= 1.0f));
  }
  // The objective after k iterations never rises with k.
  double previous = report.objectiveBefore;
  for (int k = 1; k <= 4; ++k) {
    auto copy = original;
    settings.iterations = k;
    const auto r = paint::optimizeStrokeColors(copy, brush, canvas, canvas, field, glm::vec3(1.0f), settings, ctx);
    CHECK(r.objectiveAfter <= previous);
    previous = r.objectiveAfter;
  }
  // Re-running on the optimised colours cannot make them worse.
  settings = {};
  const auto again = paint::optimizeStrokeColors(strokes, brush, canvas, canvas, field, glm::vec3(1.0f), settings, ctx);
  CHECK(again.meanDeltaEBefore == doctest::Approx(report.meanDeltaEAfter).epsilon(1e-3));
  CHECK(again.meanDeltaEAfter <= again.meanDeltaEBefore + 1e-9);
  CHECK(again.objectiveAfter <= again.objectiveBefore);
}

TEST_CASE("colour optimisation with an underlay models the painter's ground") {
  // The transferred colour itself washed under the strokes: the composite starts much closer to
  // the target than over white, and the optimisation still lowers it; a zero-opacity underlay is
  // the plain white ground.
  CropCase c;
  auto plain = c.original, washed = c.original, none = c.original;
  const auto r0 = paint::optimizeStrokeColors(plain, c.brush, 128, 128, c.field, glm::vec3(1.0f), c.settings, c.ctx);
  const auto r1 =
      paint::optimizeStrokeColors(washed, c.brush, 128, 128, c.field, glm::vec3(1.0f), c.settings, c.ctx, {.underlay = &c.field, .underlayOpacity = 1.0});
  const auto r2 =
      paint::optimizeStrokeColors(none, c.brush, 128, 128, c.field, glm::vec3(1.0f), c.settings, c.ctx, {.underlay = &c.field, .underlayOpacity = 0.0});
  MESSAGE("over white " << r0.meanDeltaEBefore << " → " << r0.meanDeltaEAfter << "; over the wash "
                        << r1.meanDeltaEBefore << " → " << r1.meanDeltaEAfter);
  CHECK(r1.meanDeltaEBefore < 0.5 * r0.meanDeltaEBefore);
  CHECK(r1.meanDeltaEAfter < r1.meanDeltaEBefore);
  CHECK(r2.meanDeltaEBefore == doctest::Approx(r0.meanDeltaEBefore).epsilon(1e-4));
  Image bad = c.field;
  bad.pixels[5] = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_AS(paint::optimizeStrokeColors(plain, c.brush, 128, 128, c.field, glm::vec3(1.0f), c.settings, c.ctx, {.underlay = &bad, .underlayOpacity = 1.0}),
                  InputError);
}

TEST_CASE("corner colours: each corner is an unknown, and they fit a field that varies over the strokes") {
  // A field with a faster variation than smoothField (≈ 0.5–0.7 rad of phase along a 16 px stroke):
  // one colour per stroke cannot follow it, colours at its corners can.
  const auto brush = softBrush();
  Image field(64, 64, 4, 1.0f);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const float u = (x + 0.5f) / 64.0f, v = (y + 0.5f) / 64.0f;
      field.at(x, y, 0) = 0.5f + 0.4f * std::sin(6.0f * u);
      field.at(x, y, 1) = 0.5f + 0.35f * std::cos(5.0f * v + 2.0f * u);
      field.at(x, y, 2) = 0.45f + 0.3f * std::sin(4.0f * (u + v));
    }
  const auto oneColour = alignedStrokes(1300, 128, field);
  auto graded = oneColour;
  auto fieldAt = [&](glm::vec2 p) { return test::fieldColorAt(field, p); };
  for (std::size_t k = 0; k < graded.size(); ++k) {  // three in four strokes: a mixed list
    if (k % 4 == 3) continue;
    const glm::vec2 a = graded[k].points.front(), b = graded[k].points.back(), t = glm::normalize(b - a);
    const glm::vec2 side = 0.5f * graded[k].width * glm::vec2(t.y, -t.x);
    graded[k].corners = strokes::CornerColors{glm::vec3(fieldAt(a - side)), glm::vec3(fieldAt(b - side)),
                                              glm::vec3(fieldAt(a + side)), glm::vec3(fieldAt(b + side))};
    graded[k].color = strokes::colorAt(graded[k], 0.5f, 0.5f);
  }
  paint::ColorOptimizationSettings settings;
  settings.iterations = 10;
  RunContext ctx;
  auto a = oneColour, b = graded;
  const auto ra = paint::optimizeStrokeColors(a, brush, 128, 128, field, glm::vec3(1.0f), settings, ctx);
  const auto rb = paint::optimizeStrokeColors(b, brush, 128, 128, field, glm::vec3(1.0f), settings, ctx);
  MESSAGE("one colour " << ra.meanDeltaEBefore << " → " << ra.meanDeltaEAfter << "; with corner colours "
                        << rb.meanDeltaEBefore << " → " << rb.meanDeltaEAfter);
  CHECK(ra.colorNodes == 1300);
  CHECK(rb.colorNodes == 1300 + 3 * 975);
  CHECK(rb.meanDeltaEBefore < ra.meanDeltaEBefore);
  CHECK(rb.meanDeltaEAfter < 0.9 * ra.meanDeltaEAfter);
  CHECK(rb.meanDeltaEAfter < 0.5 * rb.meanDeltaEBefore);
  for (std::size_t k = 0; k < b.size(); ++k) {
    CHECK(b[k].corners.has_value() == (k % 4 != 3));
    if (b[k].corners) CHECK((*b[k].corners)[3] != (*graded[k].corners)[3]);  // the last corner moved too
  }
  // The optimised colours, composited as the painter does, give the reported mean.
  const Image out = paint::compositeTransparent(b, brush, 128, 128, glm::vec3(1.0f), settings.opacity, ctx);
  double sum = 0.0;
  std::size_t n = 0;
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x) {
      if (!(out.at(x, y, 3) > 0.0f)) continue;
      const float sx = std::clamp((x + 0.5f) * 64 / 128 - 0.5f, 0.0f, 63.0f), sy = std::clamp((y + 0.5f) * 64 / 128 - 0.5f, 0.0f, 63.0f);
      const int x0 = int(sx), y0 = int(sy), x1 = std::min(x0 + 1, 63), y1 = std::min(y0 + 1, 63);
      const float fx = sx - x0, fy = sy - y0;
      glm::vec3 t;
      for (int c = 0; c < 3; ++c)
        t[c] = srgbToLinear((1 - fy) * ((1 - fx) * field.at(x0, y0, c) + fx * field.at(x1, y0, c)) +
                            fy * ((1 - fx) * field.at(x0, y1, c) + fx * field.at(x1, y1, c)));
      sum += glm::length(paint::linearRgbToLab({out.at(x, y, 0), out.at(x, y, 1), out.at(x, y, 2)}) - paint::linearRgbToLab(t));
      ++n;
    }
  CHECK(n == rb.pixels);
  CHECK(sum / double(n) == doctest::Approx(rb.meanDeltaEAfter).epsilon(1e-3));
}

TEST_CASE("the medium mask leaves the pixels outside it out of the objective and the means") {
  CropCase c;
  Image mask(32, 32, 1, 0.0f);  // the left half of the canvas
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 16; ++x) mask.at(x, y, 0) = 1.0f;
  auto all = c.original, masked = c.original;
  const auto r0 = paint::optimizeStrokeColors(all, c.brush, 128, 128, c.field, glm::vec3(1.0f), c.settings, c.ctx);
  const auto r1 = paint::optimizeStrokeColors(masked, c.brush, 128, 128, c.field, glm::vec3(1.0f), c.settings, c.ctx,
                                              {.mask = &mask});
  CHECK(r0.pixelsOutsideMask == 0);
  CHECK(r1.pixelsOutsideMask > r0.pixels / 3);
  CHECK(r1.pixels + r1.pixelsOutsideMask == r0.pixels);
  CHECK(r1.meanDeltaEAfter < r1.meanDeltaEBefore);
  // Strokes wholly in the right half have no pixel in the objective: only their (zero-mass)
  // regularisation, so they keep their colours.
  int untouched = 0;
  for (std::size_t k = 0; k < masked.size(); ++k)
    if (std::min(masked[k].points.front().x, masked[k].points.back().x) > 0.56f) {
      CHECK(masked[k].color == c.original[k].color);
      ++untouched;
    }
  CHECK(untouched > 100);
  Image empty;
  CHECK_THROWS_AS(paint::optimizeStrokeColors(masked, c.brush, 128, 128, c.field, glm::vec3(1.0f), c.settings, c.ctx,
                                              {.mask = &empty}),
                  InputError);
  mask.pixels[3] = std::numeric_limits<float>::infinity();
  CHECK_THROWS_AS(paint::optimizeStrokeColors(masked, c.brush, 128, 128, c.field, glm::vec3(1.0f), c.settings, c.ctx,
                                              {.mask = &mask}),
                  InputError);
}

TEST_CASE("colour optimisation does not depend on the thread count") {
  const auto brush = softBrush();
  const Image field = smoothField(32, 32, 0.25f);
  auto one = alignedStrokes(650, 128, field);
  auto two = one;
  paint::ColorOptimizationSettings settings;
  settings.iterations = 4;
  RunContext ctx1, ctx2;
  ctx1.threads = 1;
  ctx2.threads = 2;
  const auto r1 = paint::optimizeStrokeColors(one, brush, 128, 128, field, glm::vec3(0.9f), settings, ctx1);
  const auto r2 = paint::optimizeStrokeColors(two, brush, 128, 128, field, glm::vec3(0.9f), settings, ctx2);
  CHECK(r1.meanDeltaEAfter < r1.meanDeltaEBefore);
  CHECK(r1.objectiveAfter == r2.objectiveAfter);
  CHECK(r1.meanDeltaEAfter == r2.meanDeltaEAfter);
  CHECK(r1.iterations == r2.iterations);
  for (std::size_t k = 0; k < one.size(); ++k) CHECK(one[k].color == two[k].color);
}

TEST_CASE("colour optimisation inputs") {
  const auto brush = softBrush();
  const Image field = smoothField(8, 8);
  paint::ColorOptimizationSettings settings;
  RunContext ctx;
  SUBCASE("empty stroke list: zero report") {
    std::vector<strokes::Stroke> none;
    const auto r = paint::optimizeStrokeColors(none, brush, 16, 16, field, glm::vec3(1.0f), settings, ctx);
    CHECK(r.pixels == 0);
    CHECK(r.iterations == 0);
  }
  SUBCASE("zero-size target") {
    auto strokes = randomStrokes(3, 16, 6.0f, field);
    CHECK_THROWS_AS(paint::optimizeStrokeColors(strokes, brush, 16, 16, Image(), glm::vec3(1.0f), settings, ctx),
                    InputError);
  }
  SUBCASE("NaN stroke colour") {
    auto strokes = randomStrokes(3, 16, 6.0f, field);
    strokes[1].color.g = std::numeric_limits<float>::quiet_NaN();
    CHECK_THROWS_AS(paint::optimizeStrokeColors(strokes, brush, 16, 16, field, glm::vec3(1.0f), settings, ctx),
                    InputError);
  }
  // The key an InputError of a call with `bad` settings names.
  auto refusedKey = [&](const paint::ColorOptimizationSettings& bad) -> std::string {
    auto strokes = randomStrokes(3, 16, 6.0f, field);
    try {
      paint::optimizeStrokeColors(strokes, brush, 16, 16, field, glm::vec3(1.0f), bad, ctx);
    } catch (const InputError& e) {
      return e.context().key;
    }
    return "(no error)";
  };
  SUBCASE("bad settings name their key") {
    settings.opacity = 1.5;
    CHECK(refusedKey(settings) == "opacity");
  }
  SUBCASE("no conjugate-gradient iterations is refused by key") {
    settings.solverIterations = 0;
    CHECK(refusedKey(settings) == "solver_iterations");
  }
  SUBCASE("settings table sets every key") {
    auto s = paint::ColorOptimizationSettings{};
    CHECK(setFromText(s, paint::colorOptimizationSettingsTable(), "iterations", "3"));
    CHECK(setFromText(s, paint::colorOptimizationSettingsTable(), "regularization", "0.5"));
    CHECK(setFromText(s, paint::colorOptimizationSettingsTable(), "solver_iterations", "7"));
    CHECK(s.solverIterations == 7);
    CHECK(s.iterations == 3);
    CHECK(s.regularization == 0.5);
    CHECK_FALSE(setFromText(s, paint::colorOptimizationSettingsTable(), "nope", "1"));
  }
}
