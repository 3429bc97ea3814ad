/// Bad VDB input: every case throws InputError whose message names the file, the frame and
/// (where one is involved) the grid, and says what is wrong.
#include <doctest/doctest.h>

#include <fstream>
#include <limits>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/vdb_source.h"
#include "support/test_support.h"
#include "util/error.h"
#include "util/memory_budget.h"
#include "vdb_test_helpers.h"

using namespace plume;
using namespace plume::scene;
using plume::test::scalarGrid;
using plume::test::TempDir;
using plume::test::vectorGrid;

namespace {

/// Runs fn, requires an InputError and returns its full message.
template <typename Fn>
std::string inputErrorOf(Fn&& fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    FAIL("expected InputError, got: " << e.what());
  }
  FAIL("expected InputError, nothing was thrown");
  return {};
}

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

VdbRawGrid unitDensity(const std::string& name = "density",
                       const glm::dmat4& m = glm::scale(glm::dmat4(1.0), glm::dvec3(0.1))) {
  return scalarGrid(
      name, {0, 0, 0}, {2, 2, 2}, [](int, int, int) { return 1.0f; }, m);
}

std::shared_ptr<const VolumeSource> source(const std::string& pattern, VdbSequenceOptions o = {}) {
  o.pattern = pattern;
  return makeVdbSequence(std::move(o));
}

}  // namespace

TEST_CASE("vdb error: NaN/Inf voxels name count, first voxel and world position") {
  TempDir dir("plume-vdb-err");
  const auto file = dir / "nan.vdb";
  const float nan = std::numeric_limits<float>::quiet_NaN();
  writeVdbRaw(file, {scalarGrid("density", {5, 6, 7}, {3, 2, 2}, [&](int x, int y, int z) {
                return (x == 6 && y == 6 && z == 7) || (x == 7 && z == 8) ? nan : 1.0f;
              })});
  const std::string msg = inputErrorOf([&] { source(file.string())->load(9, {}); });
  CHECK(has(msg, file.string()));
  CHECK(has(msg, "frame 9"));
  CHECK(has(msg, "grid 'density'"));
  CHECK(has(msg, "3 non-finite"));
  CHECK(has(msg, "voxel (6, 6, 7)"));
  CHECK(has(msg, "world position (0.6, 0.6, 0.7)"));
}

TEST_CASE("vdb error: NaN in a vector grid is refused too") {
  TempDir dir("plume-vdb-err");
  const auto file = dir / "nanvel.vdb";
  writeVdbRaw(file, {unitDensity(), vectorGrid("velocity", {0, 0, 0}, {2, 2, 2}, [](int x, int, int) {
                       return glm::dvec3(0.0, x == 1 ? std::numeric_limits<double>::infinity() : 0.0, 0.0);
                     })});
  const std::string msg = inputErrorOf([&] { source(file.string())->load(1, {}); });
  CHECK(has(msg, "grid 'velocity'"));
  CHECK(has(msg, "4 non-finite"));
  CHECK(has(msg, "frame 1"));
}

TEST_CASE("vdb error: voxel size or rotation changing between frames names both frames") {
  TempDir dir("plume-vdb-err");
  writeVdbRaw(dir / "s_0001.vdb", {unitDensity()});
  writeVdbRaw(dir / "s_0002.vdb", {unitDensity("density", glm::scale(glm::dmat4(1.0), glm::dvec3(0.2)))});
  writeVdbRaw(dir / "s_0003.vdb",
              {unitDensity("density", glm::rotate(glm::dmat4(1.0), glm::radians(10.0), glm::dvec3(0, 1, 0)) *
                                          glm::scale(glm::dmat4(1.0), glm::dvec3(0.1)))});
  writeVdbRaw(dir / "s_0004.vdb", {unitDensity("density", glm::translate(glm::dmat4(1.0), glm::dvec3(3.0, 0.0, 0.0)) *
                                                              glm::scale(glm::dmat4(1.0), glm::dvec3(0.1)))});
  auto src = source((dir.path() / "s_####.vdb").string());
  src->load(1, {});
  const std::string size = inputErrorOf([&] { src->load(2, {}); });
  CHECK(has(size, "voxel size"));
  CHECK(has(size, "frame 2"));
  CHECK(has(size, "frame 1"));
  CHECK(has(size, "grid 'density'"));
  CHECK(has(size, "s_0002.vdb"));
  const std::string rot = inputErrorOf([&] { src->load(3, {}); });
  CHECK(has(rot, "rotation"));
  CHECK(has(rot, "frame 3"));
  CHECK(has(rot, "frame 1"));
  CHECK_NOTHROW(src->load(4, {}));  // a moving (translated) domain is fine
}

TEST_CASE("vdb error: an explicitly mapped grid that is missing lists the grids present") {
  TempDir dir("plume-vdb-err");
  const auto file = dir / "m.vdb";
  writeVdbRaw(file, {unitDensity(), unitDensity("shadow")});
  VdbSequenceOptions o;
  o.gridMapping = {{"temperature", "heat_K"}};
  const std::string msg = inputErrorOf([&] { source(file.string(), o)->load(5, {}); });
  CHECK(has(msg, file.string()));
  CHECK(has(msg, "frame 5"));
  CHECK(has(msg, "grid 'heat_K'"));
  CHECK(has(msg, "temperature"));
  CHECK(has(msg, "density (float)"));
  CHECK(has(msg, "shadow (float)"));
}

TEST_CASE("vdb error: a requested channel with no grid is refused") {
  TempDir dir("plume-vdb-err");
  const auto file = dir / "c.vdb";
  writeVdbRaw(file, {unitDensity()});
  VdbSequenceOptions o;
  o.channels = {"density", "flame"};
  const std::string msg = inputErrorOf([&] { source(file.string(), o)->load(2, {}); });
  CHECK(has(msg, "'flame'"));
  CHECK(has(msg, "frame 2"));
  CHECK(has(msg, "density (float)"));
}

TEST_CASE("vdb error: vec3 grid where a float channel is expected, and the reverse") {
  TempDir dir("plume-vdb-err");
  const auto file = dir / "t.vdb";
  writeVdbRaw(file, {vectorGrid("vel", {0, 0, 0}, {2, 2, 2}, [](int, int, int) { return glm::dvec3(1.0); }),
                     unitDensity("velocity_mag")});
  VdbSequenceOptions o;
  o.gridMapping = {{"density", "vel"}};
  const std::string a = inputErrorOf([&] { source(file.string(), o)->load(0, {}); });
  CHECK(has(a, "grid 'vel'"));
  CHECK(has(a, "vec3"));
  CHECK(has(a, "float"));
  CHECK(has(a, "density"));
  CHECK(has(a, "frame 0"));
  VdbSequenceOptions r;
  r.gridMapping = {{"velocity", "velocity_mag"}};
  const std::string b = inputErrorOf([&] { source(file.string(), r)->load(0, {}); });
  CHECK(has(b, "grid 'velocity_mag'"));
  CHECK(has(b, "type float"));
  CHECK(has(b, "vec3 grid"));
  // An aliased grid of the wrong type is refused the same way.
  TempDir dir2("plume-vdb-err");
  writeVdbRaw(dir2 / "a.vdb",
              {vectorGrid("density", {0, 0, 0}, {1, 1, 1}, [](int, int, int) { return glm::dvec3(1.0); })});
  CHECK(has(inputErrorOf([&] { source((dir2 / "a.vdb").string())->load(0, {}); }), "grid 'density'"));
}

TEST_CASE("vdb error: nonexistent file and not-a-VDB file name the file") {
  TempDir dir("plume-vdb-err");
  const std::string missing = inputErrorOf([&] { source((dir.path() / "nope_####.vdb").string())->load(3, {}); });
  CHECK(has(missing, "nope_0003.vdb"));
  CHECK(has(missing, "does not exist"));
  CHECK(has(missing, "frame 3"));
  test::writeFile(dir / "text.vdb", "this is not a volume\n");
  const std::string text = inputErrorOf([&] { source((dir / "text.vdb").string())->load(0, {}); });
  CHECK(has(text, "text.vdb"));
  CHECK(has(text, "not a VDB file"));
  CHECK(has(inputErrorOf([&] { source((dir / "text.vdb").string())->inspect(0, {}); }), "not a VDB file"));
  test::writeFile(dir / "trunc.vdb", std::string("\x20\x42\x44\x56\x00\x00\x00\x00", 8));
  const std::string truncated = inputErrorOf([&] { source((dir / "trunc.vdb").string())->load(0, {}); });
  CHECK(has(truncated, "trunc.vdb"));
  CHECK(has(truncated, "truncated"));
  CHECK(truncated.size() < 600);  // OpenVDB's own text can carry kilobytes of padding
  CHECK(has(inputErrorOf([&] { source((dir.path() / "none_####.vdb").string())->channels(); }), "no file matches"));
}

TEST_CASE("vdb error: non-linear (frustum) transforms are refused with a clear message") {
  TempDir dir("plume-vdb-err");
  const auto file = dir / "frustum.vdb";
  VdbRawGrid g = unitDensity();
  g.frustum = true;
  writeVdbRaw(file, {g});
  const std::string msg = inputErrorOf([&] { source(file.string())->load(0, {}); });
  CHECK(has(msg, "non-linear"));
  CHECK(has(msg, "grid 'density'"));
  CHECK(has(msg, "frustum.vdb"));
  CHECK_NOTHROW(source(file.string())->inspect(0, {}));
}

TEST_CASE("vdb error: bad options") {
  VdbSequenceOptions o;
  CHECK_THROWS_AS(makeVdbSequence(o), InputError);
  o.pattern = "x.vdb";
  o.velocityLayout = "diagonal";
  CHECK_THROWS_WITH_AS(makeVdbSequence(o), doctest::Contains("diagonal"), InputError);
}

TEST_CASE("vdb error: a frame without a density grid is refused, not computed as empty") {
  TempDir dir("plume-vdb-err");
  const auto file = dir / "renamed.vdb";
  writeVdbRaw(file, {unitDensity("dens_renamed"), unitDensity("heat")});
  const std::string msg = inputErrorOf([&] { source(file.string())->load(4, {}); });
  CHECK(has(msg, file.string()));
  CHECK(has(msg, "frame 4"));
  CHECK(has(msg, "no density grid"));
  CHECK(has(msg, "dens_renamed (float)"));
  // Mapped, it loads; asked for other channels only, density is not needed.
  VdbSequenceOptions mapped;
  mapped.gridMapping = {{"density", "dens_renamed"}};
  CHECK(source(file.string(), mapped)->load(4, {}).find("density"));
  VdbSequenceOptions heatOnly;
  heatOnly.channels = {"temperature"};
  CHECK(source(file.string(), heatOnly)->load(4, {}).find("temperature"));
}

TEST_CASE("vdb error: a real VDB cut short says truncated or corrupt, in a short message") {
  TempDir dir("plume-vdb-err");
  const auto whole = dir / "whole.vdb";
  writeVdbRaw(whole, {scalarGrid("density", {0, 0, 0}, {24, 24, 24}, [](int x, int y, int z) {
                return 0.01f * float(x + 2 * y + 3 * z);
              })});
  std::ifstream in(whole, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const std::size_t keep : {bytes.size() / 4, bytes.size() / 2, bytes.size() - 16}) {
    test::writeFile(dir / "cut.vdb", bytes.substr(0, keep));
    const std::string msg = inputErrorOf([&] { source((dir / "cut.vdb").string())->load(0, {}); });
    CAPTURE(keep);
    CHECK(has(msg, "cut.vdb"));
    CHECK(has(msg, "truncated"));
    CHECK(msg.size() < 600);
  }
}

TEST_CASE("vdb error: a frame whose active box would exceed the memory budget is refused before allocating") {
  TempDir dir("plume-vdb-err");
  const auto file = dir / "stray.vdb";
  // Two active voxels at opposite corners of a 64³ box (the rest inactive): densified, 2 MiB.
  VdbRawGrid g = scalarGrid("density", {0, 0, 0}, {64, 64, 64}, [](int x, int y, int z) {
    return (x == 0 && y == 0 && z == 0) || (x == 63 && y == 63 && z == 63) ? 1.0f : 0.0f;
  });
  g.activateBackground = false;
  writeVdbRaw(file, {g});
  memory::setBudget(1 << 20);  // 1 MiB
  const std::string msg = inputErrorOf([&] { source(file.string())->load(7, {}); });
  memory::setBudget(0);  // the default again
  CHECK(has(msg, file.string()));
  CHECK(has(msg, "frame 7"));
  CHECK(has(msg, "grid 'density'"));
  CHECK(has(msg, "64×64×64"));
  CHECK(has(msg, "2 MiB"));
  CHECK(has(msg, "memory budget of 1 MiB"));
  CHECK(source(file.string())->load(7, {}).find("density"));  // within the default budget it loads
}

TEST_CASE("memory sizes parse as the option takes them") {
  CHECK(memory::parseSize("2G") == 2ull << 30);
  CHECK(memory::parseSize("512M") == 512ull << 20);
  CHECK(memory::parseSize("1.5GiB") == 3ull << 29);
  CHECK(memory::parseSize("100000") == 100000);
  CHECK_THROWS_AS(memory::parseSize("lots"), UsageError);
  CHECK_THROWS_AS(memory::parseSize("0"), UsageError);
  CHECK(memory::formatBytes(3ull << 29) == "1.5 GiB");
}

TEST_CASE("what long-lived caches hold counts against the memory budget while they hold it") {
  memory::setBudget(std::uint64_t(10) << 20);  // 10 MiB
  {
    memory::Account cache;
    cache.set(std::uint64_t(8) << 20);
    CHECK(memory::held() >= std::uint64_t(8) << 20);
    CHECK_THROWS_WITH_AS(memory::require(std::uint64_t(4) << 20, "a grid", {.file = "f.vdb"}),
                         doctest::Contains("of which loaded frames and undo steps hold 8 MiB"), InputError);
    memory::Account moved = std::move(cache);  // the bytes go with the cache
    CHECK(moved.bytes() == std::uint64_t(8) << 20);
    moved.set(std::uint64_t(1) << 20);
    CHECK_NOTHROW(memory::require(std::uint64_t(4) << 20, "a grid", {}));
    CHECK(memory::share(0.25, std::uint64_t(1) << 30) == std::uint64_t(10) << 18);
  }
  CHECK(memory::held() == 0);
  memory::setBudget(0);
}

TEST_CASE("vdb error: fuzz finding — a damaged compressed chunk in the topology is an input error (OpenVDB leaks its node)") {
  // tests/fuzz/corpus/vdb/leak_openvdb_readtopology.vdb: its sizes are right, but a chunk of an
  // internal node's values does not decompress; OpenVDB would throw and leak the node it was
  // reading. The structural check decodes the topology's chunks, so OpenVDB never sees it — for
  // loading as for `info`, though the damaged grid ('shadow') maps to no channel.
  const std::filesystem::path file = PLUME_SOURCE_DIR "/tests/fuzz/corpus/vdb/leak_openvdb_readtopology.vdb";
  for (const bool load : {true, false}) {
    CAPTURE(load);
    const std::string msg = inputErrorOf([&] {
      if (load)
        (void)source(file.string())->load(1, {});
      else
        (void)source(file.string())->inspect(1, {});
    });
    CHECK(has(msg, "shadow"));
    CHECK(has(msg, "does not decode"));
    CHECK(has(msg, "truncated or corrupt"));
    CHECK(has(msg, "leak_openvdb_readtopology.vdb"));
  }
}

TEST_CASE("vdb error: fuzz finding — a singular grid transform is an input error, not OpenVDB's ArithmeticError") {
  // tests/fuzz/corpus/vdb/finding-singular-transform.vdb: a damaged scale map whose affine map
  // OpenVDB refuses to build ("nearly singular matrix").
  const std::filesystem::path file = PLUME_SOURCE_DIR "/tests/fuzz/corpus/vdb/finding-singular-transform.vdb";
  const std::string msg = inputErrorOf([&] { source(file.string())->inspect(1, {}); });
  CHECK(has(msg, "transform"));
  CHECK(has(msg, "finding-singular-transform.vdb"));
}
