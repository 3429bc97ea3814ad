/// The frame loop: advection, determinism, resume, void filling, hidden-stroke removal (spec §4–11).
#include <doctest/doctest.h>

#include "strokes/stroke_io.h"
#include "strokes_test_support.h"
#include "support/test_support.h"

using namespace plume;
using namespace plume::strokes;
using namespace plume::strokes::test;

namespace {

RunContext threads(int n) {
  RunContext ctx;
  ctx.threads = n;
  return ctx;
}

bool sameStrokes(const std::vector<Stroke>& a, const std::vector<Stroke>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].anchorId != b[i].anchorId || a[i].points != b[i].points || a[i].width != b[i].width ||
        a[i].color != b[i].color || a[i].texId != b[i].texId || a[i].mipLevel != b[i].mipLevel)
      return false;
  return true;
}

/// Frames first..last (step) of the swirl scene on a 256² canvas; the state is advected after each frame.
std::vector<FrameStrokes> run(StrokeState& state, int first, int last, int step, const RunContext& ctx,
                              const StrokeSettings& settings = {}) {
  const StrokeFields fields = swirlFields(128, 0.5);
  const StrokeBrushes brushes = testBrushes();
  std::vector<FrameStrokes> out;
  for (int f = first; f <= last; f += step) {
    out.push_back(generateStrokes(state, f, fields, brushes, {256, 256}, settings, ctx));
    advectAnchors(state, fields, f + step, settings, ctx);
  }
  return out;
}

}  // namespace

TEST_CASE("anchors move by v·Δframe/fps under a uniform velocity, frame skips included") {
  StrokeFields fields = uniformFields(32, 0.02f, 0.1f, 1.0f, 0.0f);
  fields.velocityU.assign(32 * 32, 0.12f);
  fields.velocityV.assign(32 * 32, -0.06f);
  StrokeSettings s;
  s.fps = 24.0;
  StrokeState state;
  state.frame = 3;
  state.anchors = {{0, 3, {0.4f, 0.6f}, {}}, {1, 3, {1.5f, -0.2f}, {}}};  // off-canvas too: clamped velocity
  advectAnchors(state, fields, 4, s, threads(1));
  CHECK(state.frame == 4);
  CHECK(state.anchors[0].position.x == doctest::Approx(0.4 + 0.12 / 24).epsilon(1e-6));
  CHECK(state.anchors[0].position.y == doctest::Approx(0.6 - 0.06 / 24).epsilon(1e-6));
  advectAnchors(state, fields, 10, s, threads(2));  // skip 6 frames: six frame intervals of time
  CHECK(state.anchors[0].position.x == doctest::Approx(0.4 + 7 * 0.12 / 24).epsilon(1e-6));
  CHECK(state.anchors[1].position.y == doctest::Approx(-0.2 - 7 * 0.06 / 24).epsilon(1e-6));
  fields.velocityU.clear();
  fields.velocityV.clear();
  advectAnchors(state, fields, 11, s, threads(1));  // static fields
  CHECK(state.anchors[0].position.x == doctest::Approx(0.4 + 7 * 0.12 / 24).epsilon(1e-6));
}

TEST_CASE("identical strokes for 1 and 2 threads and for a resumed render") {
  StrokeState one, two;
  const auto a = run(one, 0, 3, 1, threads(1));
  const auto b = run(two, 0, 3, 1, threads(2));
  REQUIRE(a.size() == 4);
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].stats.strokes > 200);
    CHECK(sameStrokes(a[i].strokes, b[i].strokes));
  }
  CHECK(a[1].stats.existingKept > 0);

  // Resume: frames 0–1, save the state advected to frame 2, reload, continue with frames 2–3.
  plume::test::TempDir dir("plume-strokes");
  StrokeState first;
  run(first, 0, 1, 1, threads(2));
  saveStrokeState(dir / "state_0002.bin", first);
  StrokeState resumed = loadStrokeState(dir / "state_0002.bin");
  CHECK(resumed.frame == 2);
  const auto c = run(resumed, 2, 3, 1, threads(1));
  CHECK(sameStrokes(c[0].strokes, a[2].strokes));
  CHECK(sameStrokes(c[1].strokes, a[3].strokes));
}

TEST_CASE("void filling covers the disc; later frames insert few strokes; strokes stay in the mask") {
  StrokeState state;
  const auto frames = run(state, 0, 2, 1, threads(2));
  for (const auto& f : frames) {
    MESSAGE("frame ", f.frame, ": ", f.stats.strokes, " strokes, inserted ", f.stats.inserted, ", hidden ",
            f.stats.deletedHidden, ", degenerate ", f.stats.deletedDegenerate, ", void ratio ", f.stats.voidRatio);
    CHECK(f.stats.voidRatio < 0.002);  // measured 0 on frames 0–2 (the fill exhausts the void)
    for (const Stroke& s : f.strokes) CHECK(glm::length(glm::dvec2(s.points[s.points.size() / 2]) - glm::dvec2(0.5)) < 0.41);
  }
  CHECK(frames[1].stats.inserted < frames[0].stats.inserted / 5);
  CHECK(frames[0].stats.deletedHidden < frames[0].stats.inserted / 10);
  // The state lists the frame's strokes' anchors, in draw order with increasing ids for add_sort_index.
  REQUIRE(state.anchors.size() == frames[2].strokes.size());
  for (std::size_t i = 0; i < state.anchors.size(); ++i) CHECK(state.anchors[i].id == frames[2].strokes[i].anchorId);
}

TEST_CASE("draw orders: luminance sorts ascending, index sorts by anchor id") {
  StrokeSettings s;
  s.sortType = int(SortType::AllSortLuminance);
  StrokeState state;
  const auto frames = run(state, 0, 1, 1, threads(2), s);
  for (const auto& f : frames)
    for (std::size_t i = 1; i < f.strokes.size(); ++i)
      CHECK(strokeLuminance(f.strokes[i - 1].color) <= strokeLuminance(f.strokes[i].color));
  s.sortType = int(SortType::AllSortIndex);
  StrokeState state2;
  const auto byIndex = run(state2, 0, 1, 1, threads(2), s);
  for (std::size_t i = 1; i < byIndex[1].strokes.size(); ++i)
    CHECK(byIndex[1].strokes[i - 1].anchorId < byIndex[1].strokes[i].anchorId);
}

TEST_CASE("hidden strokes: deleted when covered by shrunk strokes above, kept when peeking out") {
  const StrokeBrushes brushes = testBrushes();
  const StrokeSettings settings;
  Stroke below;
  below.points = {{0.4f, 0.5f}, {0.6f, 0.5f}};
  below.width = 0.03f;
  below.color = glm::vec4(1.0f);
  Stroke cover = below;  // much larger: its shrunk footprint holds the whole full footprint below
  cover.points = {{0.3f, 0.5f}, {0.7f, 0.5f}};
  cover.width = 0.15f;
  Stroke offset = cover;  // the same cover shifted up: the lower stroke's lower edge peeks out
  offset.points = {{0.3f, 0.55f}, {0.7f, 0.55f}};
  Stroke offCanvas = below;
  offCanvas.points = {{1.5f, 0.5f}, {1.7f, 0.5f}};
  const auto v1 = findVisibleStrokes({&below, &cover}, brushes, {128, 128}, settings);
  CHECK(v1[0] == 0);
  CHECK(v1[1] == 1);
  const auto v2 = findVisibleStrokes({&below, &offset}, brushes, {128, 128}, settings);
  CHECK(v2[0] == 1);
  // Same footprint on top: the shrunk occluder leaves the full footprint's rim visible.
  const auto v3 = findVisibleStrokes({&below, &below}, brushes, {128, 128}, settings);
  CHECK(v3[0] == 1);
  const auto v4 = findVisibleStrokes({&offCanvas}, brushes, {128, 128}, settings);
  CHECK(v4[0] == 0);
}

TEST_CASE("bad and empty inputs") {
  const StrokeBrushes brushes = testBrushes();
  StrokeState state;
  StrokeFields fields = uniformFields(32, 0.02f, 0.1f, 1.0f, 0.0f);
  SUBCASE("empty mask: no strokes, no crash") {
    fields.mask.assign(32 * 32, 0.0f);
    const auto f = generateStrokes(state, 0, fields, brushes, {64, 64}, {}, threads(2));
    CHECK(f.strokes.empty());
    CHECK(f.stats.voidRatio == 0.0);
  }
  SUBCASE("zero orientation: no strokes, the failure counter ends the fill") {
    fields.orientationX.assign(32 * 32, 0.0f);
    const auto f = generateStrokes(state, 0, fields, brushes, {64, 64}, {}, threads(2));
    CHECK(f.strokes.empty());
    CHECK(f.stats.attempts == StrokeSettings{}.consecutiveFailureMax);
    CHECK(f.stats.voidRatio == 1.0);
  }
  SUBCASE("mismatched field size") {
    fields.strokeLength.resize(10);
    CHECK_THROWS_WITH_AS(generateStrokes(state, 5, fields, brushes, {64, 64}, {}, threads(1)),
                         doctest::Contains("length"), InputError);
  }
  SUBCASE("NaN in a field names the field, pixel and frame") {
    fields.orientationY[3 * 32 + 7] = NAN;
    try {
      generateStrokes(state, 5, fields, brushes, {64, 64}, {}, threads(1));
      FAIL("no error");
    } catch (const InputError& e) {
      CHECK(e.context().frame == 5);
      CHECK(e.context().key == "orientation_y");
      CHECK(std::string(e.what()).find("(7, 3)") != std::string::npos);
    }
  }
  SUBCASE("state for another frame, brush with the wrong layout") {
    state.anchors.push_back({0, 0, {0.5f, 0.5f}, {}});
    state.frame = 2;
    CHECK_THROWS_AS(generateStrokes(state, 3, fields, brushes, {64, 64}, {}, threads(1)), InputError);
    StrokeSettings s;
    s.numTextures = 2;
    // Footprints of one tile serve any layout; the look brush must have the settings' variants.
    CHECK_NOTHROW(generateStrokes(state, 2, fields, brushes, {64, 64}, s, threads(1)));
    state.anchors = {{0, 2, {0.5f, 0.5f}, {}}};
    state.frame = 2;
    StrokeBrushes withLook = brushes;
    withLook.look = blobBrush(0.9f, 0.7f);
    CHECK_THROWS_AS(generateStrokes(state, 2, fields, withLook, {64, 64}, s, threads(1)), InputError);
  }
}
