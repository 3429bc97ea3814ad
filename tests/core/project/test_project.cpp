/// Project folders (core/project/project.h): exact round trip of annotations and layers,
/// crash safety at every point of a save (old or new project, never a mix), and clear errors for
/// broken folders.
#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <set>

#include "project/project.h"
#include "support/test_support.h"
#include "util/error.h"
#include "util/fs.h"

using namespace plume;
using namespace plume::project;

namespace {

/// An image whose values are exact in 8 bits.
Image pattern(int w, int h, int channels, int seed) {
  Image img(w, h, channels);
  for (std::size_t i = 0; i < img.pixels.size(); ++i)
    img.pixels[i] = float((i * 37 + std::size_t(seed) * 11) % 256) / 255.0f;
  return img;
}

Project sample(int seed) {
  Project p;
  p.scene = "builtin:rising-smoke?res=16";
  p.featureSettings["step_voxels"] = "0.25";
  for (int frame : {30, 90}) {
    learn::ExemplarAnnotation e;
    e.frame = frame + seed;
    e.width = 12;
    e.height = 8;
    e.color = pattern(12, 8, 4, seed + frame);
    e.mask = pattern(12, 8, 1, seed);
    e.strokes.push_back({{{0.1, 0.2}, {0.3, 0.25 + 0.01 * seed}}, 0.02});
    e.strokes.push_back({{{0.5, 0.5}, {0.6, 0.4}, {0.7, 0.45}}, 0.035});
    p.exemplars.push_back(std::move(e));
  }
  p.validationFrame = 60;
  p.style = {{"stroke_width_factor", 0.3}};
  return p;
}

/// Equal up to 8-bit decoding round-off (OIIO decodes k as k·(1/255), not k/255).
bool samePixels(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height || a.channels != b.channels) return false;
  for (std::size_t i = 0; i < a.pixels.size(); ++i)
    if (std::abs(a.pixels[i] - b.pixels[i]) > 1e-6f) return false;
  return true;
}

void checkEqual(const Project& a, const Project& b) {
  CHECK(a.scene == b.scene);
  CHECK(a.featureSettings == b.featureSettings);
  CHECK(a.validationFrame == b.validationFrame);
  CHECK(a.style == b.style);
  REQUIRE(a.exemplars.size() == b.exemplars.size());
  for (std::size_t i = 0; i < a.exemplars.size(); ++i) {
    const auto &x = a.exemplars[i], &y = b.exemplars[i];
    CHECK(x.frame == y.frame);
    CHECK(samePixels(x.color, y.color));
    CHECK(samePixels(x.mask, y.mask));
    REQUIRE(x.strokes.size() == y.strokes.size());
    for (std::size_t k = 0; k < x.strokes.size(); ++k) {
      CHECK(x.strokes[k].points == y.strokes[k].points);
      CHECK(x.strokes[k].width == y.strokes[k].width);
    }
  }
}

std::set<std::string> files(const std::filesystem::path& dir) {
  std::set<std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out.insert(std::filesystem::relative(e.path(), dir).string());
  return out;
}

struct Crash {};

}  // namespace

TEST_CASE("a project round-trips its annotations and layers exactly") {
  test::TempDir dir;
  const Project p = sample(0);
  saveProject(dir.path(), p);
  checkEqual(p, loadProject(dir.path()));
  // Saving the same project again changes nothing on disk.
  const auto before = files(dir.path());
  saveProject(dir.path(), p);
  CHECK(files(dir.path()) == before);
}

TEST_CASE("a crash at any point of a save leaves the old or the new project, complete") {
  const Project oldP = sample(0), newP = sample(1);
  for (const char* point : {"data-written", "manifest-written"}) {
    CAPTURE(point);
    test::TempDir dir;
    saveProject(dir.path(), oldP);
    CHECK_THROWS_AS(saveProject(dir.path(), newP,
                                [&](std::string_view at) {
                                  if (at == point) throw Crash{};
                                }),
                    Crash);
    const Project loaded = loadProject(dir.path());
    if (std::string(point) == "data-written")
      checkEqual(oldP, loaded);
    else
      checkEqual(newP, loaded);
    // The next save cleans up whatever the crash left behind.
    saveProject(dir.path(), newP);
    checkEqual(newP, loadProject(dir.path()));
    CHECK(files(dir.path()).size() == 1 + 2 * 3);  // manifest + (strokes, colour, mask) per exemplar
  }
}

TEST_CASE("an interrupted save stops before its manifest: the project stays as it was") {
  const Project oldP = sample(0), newP = sample(1);
  test::TempDir dir;
  saveProject(dir.path(), oldP);
  CancelToken cancel;
  int exemplarsWritten = 0;
  CHECK_THROWS_AS(saveProject(dir.path(), newP,
                              [&, stop = cancelBeforeManifest(cancel)](std::string_view at) {
                                if (at == "exemplar-written" && ++exemplarsWritten == 1) cancel.cancel();
                                stop(at);
                              }),
                  Cancelled);
  CHECK(exemplarsWritten == 1);  // stopped after the first exemplar's files
  checkEqual(oldP, loadProject(dir.path()));
  saveProject(dir.path(), newP);
  CHECK(files(dir.path()).size() == 1 + 2 * 3);
  // Cancelled after the commit point, the save finishes.
  CancelToken late;
  CHECK_NOTHROW(saveProject(dir.path(), oldP, [&, stop = cancelBeforeManifest(late)](std::string_view at) {
    if (at == "manifest-written") late.cancel();
    stop(at);
  }));
  checkEqual(oldP, loadProject(dir.path()));
}

TEST_CASE("broken project folders are input errors naming the file and key") {
  test::TempDir dir;
  CHECK_THROWS_AS(loadProject(dir.path()), InputError);
  saveProject(dir.path(), sample(0));
  const std::string manifest = fs::readText(manifestPath(dir.path()));
  auto expectError = [&](const std::string& text, const std::string& fileHas) {
    test::writeFile(manifestPath(dir.path()), text);
    try {
      loadProject(dir.path());
      FAIL("accepted: " << text.substr(0, 80));
    } catch (const InputError& e) {
      CHECK_MESSAGE(std::string(e.what()).find(fileHas) != std::string::npos, e.what());
    }
  };
  json::Json j = json::Json::parse(manifest);
  j["plume_project"] = 99;
  expectError(j.dump(), "version 99");
  j = json::Json::parse(manifest);
  j["scen"] = "x";
  expectError(j.dump(), "scen");
  j = json::Json::parse(manifest);
  j["exemplars"][0]["strokes"] = "exemplars/missing.json";
  expectError(j.dump(), "missing.json");
  j = json::Json::parse(manifest);
  j["exemplars"][0]["size"] = {13, 8};
  expectError(j.dump(), "12×8");
  j = json::Json::parse(manifest);
  j["exemplars"][0]["size"] = {1e10, 8};  // once cast to int unchecked
  expectError(j.dump(), "not a whole number of pixels in 1–65536");
  j = json::Json::parse(manifest);
  j["exemplars"][1]["frame"] = j["exemplars"][0]["frame"];
  expectError(j.dump(), "twice");
}

TEST_CASE("relative scene paths are taken from the project folder") {
  Project p;
  p.scene = "../shot/scene.json";
  CHECK(resolvedScene("/data/proj", p) == "/data/shot/scene.json");
  p.scene = "builtin:fire";
  CHECK(resolvedScene("/data/proj", p) == "builtin:fire");
}

TEST_CASE("a save removes only Plume's own unused data files and a killed save's temporaries") {
  test::TempDir dir;
  saveProject(dir.path(), sample(0));
  const auto first = files(dir.path());
  // An artist's files in the project, and a manifest temporary of a save that was killed.
  std::ofstream(dir / "exemplars" / "my_backup_painting.png") << "not really a png";
  std::ofstream(dir / "exemplars" / "notes.txt") << "ideas";
  std::ofstream(dir / ".project.tmp999999999-0.json") << "{";
  saveProject(dir.path(), sample(1));  // new layers: the old ones are no longer named
  const auto after = files(dir.path());
  CHECK(after.count("exemplars/my_backup_painting.png") == 1);
  CHECK(after.count("exemplars/notes.txt") == 1);
  CHECK(after.count(".project.tmp999999999-0.json") == 0);
  int oldKept = 0;
  for (const std::string& f : first)
    if (f.rfind("exemplars/", 0) == 0 && after.count(f)) ++oldKept;
  CHECK(oldKept == 0);  // the first save's data files, unnamed now, were Plume's: removed
  checkEqual(sample(1), loadProject(dir.path()));
}
