/// Settings table, anchor-state and stroke-data files.
#include <doctest/doctest.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

#include "strokes/stroke_io.h"
#include "strokes/stroke_settings.h"
#include "support/test_support.h"

using namespace plume;
using namespace plume::strokes;

TEST_CASE("stroke settings: RisingSmoke defaults, every key settable, validate names the key") {
  StrokeSettings s;
  CHECK(s.widthFactor == 0.3);
  CHECK(s.lengthFactor == 0.2);
  CHECK(s.strokeStepLength == 0.003);
  CHECK(s.strokeStepLengthAccuracy == 0.05);
  CHECK(s.consecutiveFailureMax == 200);
  CHECK(s.angularRandomOffsetDeg == 5.0);
  CHECK(s.sort() == SortType::AddSortIndex);
  s.validate();
  const auto& fields = strokeSettingsFields();
  const json::Json j = settingsToJson(s, fields);
  CHECK(j.size() == fields.size());
  for (const auto& f : fields) CHECK(setFromText(s, fields, f.key, f.key == std::string("remove_hidden_strokes") ? "true" : "1"));
  CHECK(s.fps == 1.0);
  CHECK_FALSE(setFromText(s, fields, "no_such_key", "1"));
  StrokeSettings bad;
  bad.sortType = 4;
  CHECK_THROWS_WITH_AS(bad.validate(), doctest::Contains("sort_type"), InputError);
  bad = {};
  bad.strokeStepLength = 0.0;
  CHECK_THROWS_WITH_AS(bad.validate(), doctest::Contains("stroke_step_length"), InputError);
}

TEST_CASE("anchor state and stroke data round-trip exactly; corrupt files name the file") {
  plume::test::TempDir dir("plume-stroke-io");
  StrokeState state;
  state.frame = 17;
  state.nextId = 12;
  state.anchors = {{3, 5, {0.125f, 0.7f}, {0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f}}, {11, 17, {-0.3f, 1.2f}, {}}};
  saveStrokeState(dir / "a" / "state.bin", state);  // creates the folder
  const StrokeState back = loadStrokeState(dir / "a" / "state.bin");
  CHECK(back.frame == 17);
  CHECK(back.nextId == 12);
  REQUIRE(back.anchors.size() == 2);
  CHECK(back.anchors[0].position == state.anchors[0].position);
  CHECK(back.anchors[0].random == state.anchors[0].random);
  CHECK(back.anchors[1].bornFrame == 17);

  FrameStrokes fs;
  fs.frame = 17;
  fs.canvas = {640, 480};
  Stroke s;
  s.anchorId = 3;
  s.points = {{0.1f, 0.2f}, {0.2f, 0.25f}, {0.3f, 0.2f}};
  s.width = 0.01f;
  s.color = {0.1f, 0.2f, 0.3f, 1.0f};
  s.length = 0.2f;
  s.texId = 1;
  s.mipLevel = 2;
  s.texStart = 0.05f;
  fs.strokes = {s, s};
  fs.strokes[1].points.pop_back();
  saveFrameStrokes(dir / "strokes.bin", fs);
  const FrameStrokes fb = loadFrameStrokes(dir / "strokes.bin");
  CHECK(fb.canvas.width == 640);
  REQUIRE(fb.strokes.size() == 2);
  CHECK(fb.strokes[0].points == s.points);
  CHECK(fb.strokes[1].points.size() == 2);
  CHECK(fb.strokes[0].color == s.color);
  CHECK(fb.strokes[0].mipLevel == 2);
  CHECK(fb.strokes[0].texStart == 0.05f);
  CHECK(std::filesystem::file_size(dir / "strokes.bin") < 48 + 2 * 64 + 5 * 8);


  // Version 2 keeps the optional corner colours; a version-1 file (no flag block) still loads.
  fs.strokes[1].corners = CornerColors{glm::vec3(0.9f, 0.8f, 0.7f), glm::vec3(0.1f), glm::vec3(0.5f, 0.25f, 0.0f),
                                       glm::vec3(1.0f)};
  saveFrameStrokes(dir / "graded.bin", fs);
  const FrameStrokes fg = loadFrameStrokes(dir / "graded.bin");
  CHECK_FALSE(fg.strokes[0].corners.has_value());
  REQUIRE(fg.strokes[1].corners.has_value());
  CHECK(*fg.strokes[1].corners == *fs.strokes[1].corners);
  {
    std::ifstream in(dir / "strokes.bin", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::size_t n = 2, flags = 8 + 4 + 12 + 16 + 8 * n + 8 * (n + 1) + 4 * n + 4 * n + 16 * n;
    bytes.erase(flags, n);  // no stroke of this file has an end colour: drop the flag block
    const std::uint32_t v1 = 1;
    std::memcpy(bytes.data() + 8, &v1, 4);
    std::ofstream(dir / "v1.bin", std::ios::binary) << bytes;
    const FrameStrokes old = loadFrameStrokes(dir / "v1.bin");
    REQUIRE(old.strokes.size() == 2);
    CHECK(old.strokes[1].points == fb.strokes[1].points);
    CHECK(old.strokes[0].texStart == 0.05f);
    CHECK_FALSE(old.strokes[0].corners.has_value());
    const std::uint32_t v9 = 9;
    std::memcpy(bytes.data() + 8, &v9, 4);
    std::ofstream(dir / "v9.bin", std::ios::binary) << bytes;
    CHECK_THROWS_WITH_AS(loadFrameStrokes(dir / "v9.bin"), doctest::Contains("version 9"), InputError);
  }

  CHECK_THROWS_WITH_AS(loadFrameStrokes(dir / "a" / "state.bin"), doctest::Contains("state.bin"), InputError);
  CHECK_THROWS_WITH_AS(loadStrokeState(dir / "missing.bin"), doctest::Contains("missing.bin"), InputError);
  std::filesystem::resize_file(dir / "strokes.bin", std::filesystem::file_size(dir / "strokes.bin") - 4);
  CHECK_THROWS_WITH_AS(loadFrameStrokes(dir / "strokes.bin"), doctest::Contains("truncated"), InputError);
}
