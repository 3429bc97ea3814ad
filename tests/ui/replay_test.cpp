// The replay reader (ui/replay.h): every step of docs/app.md's table reads; bad steps are input
// errors naming the file, the step and the key — including the fuzz finding of issue 18 (a frame
// of 4.4e69, whose conversion to int was undefined behaviour).
#include <doctest/doctest.h>

#include "support/test_support.h"
#include "ui/replay.h"
#include "util/error.h"

namespace plume {
namespace {

std::string errorOf(const std::filesystem::path& file) {
  try {
    (void)ui::readReplay(file);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("a replay of every kind of step reads") {
  const auto steps = ui::readReplay(PLUME_SOURCE_DIR "/tests/fuzz/corpus/replay/session.json");
  REQUIRE(steps.size() == 40);
  CHECK(steps[0].op == "open");
  CHECK(steps[0].text == "project");
  CHECK(steps[1].timeout == 240.0);
  CHECK(steps[2].count == 3);
  const auto drag = steps[9];
  CHECK(drag.op == "drag");
  CHECK(drag.count == 15);
  CHECK(drag.shift);
  CHECK(drag.to.x == 80.0f);
  CHECK(steps[10].screen);
  CHECK(steps[10].button == 2);
}

TEST_CASE("bad replay steps are input errors naming the file, the step and the key") {
  const std::string finding = errorOf(PLUME_SOURCE_DIR "/tests/fuzz/corpus/replay/finding-int-overflow.json");
  CHECK(finding.find("step 2.frame must be a whole number") != std::string::npos);
  CHECK(finding.find("finding-int-overflow.json") != std::string::npos);
  test::TempDir dir;
  auto check = [&](const std::string& text, const std::string& expected) {
    CAPTURE(text);
    test::writeFile(dir / "r.json", text);
    const std::string msg = errorOf(dir / "r.json");
    CHECK_MESSAGE(msg.find(expected) != std::string::npos, msg);
  };
  check(R"([{"do": "frames", "count": 2.5}])", "step 0.count must be a whole number");
  check(R"([{"do": "frames", "count": "many"}])", "step 0.count must be a whole number");
  check(R"([{"do": "scrub", "first": 1, "last": 1e12}])", "step 0.last must be a whole number");
  check(R"([{"do": "export", "path": "o", "canvas": -3e40}])", "step 0.canvas");
  check(R"([{"do": "drag", "from": [0, 0], "to": [1e30, 0]}])", "step 0.to is out of range");
  check(R"([{"do": "idle", "seconds": "long"}])", "step 0.seconds must be a number");
  check(R"([{"do": "fly"}])", "unknown operation 'fly'");
  check(R"({"do": "open"})", "a replay is a JSON array of steps");
}

}  // namespace plume
