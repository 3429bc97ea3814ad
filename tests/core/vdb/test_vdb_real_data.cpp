/// Real Mantaflow caches from ../shared/data: inspect() ranges against Debian's python3-openvdb
/// (scripts/vdb_minmax.py), and loading with staggered velocity. Skipped with a message when
/// ../shared is absent or /usr/bin/python3 has no OpenVDB binding (a failure under CI=true).
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "scene/vdb_source.h"
#include "support/test_support.h"
#include "util/fs.h"

using namespace plume;
using namespace plume::scene;

namespace {

constexpr const char* kPython = "/usr/bin/python3";

bool pythonHasOpenVdb() {
  const std::string cmd =
      fmt::format("{0} -c 'import openvdb' >/dev/null 2>&1 || {0} -c 'import pyopenvdb' >/dev/null 2>&1", kPython);
  return std::system(cmd.c_str()) == 0;
}

bool ciRequiresEverything() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

/// Runs scripts/vdb_minmax.py on a file; returns its JSON (or throws on failure).
nlohmann::json pythonMinMax(const std::filesystem::path& file) {
  const std::string cmd = fmt::format("{} '{}/scripts/vdb_minmax.py' '{}'", kPython, PLUME_SOURCE_DIR, file.string());
  FILE* pipe = ::popen(cmd.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  const int status = ::pclose(pipe);
  REQUIRE_MESSAGE(status == 0, "vdb_minmax.py failed on " << file);
  return nlohmann::json::parse(out);
}

bool closeRel(double a, double b, double rel = 1e-6) {
  return std::abs(a - b) <= rel * std::max({std::abs(a), std::abs(b), 1e-30});
}

/// Compares inspect() of frame 12 with python's per-grid ranges; returns a summary line per grid.
/// `fogStorage` is expected for fog volumes, `otherStorage` for other classes (OpenVDB leaves
/// ZIP off fog volumes, so a ZIP cache reads "active-mask" there).
std::string compareScene(const std::string& scene, const std::string& fogStorage, const std::string& otherStorage) {
  auto dir = test::sharedScene(scene);
  if (!dir) return {};
  const auto file = *dir / "vdb" / fmt::format("{}_{:04d}.vdb", scene, 12);
  VdbSequenceOptions o;
  o.pattern = (*dir / "vdb" / fmt::format("{}_####.vdb", scene)).string();
  const auto infos = makeVdbSequence(o)->inspect(12, {});
  const nlohmann::json py = pythonMinMax(file);
  CHECK(infos.size() == py.size());
  std::string summary;
  for (const GridInfo& g : infos) {
    INFO(scene << " grid " << g.name);
    REQUIRE(py.contains(g.name));
    const nlohmann::json& p = py[g.name];
    CHECK(g.activeVoxels == p["active"].get<std::int64_t>());
    CHECK(g.nonFinite == 0);
    CHECK(g.storage == (g.gridClass == "fog volume" ? fogStorage : otherStorage));
    if (g.type == "float") {
      CHECK(p["type"] == "float");
      CHECK(closeRel(g.min, p["min"].get<double>()));
      CHECK(closeRel(g.max, p["max"].get<double>()));
      summary += fmt::format("  {} {}: [{:.9g}, {:.9g}] ours [{:.9g}, {:.9g}], {} active, {}\n", scene, g.name,
                             p["min"].get<double>(), p["max"].get<double>(), g.min, g.max, g.activeVoxels, g.storage);
    } else {
      REQUIRE(g.type == "vec3");
      CHECK(p["type"] == "vec3s");
      // evalMinMax on a vec3 grid keeps a value only when it is smaller (larger) in every
      // component, so its pair lies inside the per-component extremes; those and the length
      // extremes python computes by iteration match ours exactly.
      for (int c = 0; c < 3; ++c) {
        CHECK(p["min"][c].get<double>() >= g.minVec[c]);
        CHECK(p["max"][c].get<double>() <= g.maxVec[c]);
        CHECK(closeRel(g.minVec[c], p["component_min"][c].get<double>()));
        CHECK(closeRel(g.maxVec[c], p["component_max"][c].get<double>()));
      }
      CHECK(closeRel(g.min, p["length_min"].get<double>()));
      CHECK(closeRel(g.max, p["length_max"].get<double>()));
      summary += fmt::format(
          "  {} {} ({}): evalMinMax ({:.6g}, {:.6g}, {:.6g})..({:.6g}, {:.6g}, {:.6g}); components "
          "({:.6g}, {:.6g}, {:.6g})..({:.6g}, {:.6g}, {:.6g}); |v| [{:.6g}, {:.6g}]; {} active, {}\n",
          scene, g.name, g.gridClass, p["min"][0].get<double>(), p["min"][1].get<double>(), p["min"][2].get<double>(),
          p["max"][0].get<double>(), p["max"][1].get<double>(), p["max"][2].get<double>(), g.minVec.x, g.minVec.y,
          g.minVec.z, g.maxVec.x, g.maxVec.y, g.maxVec.z, g.min, g.max, g.activeVoxels, g.storage);
    }
  }
  return summary;
}

bool skipUnlessReady() {
  if (!test::sharedScene("offset_plume") || !test::sharedScene("small_fire")) {
    MESSAGE("SKIP: ../shared/data is absent; real-data VDB test skipped");
    return true;
  }
  if (!pythonHasOpenVdb()) {
    if (ciRequiresEverything()) {
      FAIL_CHECK("CI=true but /usr/bin/python3 cannot import openvdb/pyopenvdb (apt-get install python3-openvdb)");
    } else {
      MESSAGE("SKIP: /usr/bin/python3 cannot import openvdb or pyopenvdb (python3-openvdb); test skipped");
    }
    return true;
  }
  return false;
}

}  // namespace

TEST_CASE("vdb real data: inspect ranges match python3-openvdb evalMinMax (frame 12)") {
  if (skipUnlessReady()) return;
  std::string summary = compareScene("offset_plume", "half, blosc", "half, blosc");
  summary += compareScene("small_fire", "full, active-mask", "full, zip");
  MESSAGE("per-grid ranges (python vs Plume):\n" << summary);
}

TEST_CASE("vdb real data: frame 12 loads with cell-centred velocity and the domain translation") {
  for (const char* scene : {"offset_plume", "small_fire"}) {
    auto dir = test::sharedScene(scene);
    if (!dir) {
      MESSAGE("SKIP: ../shared/data is absent; real-data VDB load skipped");
      return;
    }
    const nlohmann::json doc = nlohmann::json::parse(fs::readText(*dir / "scene.json"));
    const nlohmann::json& domain = doc["domain"];
    const auto shift = domain["vdb_world_to_blender_world_translation"].get<std::vector<double>>();
    const auto bboxMin = domain["bbox_min"].get<std::vector<double>>();
    const auto bboxMax = domain["bbox_max"].get<std::vector<double>>();
    VdbSequenceOptions o;
    o.pattern = (*dir / "vdb" / fmt::format("{}_####.vdb", scene)).string();
    o.worldFromFile = glm::translate(glm::dmat4(1.0), glm::dvec3(shift[0], shift[1], shift[2]));
    auto src = makeVdbSequence(o);
    const VolumeFrame fr = src->load(12, {});
    const auto infos = src->inspect(12, {});
    REQUIRE(fr.find("density"));
    REQUIRE(fr.velocity);
    const DenseGrid& d = *fr.find("density");
    CHECK(d.voxelSize().x == doctest::Approx(0.0625));
    CHECK_FALSE(fr.find("shadow"));
    for (const GridInfo& g : infos) {
      if (g.name == "density") {
        CHECK(d.dims() == g.indexMax - g.indexMin + 1);
        CHECK(d.range().max == g.max);
        // Mantaflow cell ijk is centred at bbox_min + (ijk + 0.5) · voxel size in Blender world.
        const glm::dvec4 c0 = d.indexToWorld() * glm::dvec4(0.0, 0.0, 0.0, 1.0);
        for (int a = 0; a < 3; ++a) CHECK(c0[a] == doctest::Approx(bboxMin[a] + (g.indexMin[a] + 0.5) * 0.0625));
      }
      if (g.name == "shadow") {  // Blender's viewport shadow covers the whole domain
        for (int a = 0; a < 3; ++a) {
          CHECK(g.worldBounds.lo[a] == doctest::Approx(bboxMin[a]));
          CHECK(g.worldBounds.hi[a] == doctest::Approx(bboxMax[a]));
        }
      }
      if (g.name == "velocity") {
        CHECK(g.gridClass == "staggered");
        CHECK(fr.velocity->dims() == g.indexMax - g.indexMin + 1);
        CHECK(fr.velocity->x.range().nonFinite == 0);
      }
    }
    CHECK(src->channels() ==
          std::vector<std::string>{"color_b", "color_g", "color_r", "density", "flame", "temperature", "velocity"});
  }
}
