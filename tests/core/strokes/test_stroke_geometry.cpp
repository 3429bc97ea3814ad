/// Centre lines, ribbons and the CPU rasteriser (spec strokes.md §5–7).
#include <doctest/doctest.h>

#include <map>
#include <set>

#include "strokes/tracer.h"
#include "strokes/void_pyramid.h"
#include "strokes_test_support.h"

using namespace plume;
using namespace plume::strokes;
using namespace plume::strokes::test;

namespace {
StrokeSettings straightSettings() {
  StrokeSettings s;
  s.widthFactor = 1.0;
  s.lengthFactor = 1.0;
  s.angularRandomOffsetDeg = 0.0;
  return s;
}
}  // namespace

TEST_CASE("a uniform field gives a straight stroke of the field's length and width") {
  const StrokeFields fields = uniformFields(64, 0.02f, 0.1f, 1.0f, 0.0f);
  const FieldSampler f(fields);
  const StrokeSettings s = straightSettings();
  Stroke stroke;
  REQUIRE(buildStroke(f, s, solidBrush(), {0.5f, 0.5f}, anchorRandoms(s, 7), 7, stroke));
  CHECK(stroke.anchorId == 7);
  CHECK(stroke.width == doctest::Approx(0.02f));
  const double h = s.strokeStepLength, a = s.strokeStepLengthAccuracy;
  // Each half stops at the first step reaching half the length: total ∈ [L, L + 2h(1 + a)).
  CHECK(stroke.length >= 0.1f - 1e-6f);
  CHECK(stroke.length < 0.1 + 2 * h * (1 + a));
  for (std::size_t i = 0; i < stroke.points.size(); ++i) {
    CHECK(std::abs(stroke.points[i].y - 0.5f) < 1e-6f);
    if (i > 0) {
      const double chord = stroke.points[i].x - stroke.points[i - 1].x;  // backward → forward end
      CHECK(chord == doctest::Approx(h).epsilon(a));
    }
  }
  CHECK(stroke.points.front().x == doctest::Approx(0.5 - 0.5 * stroke.length).epsilon(1e-4));
  CHECK(stroke.points.back().x == doctest::Approx(0.5 + 0.5 * stroke.length).epsilon(1e-4));
  CHECK(stroke.color == glm::vec4(0.5f, 0.5f, 0.5f, 1.0f));
}

TEST_CASE("corner colours: a linear colour field gives its colours at the ribbon's corners") {
  StrokeFields fields = uniformFields(64, 0.1f, 0.3f, 1.0f, 0.0f);
  for (int r = 0; r < 64; ++r)
    for (int c = 0; c < 64; ++c) {
      const std::size_t i = std::size_t(r) * 64 + c;
      fields.color[4 * i + 0] = (c + 0.5f) / 64.0f;       // red = x
      fields.color[4 * i + 1] = 1.0f - (r + 0.5f) / 64.0f;  // green = y (rows run down)
      fields.color[4 * i + 3] = 0.8f;
    }
  const FieldSampler f(fields);
  StrokeSettings s = straightSettings();
  Stroke plain, graded;
  REQUIRE(buildStroke(f, s, solidBrush(), {0.5f, 0.5f}, anchorRandoms(s, 7), 7, plain));
  CHECK_FALSE(plain.corners.has_value());
  CHECK(plain.color.r == doctest::Approx(0.5).epsilon(0.02));
  s.colorGradient = true;
  REQUIRE(buildStroke(f, s, solidBrush(), {0.5f, 0.5f}, anchorRandoms(s, 7), 7, graded));
  REQUIRE(graded.corners.has_value());
  CHECK(graded.points == plain.points);  // the colours change, not the geometry
  // The stroke runs along +x, so v = 0 (the −B side, B = T rotated by −90°) is the upper side.
  const float x0 = graded.points.front().x, x1 = graded.points.back().x, half = 0.5f * graded.width;
  const glm::vec2 expected[4] = {{x0, 0.5f + half}, {x1, 0.5f + half}, {x0, 0.5f - half}, {x1, 0.5f - half}};
  for (int i = 0; i < 4; ++i) {  // nearest sampling: within a field pixel
    CAPTURE(i);
    CHECK(std::abs((*graded.corners)[std::size_t(i)].r - expected[i].x) < 1.0f / 64.0f);
    CHECK(std::abs((*graded.corners)[std::size_t(i)].g - expected[i].y) < 1.0f / 64.0f);
    CHECK((*graded.corners)[std::size_t(i)].b == doctest::Approx(0.5f));
  }
  CHECK(graded.color.a == 0.8f);  // one alpha per stroke
  CHECK(graded.color.r == doctest::Approx(colorAt(graded, 0.5f, 0.5f).r));  // colour: the centre's
  CHECK(colorAt(graded, 1.0f, 0.0f).r == (*graded.corners)[1].r);

  // Samples outside the mask are left out of the fit: in a one-column mask every sample inside
  // has the same red, so red is flat along the stroke.
  fields.mask.assign(64 * 64, 0.0f);
  for (int r = 0; r < 64; ++r) fields.mask[std::size_t(r) * 64 + 32] = 1.0f;
  const FieldSampler narrow(fields);
  Stroke clipped;
  REQUIRE(buildStroke(narrow, s, solidBrush(), {32.5f / 64.0f, 0.5f}, anchorRandoms(s, 7), 7, clipped));
  REQUIRE(clipped.corners.has_value());
  for (const glm::vec3& c : *clipped.corners) CHECK(c.r == doctest::Approx(32.5f / 64.0f).epsilon(1e-4));
}

TEST_CASE("the angular offset rotates the stroke clockwise; unnormalised fields keep the step length") {
  StrokeSettings s = straightSettings();
  s.angularRandomOffsetDeg = 10.0;
  const StrokeFields fields = uniformFields(64, 0.02f, 0.1f, 0.3f, 0.0f);  // |o| = 0.3
  const FieldSampler f(fields);
  AnchorRandoms r{};
  r[0] = 1.0f - 1e-7f;  // ≈ +10°
  Stroke stroke;
  REQUIRE(buildStroke(f, s, solidBrush(), {0.5f, 0.5f}, r, 0, stroke));
  const glm::vec2 d = stroke.points.back() - stroke.points.front();
  CHECK(std::atan2(d.y, d.x) * 180.0 / 3.14159265358979 == doctest::Approx(-10.0).epsilon(1e-3));
  CHECK(stroke.length == doctest::Approx(0.1).epsilon(0.1));
}

TEST_CASE("region labels and the mask end a stroke at their border") {
  StrokeFields fields = uniformFields(64, 0.02f, 0.4f, 1.0f, 0.0f);
  fields.labels.assign(64 * 64, 0);
  for (int r = 0; r < 64; ++r)
    for (int c = 32; c < 64; ++c) fields.labels[r * 64 + c] = 3;
  const FieldSampler f(fields);
  const StrokeSettings s = straightSettings();
  const double h = s.strokeStepLength * (1 + s.strokeStepLengthAccuracy);
  Stroke stroke;
  REQUIRE(buildStroke(f, s, solidBrush(), {0.45f, 0.5f}, anchorRandoms(s, 0), 0, stroke));
  CHECK(stroke.points.back().x > 0.5f);  // the crossing point is kept ...
  CHECK(stroke.points.back().x < 0.5 + h);  // ... and nothing beyond it
  CHECK(stroke.points.front().x == doctest::Approx(0.25).epsilon(0.03));  // the other half is free

  fields.labels.clear();
  fields.mask.assign(64 * 64, 1.0f);
  for (int r = 0; r < 64; ++r)
    for (int c = 0; c < 24; ++c) fields.mask[r * 64 + c] = 0.0f;  // x < 0.375 masked out
  REQUIRE(buildStroke(FieldSampler(fields), s, solidBrush(), {0.45f, 0.5f}, anchorRandoms(s, 0), 0, stroke));
  CHECK(stroke.points.front().x <= 0.375f);  // the first point whose pixel is masked out
  CHECK(stroke.points.front().x > 0.375 - h);
  // An anchor outside the mask gives no stroke.
  CHECK_FALSE(buildStroke(FieldSampler(fields), s, solidBrush(), {0.2f, 0.5f}, anchorRandoms(s, 0), 0, stroke));
}

TEST_CASE("degenerate fields: zero orientation or zero width give no stroke, zero length a one-step stroke") {
  const StrokeSettings s = straightSettings();
  Stroke stroke;
  CHECK_FALSE(buildStroke(FieldSampler(uniformFields(16, 0.02f, 0.1f, 0.0f, 0.0f)), s, solidBrush(), {0.5f, 0.5f},
                          anchorRandoms(s, 0), 0, stroke));
  CHECK_FALSE(buildStroke(FieldSampler(uniformFields(16, 0.0f, 0.1f, 1.0f, 0.0f)), s, solidBrush(), {0.5f, 0.5f},
                          anchorRandoms(s, 0), 0, stroke));
  REQUIRE(buildStroke(FieldSampler(uniformFields(16, 0.02f, 0.0f, 1.0f, 0.0f)), s, solidBrush(), {0.5f, 0.5f},
                      anchorRandoms(s, 0), 0, stroke));
  CHECK(stroke.points.size() == 3);
}

TEST_CASE("ribbon: two triangles per segment, side vector to the right, arc parameter along") {
  Stroke st;
  st.points = {{0.1f, 0.5f}, {0.2f, 0.5f}, {0.2f, 0.5f}, {0.3f, 0.5f}};  // a repeated point is skipped
  st.width = 0.04f;
  const Ribbon r = makeRibbon(st);
  REQUIRE(r.positions.size() == 12);
  CHECK(r.uv[0] == glm::vec2(0.0f, 0.0f));
  CHECK(r.positions[0].y == doctest::Approx(0.52f));  // v = 0 on −B, B = (T.y, −T.x) = (0, −1)
  CHECK(r.uv[1].x == doctest::Approx(0.5f));
  CHECK(r.boundsMin.x == doctest::Approx(0.1f));
  CHECK(r.boundsMax.y == doctest::Approx(0.52f));
}

TEST_CASE("rasteriser: pixel centres inside the ribbon, each once, brush sampled in the tile") {
  Stroke st;
  st.points = {{0.25f, 0.5f}, {0.5f, 0.55f}, {0.75f, 0.5f}};
  st.width = 0.1f;
  st.color = glm::vec4(1.0f);
  std::map<std::pair<int, int>, int> hits;
  rasterizeStroke(st, solidBrush(), 64, 32, [&](int px, int py, float a, float u, float v) {
    CHECK(a == 1.0f);
    CHECK(u >= 0.0f);
    CHECK(u <= 1.0f);
    CHECK(v >= 0.0f);
    CHECK(v <= 1.0f);
    CHECK(px >= 0);
    CHECK(px < 64);
    CHECK(py >= 0);
    CHECK(py < 32);
    ++hits[{px, py}];
  });
  for (const auto& [p, n] : hits) CHECK(n == 1);
  // A rectangle [0.25, 0.75] × [0.1875, 0.3125] on a 64×32 canvas (M = 64) is X ∈ [16, 48],
  // Y ∈ [12, 20] in pixels: 32 columns × 8 rows of pixel centres, none on an edge.
  Stroke rect;
  rect.points = {{0.25f, 0.25f}, {0.75f, 0.25f}};
  rect.width = 0.125f;
  int count = 0;
  rasterizeStroke(rect, solidBrush(), 64, 32, [&](int, int py, float, float, float) {
    ++count;
    CHECK(py >= 32 - 20);
    CHECK(py < 32 - 12);
  });
  CHECK(count == 32 * 8);
  // Off the canvas: nothing.
  rect.points = {{2.0f, 2.0f}, {2.5f, 2.0f}};
  count = 0;
  rasterizeStroke(rect, solidBrush(), 64, 32, [&](int, int, float, float, float) { ++count; });
  CHECK(count == 0);
}

TEST_CASE("rasteriser: a self-overlapping hairpin emits each pixel once") {
  Stroke st;
  st.points = {{0.2f, 0.5f}, {0.6f, 0.5f}, {0.2f, 0.51f}};
  st.width = 0.1f;
  std::set<std::pair<int, int>> seen;
  int emitted = 0;
  rasterizeStroke(st, solidBrush(), 64, 64, [&](int px, int py, float, float, float) {
    ++emitted;
    seen.insert({px, py});
  });
  CHECK(emitted > 0);
  CHECK(emitted == int(seen.size()));
}

TEST_CASE("brush atlas: tiles by variant and length level, zero outside, errors for bad sizes") {
  Image img(7 * 2, 2 * 2, 4, 0.0f);  // 2 variants, 3 levels: 7 tile widths of 2 texels
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 14; ++x) img.at(x, y, 3) = float(y / 2) * 0.5f + (x >= 6 ? 0.25f : 0.0f);
  const BrushAtlas b = BrushAtlas::fromImage(img, 2, 3);
  CHECK(b.tileWidth() == 2);
  CHECK(b.tileHeight() == 2);
  CHECK(b.sample(0, 0, 0.5f, 0.5f) == doctest::Approx(0.0f));
  CHECK(b.sample(1, 0, 0.5f, 0.5f) == doctest::Approx(0.5f));
  CHECK(b.sample(1, 2, 0.5f, 0.5f) == doctest::Approx(0.75f));
  CHECK(b.sample(1, 2, 1.01f, 0.5f) == 0.0f);
  CHECK_THROWS_AS(BrushAtlas::fromImage(Image(10, 4, 4), 2, 3), InputError);
  CHECK_THROWS_AS(BrushAtlas::fromImage(Image(), 1, 1), InputError);
}

TEST_CASE("void pyramid: uniform sampling over void pixels, occupy updates the count") {
  const int w = 5, h = 3;
  std::vector<std::uint8_t> v(w * h, 0);
  v[1] = v[7] = v[14] = 1;
  VoidPyramid p(v, w, h);
  CHECK(p.count() == 3);
  std::set<std::pair<int, int>> got;
  for (int k = 0; k < 3; ++k) {
    int x, y;
    REQUIRE(p.sample((k + 0.5) / 3.0, x, y));
    CHECK(v[y * w + x] == 1);
    got.insert({x, y});
  }
  CHECK(got.size() == 3);
  p.occupy(2, 1);  // pixel 7
  p.occupy(2, 1);
  CHECK(p.count() == 2);
  CHECK_FALSE(p.isVoid(2, 1));
  p.occupy(1, 0);
  p.occupy(4, 2);
  int x, y;
  CHECK_FALSE(p.sample(0.3, x, y));
}
