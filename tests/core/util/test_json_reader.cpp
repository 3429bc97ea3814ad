#include <doctest/doctest.h>

#include <fstream>

#include "support/test_support.h"
#include "util/json_reader.h"
#include "util/memory_budget.h"

using plume::json::Json;
using plume::json::Reader;

TEST_CASE("json reader reports unknown keys with their path") {
  Json j = Json::parse(R"({"a": 1, "b": {"c": 2, "typo": 3}})");
  Reader r(j, "scene.json");
  CHECK(r.integer("a", 0) == 1);
  Reader b = r.at("b");
  CHECK(b.integer("c", 0) == 2);
  r.finish();
  try {
    b.finish();
    FAIL("expected an error");
  } catch (const plume::InputError& e) {
    std::string what = e.what();
    CHECK(what.find("/b/typo") != std::string::npos);
    CHECK(what.find("scene.json") != std::string::npos);
  }
}

TEST_CASE("json reader type errors name the key and the found type") {
  Json j = Json::parse(R"({"fps": "fast", "pos": [1, 2]})");
  Reader r(j, "s.json");
  CHECK_THROWS_WITH_AS(r.at("fps").number(), doctest::Contains("/fps"), plume::InputError);
  CHECK_THROWS_WITH_AS(r.at("pos").vec3(), doctest::Contains("3 numbers"), plume::InputError);
  CHECK_THROWS_WITH_AS(r.at("missing"), doctest::Contains("missing required key 'missing'"), plume::InputError);
}

TEST_CASE("row-major matrices become glm column-major") {
  Json j = Json::parse(R"([[1,0,0,5],[0,1,0,6],[0,0,1,7],[0,0,0,1]])");
  glm::dmat4 m = Reader(j, "m").mat4RowMajor();
  CHECK(m[3][0] == 5.0);
  CHECK(m[3][1] == 6.0);
  CHECK(m[3][2] == 7.0);
}

TEST_CASE("integers out of range are errors naming the key, never wrapped") {
  Json j = Json::parse(R"({"width": 4294967297, "end": 4294967320, "neg": -4294967297, "big": 1e10,
                           "ok": 2147483647, "whole": 24.0, "half": 2.5})");
  Reader r(j, "scene.json");
  CHECK_THROWS_WITH_AS(r.at("width").integer(), doctest::Contains("out of range"), plume::InputError);
  CHECK_THROWS_WITH_AS(r.at("end").integer(), doctest::Contains("/end"), plume::InputError);
  CHECK_THROWS_AS(r.at("neg").integer(), plume::InputError);
  CHECK_THROWS_AS(r.at("big").integer(), plume::InputError);
  CHECK(r.at("ok").integer() == 2147483647);
  CHECK(r.at("whole").integer() == 24);
  CHECK_THROWS_WITH_AS(r.at("half").integer(), doctest::Contains("expected an integer"), plume::InputError);
}

TEST_CASE("a number beyond a double is an input error naming the file") {
  plume::test::TempDir dir;
  std::ofstream(dir / "huge.json") << R"({"fps": 1e999})";
  CHECK_THROWS_WITH_AS(plume::json::parseFile(dir / "huge.json", plume::json::kSceneFile), doctest::Contains("huge.json"), plume::InputError);
}

TEST_CASE("a binary file read as JSON says so without echoing its bytes") {
  plume::test::TempDir dir;
  std::ofstream(dir / "project.json", std::ios::binary) << std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16);
  CHECK_THROWS_WITH_AS(plume::json::parseFile(dir / "project.json", plume::json::kProjectFile), doctest::Contains("binary data"), plume::InputError);
}

TEST_CASE("library messages are tidied: control bytes, whitespace runs, length") {
  CHECK(plume::tidyMessage("a \x01" "b\n\n   c") == "a ?b c");
  CHECK(plume::tidyMessage(std::string(5000, ' ') + "x" + std::string(5000, ' ')) == "x");
  CHECK(plume::tidyMessage(std::string(1000, 'y'), 300).size() == 300 + std::string("…").size());
}

TEST_CASE("a JSON file far larger than its kind's limit is refused before it is parsed") {
  plume::test::TempDir dir;
  // 200 MB (sparse): refused after reading just past the scene-file limit, not parsed.
  const auto big = dir / "scene.json";
  std::ofstream(big) << "{";
  std::filesystem::resize_file(big, 200'000'000);
  CHECK_THROWS_WITH_AS(plume::json::parseFile(big, plume::json::kSceneFile),
                       doctest::Contains("a scene file may have at most 64 MiB"), plume::InputError);
  // Within the kind's limit but over the memory budget the parse would need.
  const auto mid = dir / "style.json";
  std::ofstream(mid) << "[" << std::string(200'000, ' ') << "]";
  plume::memory::setBudget(1 << 20);
  const auto refused = [&] { (void)plume::json::parseFile(mid, plume::json::kStyleFile); };
  CHECK_THROWS_WITH_AS(refused(), doctest::Contains("over the memory budget of 1 MiB"), plume::InputError);
  plume::memory::setBudget(0);
  CHECK(plume::json::parseFile(mid, plume::json::kStyleFile).is_array());
  // A custom kind's limit is named.
  CHECK_THROWS_WITH_AS(plume::json::parseFile(mid, plume::json::FileKind{"test file", 1000}),
                       doctest::Contains("a test file may have at most 1000 B"), plume::InputError);
}
