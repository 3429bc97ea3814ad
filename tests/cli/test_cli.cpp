// plume-cli end to end: exit codes, JSON summaries, honest stage lists.
#include <doctest/doctest.h>

#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include <limits>

#include "scene/vdb_source.h"
#include "support/test_support.h"

using plume::test::runCli;
using plume::test::TempDir;
using Json = nlohmann::json;

TEST_CASE("usage errors exit 2, bad input exits 3 naming the file") {
  CHECK(runCli("frobnicate").exitCode == 2);
  CHECK(runCli("").exitCode == 2);
  auto r = runCli("info /nonexistent/scene.json");
  CHECK(r.exitCode == 3);
  CHECK(r.err.find("/nonexistent/scene.json") != std::string::npos);
  r = runCli("info builtin:nope");
  CHECK(r.exitCode == 3);
  CHECK(r.err.find("unknown builtin scene 'nope'") != std::string::npos);
  r = runCli("info 'builtin:sphere?res=16' --frames 5:2");
  CHECK(r.exitCode == 2);
}

TEST_CASE("an output path that cannot be written exits 3 naming it") {
  TempDir dir;
  std::ofstream(dir / "blocker") << "a file where a folder should be";
  auto r = runCli("new 'builtin:sphere?res=16&frames=2' -q '" + (dir / "blocker" / "proj").string() + "'");
  CHECK(r.exitCode == 3);
  CHECK(r.err.find("blocker") != std::string::npos);
  CHECK(r.err.find("internal error") == std::string::npos);
}

TEST_CASE("SIGINT and SIGTERM stop a long run within a second, with a message and exit 130") {
  for (const char* sig : {"INT", "TERM"}) {
    TempDir dir;
    const std::string cmd =
        fmt::format("timeout -s {} --preserve-status 3 '{}' run 'builtin:rising-smoke?res=32&frames=24' -q --out '{}' "
                    "2>'{}'",
                    sig, PLUME_CLI_PATH, (dir / "out").string(), (dir / "err.txt").string());
    const auto start = std::chrono::steady_clock::now();
    const int status = std::system(cmd.c_str());
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    CAPTURE(sig);
    CHECK(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 130);
    CHECK(seconds < 3.0 + 1.0 * plume::test::slowdown());  // the signal comes at 3 s
    std::ifstream in(dir / "err.txt");
    const std::string err((std::istreambuf_iterator<char>(in)), {});
    CHECK(err.find(std::string("interrupted (SIG") + sig + ")") != std::string::npos);
  }
}

TEST_CASE("a file that is not a VDB is bad input") {
  TempDir dir;
  plume::test::writeFile(dir / "fake_0001.vdb", "this is not a VDB file");
  plume::test::writeFile(dir / "scene.json", R"({"plume_scene": 1, "frames": {"start": 1, "end": 1},
    "volume": {"type": "vdb", "files": "fake_####.vdb"},
    "camera": {"position": [0, -4, 0], "look_at": [0, 0, 0], "fov_deg": 30}})");
  auto r = runCli("info '" + (dir / "scene.json").string() + "'");
  CHECK(r.exitCode == 3);
  CHECK(r.err.find("fake_0001.vdb") != std::string::npos);
}

TEST_CASE("info --json describes the analytic ball") {
  auto r = runCli("info 'builtin:sphere?res=16&frames=3' --json -q");
  REQUIRE(r.exitCode == 0);
  Json j = Json::parse(r.out);
  CHECK(j["frames"]["count"] == 3);
  REQUIRE(j["volume"]["frames"].size() == 1);
  const Json& g = j["volume"]["frames"][0]["grids"][0];
  CHECK(g["channel"] == "density");
  CHECK(g["max"].get<double>() == doctest::Approx(1.0));
  CHECK(j["lights"].size() == 2);
}

TEST_CASE("run paints a scene end to end: automatic exemplars, training, strokes, frames and a GIF") {
  TempDir dir;
  auto r = runCli("run 'builtin:sphere?res=16&frames=2' --canvas 128 --width 128 --json -q --out '" + dir.path().string() + "'");
  REQUIRE(r.exitCode == 0);
  Json j = Json::parse(r.out);
  std::vector<std::string> names;
  for (const auto& s : j["stages"]) {
    names.push_back(s["stage"]);
    CHECK(s["available"] == true);
  }
  CHECK(names == std::vector<std::string>{"scene", "project", "training", "render"});
  CHECK(j["stages"][0]["details"]["frames_validated"] == 2);
  CHECK(j["stages"][1]["details"]["exemplars"].size() >= 1);
  const Json& render = j["stages"][3]["details"];
  CHECK(render["mean_strokes"].get<double>() > 10);
  CHECK(render["canvas"][0] == 128);
  // What the transfer computed of each frame's features and why, and what it skipped.
  CHECK(render["features"]["plan"]["computed"]["mask"].is_string());
  CHECK(render["features"]["plan"]["skipped"]["object_id"] == "not requested");
  CHECK(render["features"]["frames_computed"].is_number());
  CHECK(render["features"]["stage_seconds"].is_object());
  CHECK(std::filesystem::exists(dir / "frames" / "frame_0002.png"));
  CHECK(std::filesystem::exists(dir / "frames" / "frame_0002.exr"));
  CHECK(std::filesystem::exists(dir / "strokes" / "strokes_0002.bin"));
  CHECK(std::filesystem::exists(dir / "animation.gif"));
  CHECK(std::filesystem::exists(dir / "project" / "style.json"));
  CHECK(std::filesystem::exists(dir / "run.json"));
  CHECK(std::filesystem::exists(dir / "scene_info.json"));

  // Into the same folder, another scene is refused (it would paint the old one) unless --force
  // moves the old project aside; nothing is deleted.
  const std::string other = "run 'builtin:sphere?res=16&frames=3' --canvas 128 -q --out '" + dir.path().string() + "'";
  r = runCli(other);
  CHECK(r.exitCode == 3);
  CHECK(r.err.find("made for the scene 'builtin:sphere?res=16&frames=2'") != std::string::npos);
  CHECK(r.err.find("--force") != std::string::npos);
  r = runCli(other + " --force --width 128");
  CHECK(r.exitCode == 0);
  CHECK(std::filesystem::exists(dir / "project.replaced-1" / "project.json"));
  CHECK(std::filesystem::exists(dir / "frames" / "frame_0003.png"));

  // The same scene with other feature settings is refused too, naming what differs; the same
  // settings resume.
  r = runCli(other + " --quality draft --width 96");
  CHECK(r.exitCode == 3);
  CHECK(r.err.find("the 'standard' feature preset, not 'draft' and features 128 pixels wide, not 96") !=
        std::string::npos);
  r = runCli(other + " --quality standard --width 128 --frames 1:1");
  CHECK(r.exitCode == 0);
  CHECK(!std::filesystem::exists(dir / "project.replaced-2"));
}

TEST_CASE("render: a bare scene without a style says how to get one; bad settings name the key") {
  TempDir dir;
  auto r = runCli("render 'builtin:sphere?res=16&frames=2' -q --out '" + dir.path().string() + "'");
  CHECK(r.exitCode == 2);
  CHECK(r.err.find("needs --style") != std::string::npos);
  CHECK(r.err.find("plume-cli train") != std::string::npos);
  r = runCli("run 'builtin:sphere?res=16&frames=2' -q --set strokes.no_such_key=1 --out '" + dir.path().string() + "'");
  CHECK(r.exitCode == 3);
  CHECK(r.err.find("no_such_key") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir / "project"));  // refused before any exemplar or feature work
}

TEST_CASE("export-vdb writes a scene that reads back with the same grids") {
  TempDir dir;
  auto r = runCli("export-vdb 'builtin:sphere?res=16&frames=2' '" + dir.path().string() + "' -q");
  REQUIRE(r.exitCode == 0);
  CHECK(std::filesystem::exists(dir / "vdb" / "sphere_0001.vdb"));
  auto a = runCli("info 'builtin:sphere?res=16&frames=2' --json -q --frame 2");
  auto b = runCli("info '" + (dir / "scene.json").string() + "' --json -q --frame 2");
  REQUIRE(a.exitCode == 0);
  REQUIRE(b.exitCode == 0);
  Json ja = Json::parse(a.out), jb = Json::parse(b.out);
  const Json& ga = ja["volume"]["frames"][0]["grids"][0];
  const Json* gb = nullptr;
  for (const Json& g : jb["volume"]["frames"][0]["grids"])
    if (g["channel"] == "density") gb = &g;
  REQUIRE(gb);
  CHECK((*gb)["max"].get<double>() == doctest::Approx(ga["max"].get<double>()));
  CHECK((*gb)["bbox_world"]["min"][0].get<double>() >= ga["bbox_world"]["min"][0].get<double>() - 1e-6);
  CHECK(jb["cameras"]["frames"][0]["position"][1].get<double>() ==
        doctest::Approx(ja["cameras"]["frames"][0]["position"][1].get<double>()));
}

namespace {

/// A scene file around a one-grid VDB volume written by Plume itself.
std::string vdbScene(const std::string& policy) {
  std::string nonFinite = policy.empty() ? "" : ", \"non_finite\": \"" + policy + "\"";
  return R"({"plume_scene": 1, "frames": {"start": 1, "end": 1},
    "volume": {"type": "vdb", "files": "v_####.vdb")" +
         nonFinite + R"(},
    "camera": {"position": [0, -4, 0], "look_at": [0, 0, 0], "fov_deg": 30}})";
}

}  // namespace

TEST_CASE("NaN voxels: an error naming the count and first voxel, or the scene file's policy") {
  TempDir dir;
  plume::scene::VolumeFrame f;
  plume::scene::DenseGrid g({4, 4, 4}, glm::dmat4(1.0), 0.0f);
  for (float& v : g.data()) v = 0.5f;
  g.at(1, 2, 3) = std::numeric_limits<float>::quiet_NaN();
  g.at(2, 2, 3) = std::numeric_limits<float>::infinity();
  f.scalars.emplace("density", g);
  plume::scene::writeVdbFrame(dir / "v_0001.vdb", f);
  plume::test::writeFile(dir / "scene.json", vdbScene(""));
  auto r = runCli("run '" + (dir / "scene.json").string() + "' -q --width 64 --out '" + (dir / "out").string() + "'");
  CHECK(r.exitCode == 3);
  CHECK(r.err.find("v_0001.vdb") != std::string::npos);
  CHECK(r.err.find("2 non-finite") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir / "out" / "run.json"));
  plume::test::writeFile(dir / "scene.json", vdbScene("zero"));
  r = runCli("run '" + (dir / "scene.json").string() + "' -q --json --width 64 --out '" + (dir / "out").string() + "'");
  CHECK(r.exitCode == 0);
  CHECK(r.err.find("non-finite") != std::string::npos);  // warned
}

TEST_CASE("unknown keys, wrong types and degenerate cameras exit 3 naming the key") {
  TempDir dir;
  plume::test::writeFile(dir / "a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const std::string base = R"({"plume_scene": 1, "frames": {"start": 1, "end": 1}, "surfaces": [{"obj": "a.obj"}],
    "camera": {"position": [0, -4, 0], "look_at": [0, 0, 0], "up": UP, "fov_deg": FOV}EXTRA})";
  auto make = [&](std::string up, std::string fov, std::string extra) {
    std::string s = base;
    s.replace(s.find("UP"), 2, up);
    s.replace(s.find("FOV"), 3, fov);
    s.replace(s.find("EXTRA"), 5, extra);
    plume::test::writeFile(dir / "scene.json", s);
    return runCli("info -q '" + (dir / "scene.json").string() + "'");
  };
  CHECK(make("[0, 0, 1]", "30", "").exitCode == 0);
  auto r = make("[0, 0, 1]", "30", ", \"lightz\": []");
  CHECK(r.exitCode == 3);
  CHECK(r.err.find("/lightz") != std::string::npos);
  r = make("[0, 0, 1]", "\"wide\"", "");
  CHECK(r.exitCode == 3);
  CHECK(r.err.find("/camera/fov_deg") != std::string::npos);
  r = make("[0, 0, 0]", "30", "");
  CHECK(r.exitCode == 3);
  CHECK(r.err.find("up") != std::string::npos);
  r = make("[0, 0, 1]", "0", "");
  CHECK(r.exitCode == 3);
  CHECK(r.err.find("/camera") != std::string::npos);
}

TEST_CASE("features writes finite channels, previews and lists what a scene yields") {
  TempDir dir;
  auto r = runCli(
      "features 'builtin:sphere?res=16&frames=2' --frames 1:2 --quality draft --width 32 --preview --json -q --out '" +
      dir.path().string() + "'");
  REQUIRE(r.exitCode == 0);
  Json j = Json::parse(r.out);
  CHECK(j["all_finite"] == true);
  CHECK(j["frames"].size() == 2);
  CHECK(std::filesystem::exists(dir / "features_0002.exr"));
  CHECK(std::filesystem::exists(dir / "features_0002.json"));
  CHECK(std::filesystem::exists(dir / "preview_intensity_0001.png"));
  CHECK_FALSE(j["channels"].contains("temperature"));
  r = runCli("features --list 'builtin:rising-smoke?res=16&frames=3' --json -q");
  REQUIRE(r.exitCode == 0);
  Json list = Json::parse(r.out);
  int yielded = 0;
  for (const auto& c : list["channels"])
    if (c["channel"] == "temperature" || c["channel"] == "apparent_relative_velocity_u")
      yielded += c["yielded"].get<bool>();
  CHECK(yielded == 2);
  CHECK(runCli("features 'builtin:sphere?res=16' --quality ultra -q").exitCode == 2);

  // --channels: only those and what they need, with --list saying why.
  r = runCli("features --list 'builtin:rising-smoke?res=16&frames=3' --quality draft --channels "
             "silhouette_distance,silhouette_guided_perp --json -q");
  REQUIRE(r.exitCode == 0);
  const Json listed = Json::parse(r.out);
  std::map<std::string, Json> entry;
  for (const auto& c : listed["channels"]) entry[c["channel"].get<std::string>()] = c;
  CHECK(entry["silhouette_distance"]["computed"] == true);
  CHECK(entry["silhouette_guided_para"]["computed"] == true);
  CHECK(entry["transmittance"]["why"].get<std::string>().find("always") != std::string::npos);
  CHECK(entry["temperature"]["computed"] == false);
  CHECK(entry["temperature"]["why"] == "not requested");
  CHECK(entry["intensity_r"]["computed"] == false);  // draft: no adaptive rays, so no intensity
  TempDir some;
  r = runCli("features 'builtin:rising-smoke?res=16&frames=3' --frames 2:2 --quality draft --width 32 --channels "
             "silhouette_distance --no-bases --json -q --out '" + some.path().string() + "'");
  REQUIRE(r.exitCode == 0);
  const Json only = Json::parse(r.out);
  CHECK(only["plan"]["skipped"]["intensity_r"] == "not requested");
  CHECK(only["stage_seconds"].contains("march"));
  r = runCli("features 'builtin:sphere?res=16' --channels silhouette --list -q");
  CHECK(r.exitCode == 3);
  CHECK(r.err.find("unknown basis 'silhouette'") != std::string::npos);
}

TEST_CASE("new creates a project with automatically chosen exemplar frames and never overwrites one") {
  TempDir dir;
  const std::string project = (dir.path() / "shot").string();
  auto r = runCli("new 'builtin:sphere?res=16&frames=12&schedule=1,4' '" + project +
                  "' --width 32 --quality draft --json -q");
  REQUIRE(r.exitCode == 0);
  Json j = Json::parse(r.out);
  REQUIRE(j["exemplars"].size() >= 1);
  CHECK(j["exemplars"][0]["width"] == 32);
  CHECK(std::filesystem::exists(dir / "shot" / "project.json"));
  auto again = runCli("new 'builtin:sphere?res=16&frames=12' '" + project + "' -q");
  CHECK(again.exitCode == 3);
  CHECK(again.err.find("project.json") != std::string::npos);
}

TEST_CASE("train on an unpainted project and transfer without a style exit 3 saying what to do") {
  TempDir dir;
  const std::string project = (dir.path() / "shot").string();
  REQUIRE(runCli("new 'builtin:sphere?res=16&frames=6' '" + project + "' --width 32 --quality draft -q").exitCode == 0);
  auto t = runCli("train '" + project + "' -q");
  CHECK(t.exitCode == 3);
  CHECK(t.err.find("painted") != std::string::npos);
  auto x = runCli("transfer '" + project + "' --frames 1 --out '" + (dir.path() / "a").string() + "' -q");
  CHECK(x.exitCode == 3);
  CHECK(x.err.find("plume-cli train") != std::string::npos);
}

TEST_CASE("import writes a scene file that opens from any folder: the volume's files and the surfaces' OBJs rebased") {
  const auto shelf = plume::test::sharedScene("shelf_plume");
  if (!shelf) {
    MESSAGE("SKIP: ../shared/data/scenes/shelf_plume is absent");
    return;
  }
  TempDir dir;
  std::filesystem::create_directories(dir / "a" / "b");
  const std::string out = (dir / "a" / "b" / "shelf.json").string();
  REQUIRE(runCli("import '" + shelf->string() + "' '" + out + "' -q").exitCode == 0);
  const auto r = runCli("info '" + out + "' --json -q");
  REQUIRE(r.exitCode == 0);
  CHECK(Json::parse(r.out)["surfaces"].size() == 1);
}
