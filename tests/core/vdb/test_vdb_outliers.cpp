/// Active voxels far from the medium (a flipped bit, a solver's stray particle): loading densifies
/// the box of the medium only and names what it left out, or keeps or refuses them as the
/// scene's "outliers" setting says (OutlierOptions).
#include <doctest/doctest.h>

#include "scene/vdb_source.h"
#include "support/test_support.h"
#include "util/error.h"
#include "vdb_test_helpers.h"

using namespace plume;
using namespace plume::scene;
using plume::test::scalarGrid;
using plume::test::TempDir;
using plume::test::WarningCapture;

namespace {

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

/// A 32³ medium at the origin, plus the voxels `extra` says are active (value 1).
std::filesystem::path writeMedium(const TempDir& dir, glm::ivec3 dims, const std::function<bool(int, int, int)>& extra) {
  const auto file = dir / "medium.vdb";
  VdbRawGrid g = scalarGrid("density", {0, 0, 0}, dims, [&](int x, int y, int z) {
    return (x < 32 && y < 32 && z < 32) || extra(x, y, z) ? 1.0f : 0.0f;
  });
  g.activateBackground = false;
  writeVdbRaw(file, {g});
  return file;
}

std::shared_ptr<const VolumeSource> source(const std::filesystem::path& file, OutlierOptions::Policy policy) {
  VdbSequenceOptions o;
  o.pattern = file.string();
  o.outliers.policy = policy;
  return makeVdbSequence(o);
}

}  // namespace

TEST_CASE("vdb outliers: a stray voxel 300 voxels from the medium is left out, named in a warning") {
  TempDir dir("plume-vdb-outliers");
  const auto file = writeMedium(dir, {331, 32, 32}, [](int x, int y, int z) { return x == 330 && y == 16 && z == 16; });

  WarningCapture warnings;
  const VolumeFrame clipped = source(file, OutlierOptions::Policy::Clip)->load(3, {});
  REQUIRE(clipped.find("density"));
  CHECK(clipped.find("density")->dims() == glm::ivec3(32, 32, 32));
  CHECK(clipped.find("density")->at(31, 31, 31) == 1.0f);
  const std::string w = warnings.all();
  CHECK(has(w, file.string()));
  CHECK(has(w, "grid 'density'"));
  CHECK(has(w, "1 of its 32769 active voxels lie far from the medium"));
  CHECK(has(w, "index (330, 16, 16) to (330, 16, 16)"));
  CHECK(has(w, "\"keep\""));

  const VolumeFrame kept = source(file, OutlierOptions::Policy::Keep)->load(3, {});
  CHECK(kept.find("density")->dims() == glm::ivec3(331, 32, 32));
  CHECK(kept.find("density")->at(330, 16, 16) == 1.0f);

  std::string refused;
  try {
    source(file, OutlierOptions::Policy::Error)->load(3, {});
  } catch (const InputError& e) {
    refused = e.what();
  }
  CHECK(has(refused, "frame 3"));
  CHECK(has(refused, "lie far from the medium"));
  CHECK(has(refused, "refused"));

  const auto info = source(file, OutlierOptions::Policy::Clip)->inspect(3, {});
  REQUIRE(info.size() == 1);
  CHECK(info[0].outlierVoxels == 1);
  CHECK(info[0].indexMax == glm::ivec3(31, 31, 31));
}

TEST_CASE("vdb outliers: a stray voxel a million voxels away (once std::bad_alloc) is left out too") {
  TempDir dir("plume-vdb-outliers");
  const auto file = dir / "far.vdb";
  VdbRawGrid g = scalarGrid("density", {0, 0, 0}, {32, 32, 32}, [](int, int, int) { return 1.0f; });
  g.voxels.push_back({{1000000, 16, 16}, 1.0f});
  writeVdbRaw(file, {g});
  WarningCapture warnings;
  CHECK(source(file, OutlierOptions::Policy::Clip)->load(0, {}).find("density")->dims() == glm::ivec3(32, 32, 32));
  CHECK(has(warnings.all(), "index (1000000, 16, 16)"));
}

TEST_CASE("vdb outliers: two puffs far apart are both the medium; small groups near a sparse medium are kept") {
  TempDir dir("plume-vdb-outliers");
  SUBCASE("two puffs of equal size 600 voxels apart") {
    const auto file = writeMedium(dir, {664, 32, 32}, [](int x, int, int) { return x >= 632; });
    WarningCapture warnings;
    CHECK(source(file, OutlierOptions::Policy::Clip)->load(0, {}).find("density")->dims() == glm::ivec3(664, 32, 32));
    CHECK(warnings.count() == 0);
  }
  SUBCASE("a thin diagonal filament: a voxel 12 beyond its box is kept, one 170 beyond is left out") {
    const auto file = dir / "filament.vdb";
    VdbRawGrid g = scalarGrid("density", {0, 0, 0}, {301, 128, 128}, [](int x, int y, int z) {
      const bool filament = x == y && y == z && x < 128;
      return filament || (x == 140 && y == 0 && z == 0) || (x == 300 && y == 0 && z == 0) ? 1.0f : 0.0f;
    });
    g.activateBackground = false;
    writeVdbRaw(file, {g});
    WarningCapture warnings;
    const VolumeFrame f = source(file, OutlierOptions::Policy::Clip)->load(0, {});
    CHECK(f.find("density")->dims() == glm::ivec3(141, 128, 128));
    CHECK(has(warnings.all(), "1 of its 130 active voxels lie far from the medium, in 1 group"));
    CHECK(has(warnings.all(), "index (300, 0, 0)"));
  }
}

TEST_CASE("vdb outliers: an active tile away from the leaves (one flipped bit in a node's mask) does not outweigh the medium") {
  TempDir dir("plume-vdb-outliers");
  const auto file = dir / "tile.vdb";
  VdbRawGrid g = scalarGrid("density", {0, 0, 0}, {32, 32, 32}, [](int x, int y, int z) { return 0.01f * float(x + y + z); });
  g.tiles.push_back({{1024, 0, 0}, 2, 0.5f});  // 128³ active voxels, 64 times the medium's
  writeVdbRaw(file, {g});
  WarningCapture warnings;
  const VolumeFrame f = source(file, OutlierOptions::Policy::Clip)->load(0, {});
  CHECK(f.find("density")->dims() == glm::ivec3(32, 32, 32));
  CHECK(has(warnings.all(), "2097152 of its 2129920 active voxels lie far from the medium"));
  CHECK(has(warnings.all(), "index (1024, 0, 0) to (1151, 127, 127)"));
}

TEST_CASE("vdb: values 10¹² times beyond the rest of a grid (a flipped exponent bit) are named in a warning") {
  TempDir dir("plume-vdb-outliers");
  const auto file = dir / "garbled.vdb";
  writeVdbRaw(file, {scalarGrid("density", {0, 0, 0}, {16, 16, 16}, [](int x, int y, int z) {
                return x == 3 && y == 4 && z == 5 ? 3.3e38f : 0.1f + 0.01f * float(x);
              })});
  WarningCapture warnings;
  const VolumeFrame f = source(file, OutlierOptions::Policy::Clip)->load(2, {});
  CHECK(f.find("density"));
  CHECK(has(warnings.all(), "frame 2"));
  CHECK(has(warnings.all(), "1 value(s) lie 10¹² times or more beyond the rest"));
  // An undamaged grid spanning a wide but real range (10⁻⁶ to 1) says nothing.
  writeVdbRaw(file, {scalarGrid("density", {0, 0, 0}, {16, 16, 16}, [](int x, int, int) {
                return float(std::pow(10.0, -0.4 * x));
              })});
  WarningCapture quiet;
  CHECK(source(file, OutlierOptions::Policy::Clip)->load(2, {}).find("density"));
  CHECK(quiet.count() == 0);
}
