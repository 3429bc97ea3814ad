// Scene files: schema, strictness, bad input named by file and key.
#include <doctest/doctest.h>

#include "scene/scene.h"
#include "scene/scene_file.h"
#include "support/test_support.h"

using namespace plume;
using namespace plume::scene;

namespace {

const char* kSurfaceScene = R"({
  "plume_scene": 1,
  "name": "cube",
  "frames": {"start": 1, "end": 3, "fps": 30},
  "camera": {"width": 320, "height": 240, "fov_deg": 40, "sensor_fit": "vertical",
             "position": [0, -5, 1], "look_at": [0, 0, 1], "up": [0, 0, 1]},
  "lights": [
    {"name": "sun", "type": "sun", "direction": [0, 0, -1], "color": [1, 0.9, 0.8], "intensity": 3},
    {"name": "lamp", "type": "point", "position": [1, 2, 3],
     "keyframes": [{"frame": 1, "intensity": 1}, {"frame": 3, "intensity": 3}]},
    {"type": "ambient", "color": [0.1, 0.1, 0.1]}
  ],
  "surfaces": [{"name": "cube", "obj": "cube.obj", "color": [0.5, 0.5, 0.5],
                "transform": {"translate": [0, 0, 1], "scale": 0.5}}],
  "background": [0.1, 0.2, 0.3]
})";

const char* kCubeObj = R"(v -1 -1 -1
v 1 -1 -1
v 1 1 -1
v -1 1 -1
v -1 -1 1
v 1 -1 1
v 1 1 1
v -1 1 1
f 1 4 3 2
f 5 6 7 8
f 1 2 6 5
f 2 3 7 6
f 3 4 8 7
f 4 1 5 8
)";

Scene readWith(const test::TempDir& dir, const std::string& text) {
  test::writeFile(dir / "cube.obj", kCubeObj);
  test::writeFile(dir / "scene.json", text);
  return readSceneFile(dir / "scene.json");
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  std::size_t p = s.find(from);
  REQUIRE(p != std::string::npos);
  return s.replace(p, from.size(), to);
}

}  // namespace

TEST_CASE("a surface scene file reads into the typed scene") {
  test::TempDir dir;
  Scene s = readWith(dir, kSurfaceScene);
  CHECK(s.name == "cube");
  CHECK(s.frameStart == 1);
  CHECK(s.frameEnd == 3);
  CHECK(s.fps == 30.0);
  CHECK_FALSE(s.hasMedium());
  REQUIRE(s.surfaces.size() == 1);
  TriangleMesh m = s.surfaces[0].source->mesh(1);
  CHECK(m.triangles.size() == 12);
  Box3 b = m.bounds();
  CHECK(b.lo.z == doctest::Approx(0.5));
  CHECK(b.hi.z == doctest::Approx(1.5));
  REQUIRE(s.lights.size() == 3);
  CHECK(s.lights[0].first().type == LightType::Directional);
  CHECK(s.lights[1].at(2).intensity == doctest::Approx(2.0));
  CHECK(s.lights[2].first().type == LightType::Ambient);
  Camera c = s.camera.at(2);
  CHECK(c.width == 320);
  CHECK(c.fit == SensorFit::Vertical);
  CHECK(glm::length(c.forward() - glm::dvec3(0, 1, 0)) < 1e-9);
  CHECK(s.background.z == doctest::Approx(0.3));
}

TEST_CASE("unknown keys are rejected with their path") {
  test::TempDir dir;
  CHECK_THROWS_WITH_AS(readWith(dir, replace(kSurfaceScene, "\"fps\": 30", "\"fps\": 30, \"fsp\": 3")),
                       doctest::Contains("/frames/fsp"), InputError);
  CHECK_THROWS_WITH_AS(readWith(dir, replace(kSurfaceScene, "\"intensity\": 3}", "\"intensity\": 3, \"colour\": 1}")),
                       doctest::Contains("/lights/0/colour"), InputError);
}

TEST_CASE("wrong types name the file and key") {
  test::TempDir dir;
  try {
    readWith(dir, replace(kSurfaceScene, "\"fps\": 30", "\"fps\": \"thirty\""));
    FAIL("expected an error");
  } catch (const InputError& e) {
    std::string what = e.what();
    CHECK(what.find("scene.json") != std::string::npos);
    CHECK(what.find("/frames/fps") != std::string::npos);
    CHECK(what.find("expected a number") != std::string::npos);
  }
  CHECK_THROWS_WITH_AS(readWith(dir, replace(kSurfaceScene, "\"type\": \"sun\"", "\"type\": \"spot\"")),
                       doctest::Contains("'spot' is not one of"), InputError);
}

TEST_CASE("degenerate cameras are errors naming the camera key") {
  test::TempDir dir;
  CHECK_THROWS_WITH_AS(readWith(dir, replace(kSurfaceScene, "\"up\": [0, 0, 1]", "\"up\": [0, 0, 0]")),
                       doctest::Contains("up"), InputError);
  CHECK_THROWS_AS(readWith(dir, replace(kSurfaceScene, "\"fov_deg\": 40", "\"fov_deg\": 0")), InputError);
  CHECK_THROWS_AS(readWith(dir, replace(kSurfaceScene, "\"fov_deg\": 40", "\"fov_deg\": -5")), InputError);
}

TEST_CASE("malformed JSON and missing files name the file") {
  test::TempDir dir;
  test::writeFile(dir / "broken.json", "{\"plume_scene\": 1, ");
  CHECK_THROWS_WITH_AS(readSceneFile(dir / "broken.json"), doctest::Contains("broken.json"), InputError);
  CHECK_THROWS_WITH_AS(openScene((dir / "nope.json").string(), {}), doctest::Contains("nope.json"), InputError);
  Scene ok = readWith(dir, kSurfaceScene);
  // The OBJ is read lazily; a missing one is an error naming it when the frame is needed.
  test::writeFile(dir / "scene2.json", replace(kSurfaceScene, "cube.obj", "missing.obj"));
  Scene s = readSceneFile(dir / "scene2.json");
  CHECK_THROWS_WITH_AS(s.surfaces[0].source->mesh(1), doctest::Contains("missing.obj"), InputError);
}

TEST_CASE("a scene needs a volume or surfaces, and a sane frame range") {
  test::TempDir dir;
  std::string noContent = replace(kSurfaceScene, "\"surfaces\"", "\"unused_surfaces\"");
  CHECK_THROWS_AS(readWith(dir, noContent), InputError);
  CHECK_THROWS_WITH_AS(readWith(dir, replace(kSurfaceScene, "\"end\": 3", "\"end\": 0")),
                       doctest::Contains("before 'start'"), InputError);
  // A damaged 'end' must not size the per-frame work (once 17 GB in 20 s).
  CHECK_THROWS_WITH_AS(readWith(dir, replace(kSurfaceScene, "\"end\": 3", "\"end\": 2147483647")),
                       doctest::Contains("more than a shot has (at most 1000000)"), InputError);
  CHECK_NOTHROW(readWith(dir, replace(kSurfaceScene, "\"end\": 3", "\"end\": 1000000")));
  CHECK_THROWS_WITH_AS(readWith(dir, replace(kSurfaceScene, "\"plume_scene\": 1", "\"plume_scene\": 7")),
                       doctest::Contains("unsupported scene-file version"), InputError);
}

TEST_CASE("a Blender export's vdb_files text gives its path token, the sentence's punctuation trimmed") {
  CHECK(vdbPatternToken("vdb/small_fire_NNNN.vdb (copied from /tmp/cache)") == "vdb/small_fire_NNNN.vdb");
  CHECK(vdbPatternToken("vdb/x_NNNN.vdb, frames 1..12: density, flame") == "vdb/x_NNNN.vdb");
  CHECK(vdbPatternToken("(vdb/x_NNNN.vdb)") == "vdb/x_NNNN.vdb");
  CHECK(vdbPatternToken("  \"vdb/x_NNNN.vdb\";") == "vdb/x_NNNN.vdb");
  CHECK(vdbPatternToken("vdb/x_NNNN.vdb") == "vdb/x_NNNN.vdb");
  CHECK(vdbPatternToken("   ").empty());
  // Through the reader: the pattern becomes the scene's VDB file pattern.
  const json::Json j = json::Json::parse(R"({
    "frame_start": 1, "frame_end": 12, "fps": 24,
    "domain": {"voxel_size": [0.1, 0.1, 0.1], "vdb_world_to_blender_world_translation": [0, 0, 0]},
    "vdb_files": "vdb/x_NNNN.vdb, frames 1..12: density, flame",
    "volume_material": {"color": [0.8, 0.8, 0.8]},
    "camera": {"width": 64, "height": 64, "vfov_deg": 40, "frames": []}})");
  CHECK(convertBlenderDataExport(j, "/tmp/scene.json")["volume"]["files"] == "vdb/x_####.vdb");
}

TEST_CASE("a Blender export's obstacle becomes a surface in world space; its colour material is read") {
  json::Json j = json::Json::parse(R"({
    "frame_start": 1, "frame_end": 12, "fps": 24,
    "domain": {"voxel_size": [0.1, 0.1, 0.1], "vdb_world_to_blender_world_translation": [0, 0, 0]},
    "vdb_files": "vdb/x_NNNN.vdb", "volume_material": {"color": [0.8, 0.8, 0.8], "color_attribute": "color"},
    "camera": {"width": 64, "height": 64, "vfov_deg": 40, "frames": []},
    "obstacle": {"obj": "obstacle.obj", "matrix_world": [[2, 0, 0, 5], [0, 2, 0, 0], [0, 0, 2, 0], [0, 0, 0, 1]],
                 "material": {"color": [0.5, 0.4, 0.3]}}})");
  json::Json out = convertBlenderDataExport(j, "/tmp/scene.json");
  REQUIRE(out["surfaces"].size() == 1);
  CHECK(out["surfaces"][0]["obj"] == "obstacle.obj");
  CHECK(out["surfaces"][0]["color"] == json::Json::array({0.5, 0.4, 0.3}));
  CHECK_FALSE(out["surfaces"][0].contains("transform"));  // the OBJ is in world space already
  CHECK(out["medium"]["albedo_from"] == "color_grids");
  j["obstacle"] = nullptr;
  j["volume_material"]["color_attribute"] = "";
  out = convertBlenderDataExport(j, "/tmp/scene.json");
  CHECK_FALSE(out.contains("surfaces"));
  CHECK(out["medium"]["albedo_from"] == "constant");
}
