/// The structural pre-check of VDB files (checkVdbStructure): every real file passes, files
/// written here pass in every compression, and damaged copies (a flipped count, string length,
/// offset or chunk size, a cut) fail fast with InputError saying what is wrong and where.
#include <doctest/doctest.h>

#include <cstring>
#include <fstream>
#include <iterator>

#include <fmt/format.h>

#include "scene/vdb_source.h"
#include "scene/vdb_structure.h"
#include "support/test_support.h"
#include "util/error.h"
#include "vdb_test_helpers.h"

using namespace plume;
using namespace plume::scene;
using plume::test::scalarGrid;
using plume::test::TempDir;
using plume::test::vectorGrid;

namespace {

std::string readBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

template <typename T>
T get(const std::string& bytes, std::size_t at) {
  T v{};
  std::memcpy(&v, bytes.data() + at, sizeof v);
  return v;
}

template <typename T>
void put(std::string& bytes, std::size_t at, T v) {
  std::memcpy(bytes.data() + at, &v, sizeof v);
}

/// Where the fields of a file's first grid lie (the files written here have no file metadata).
struct FirstGrid {
  std::size_t metaCountAt = 57, gridCountAt = 61, nameAt = 65, offsetsAt = 0;
  std::size_t gridPos = 0, blockPos = 0, endPos = 0;
};

FirstGrid firstGrid(const std::string& bytes) {
  FirstGrid g;
  REQUIRE(get<std::uint32_t>(bytes, g.metaCountAt) == 0);
  std::size_t at = g.nameAt;
  for (int s = 0; s < 3; ++s) at += 4 + get<std::uint32_t>(bytes, at);  // name, type, instance parent
  g.offsetsAt = at;
  g.gridPos = std::size_t(get<std::int64_t>(bytes, at));
  g.blockPos = std::size_t(get<std::int64_t>(bytes, at + 8));
  g.endPos = std::size_t(get<std::int64_t>(bytes, at + 16));
  return g;
}

/// Runs the check on `bytes` written to `file`; returns the InputError's message ("" when it
/// passes). (How fast it is, scripts/corrupt-run.sh measures: no timed assertions in tests.)
std::string checkBytes(const std::filesystem::path& file, const std::string& bytes) {
  test::writeFile(file, bytes);
  std::string msg;
  try {
    checkVdbStructure(file);
  } catch (const InputError& e) {
    msg = e.what();
  }
  return msg;
}

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

/// One 8³ leaf of varying values at the origin: its buffers are the leaf's value mask, the
/// node metadata byte and the chunk size, at block offset + 65.
VdbRawGrid oneLeaf(bool half) {
  VdbRawGrid g = scalarGrid("density", {0, 0, 0}, {8, 8, 8},
                            [](int x, int y, int z) { return 0.25f + 0.01f * float(x + 9 * y + 81 * z); });
  g.half = half;
  return g;
}

}  // namespace

TEST_CASE("vdb structure: every shared VDB file passes") {
  int files = 0;
  for (const char* scene : {"offset_plume", "shelf_plume", "small_fire", "two_colours"}) {
    const auto dir = test::sharedScene(scene);
    if (!dir) {
      MESSAGE("SKIP: ../shared/data is absent; shared VDB files not checked");
      return;
    }
    for (const auto& entry : std::filesystem::directory_iterator(*dir / "vdb")) {
      if (entry.path().extension() != ".vdb") continue;
      CAPTURE(entry.path());
      CHECK_NOTHROW(checkVdbStructure(entry.path()));
      ++files;
    }
  }
  CHECK(files >= 96);
}

TEST_CASE("vdb structure: files written here pass in every compression and precision") {
  TempDir dir("plume-vdb-structure");
  VdbRawGrid sparse = scalarGrid("temperature", {-20, 3, 5}, {30, 17, 9}, [](int x, int y, int z) {
    return (x + y + z) % 3 == 0 ? 0.0f : 300.0f + float(x * y - z);
  });
  sparse.activateBackground = false;  // inactive voxels: node metadata with masks and inactive values
  const VdbRawGrid velocity = vectorGrid(
      "velocity", {-9, -9, 0}, {12, 10, 11}, [](int x, int y, int z) { return glm::dvec3(x, -y, 0.5 * z); },
      "staggered");
  VdbRawGrid frustum = oneLeaf(false);
  frustum.name = "frustum";
  frustum.frustum = true;
  const VdbRawGrid empty = scalarGrid("empty", {0, 0, 0}, {0, 0, 0}, [](int, int, int) { return 0.0f; });
  for (const VdbCompression c : {VdbCompression::None, VdbCompression::Zip, VdbCompression::Blosc})
    for (const bool half : {false, true}) {
      std::vector<VdbRawGrid> grids = {oneLeaf(half), sparse, velocity, frustum, empty};
      for (VdbRawGrid& g : grids) g.half = half;
      const auto file = dir / fmt::format("c{}_h{}.vdb", int(c), half);
      writeVdbRaw(file, grids, c);
      CAPTURE(file);
      CHECK_NOTHROW(checkVdbStructure(file));
    }
  VolumeFrame frame;
  frame.scalars["density"] = DenseGrid({5, 4, 3}, glm::dmat4(1.0));
  frame.scalars["density"].data()[7] = 2.0f;
  writeVdbFrame(dir / "frame.vdb", frame, true);
  CHECK_NOTHROW(checkVdbStructure(dir / "frame.vdb"));
}

TEST_CASE("vdb structure: a streamed file (no grid offsets) is walked grid after grid") {
  TempDir dir("plume-vdb-structure");
  writeVdbRaw(dir / "offsets.vdb", {oneLeaf(true)});
  std::string bytes = readBytes(dir / "offsets.vdb");
  const FirstGrid g = firstGrid(bytes);
  bytes[20] = 0;  // has-grid-offsets
  for (int i = 0; i < 3; ++i) put<std::int64_t>(bytes, g.offsetsAt + 8 * i, 0);
  CHECK(checkBytes(dir / "streamed.vdb", bytes).empty());
  // There a grid's end is where its buffers end: a cut is found in them.
  const std::string cut = checkBytes(dir / "cut.vdb", bytes.substr(0, g.blockPos + 100));
  CHECK(has(cut, "only"));
  CHECK(has(cut, "left before the end of the file"));
}

TEST_CASE("vdb structure: damaged counts, lengths and offsets fail fast, saying what and where") {
  TempDir dir("plume-vdb-structure");
  const auto good = dir / "good.vdb";
  writeVdbRaw(good, {oneLeaf(true)});
  const std::string bytes = readBytes(good);
  const FirstGrid g = firstGrid(bytes);
  auto damaged = [&](auto edit) {
    std::string b = bytes;
    edit(b);
    return checkBytes(dir / "damaged.vdb", b);
  };
  CHECK(checkBytes(dir / "copy.vdb", bytes).empty());

  const std::string fileMeta = damaged([&](std::string& b) { b[g.metaCountAt + 3] ^= 0x40; });
  CHECK(has(fileMeta, "the VDB file is truncated or corrupt: the file metadata claims 1073741824 entries"));
  CHECK(has(fileMeta, fmt::format("(at byte {})", g.metaCountAt)));
  CHECK(has(fileMeta, "damaged.vdb"));

  const std::string gridMeta = damaged([&](std::string& b) { b[g.gridPos + 4 + 2] ^= 0x10; });
  CHECK(has(gridMeta, "the grid metadata claims"));
  CHECK(has(gridMeta, "grid 'density'"));

  const std::string name = damaged([&](std::string& b) { b[g.nameAt + 3] ^= 0x20; });
  CHECK(has(name, fmt::format("the name of grid 0 claims {} bytes", 0x20000000 + 7)));
  const std::string metaName = damaged([&](std::string& b) { b[g.gridPos + 8 + 3] ^= 0x01; });
  CHECK(has(metaName, "the name of entry 0 of the grid metadata claims"));

  const std::string end = damaged([&](std::string& b) { b[g.offsetsAt + 16 + 5] ^= 0x08; });
  CHECK(has(end, "past the end of the"));
  CHECK(has(end, "grid 'density'"));

  // The half-float flag: its value size, and its name (OpenVDB decides half by it, not the type).
  const std::size_t flagName = bytes.find("is_saved_as_half_float");
  REQUIRE(flagName != std::string::npos);
  const std::size_t flagSize = flagName + 22 + 4 + 4;  // after the name, the type name "bool"
  const std::string size = damaged([&](std::string& b) { b[flagSize] ^= 0x04; });
  CHECK(has(size, "metadata 'is_saved_as_half_float' has a 5-byte value where type bool takes 1"));
  const std::string flag = damaged([&](std::string& b) { b[flagName + 12] ^= 0x10; });
  CHECK(has(flag, "the grid type says half floats but its metadata has no 'is_saved_as_half_float'"));
}

TEST_CASE("vdb structure: damaged leaf buffers fail before OpenVDB reads them") {
  TempDir dir("plume-vdb-structure");
  writeVdbRaw(dir / "good.vdb", {oneLeaf(true)}, VdbCompression::Blosc);
  const std::string bytes = readBytes(dir / "good.vdb");
  const FirstGrid g = firstGrid(bytes);
  const std::size_t chunkAt = g.blockPos + 64 + 1;  // after the leaf's value mask and metadata byte
  REQUIRE(get<std::int64_t>(bytes, chunkAt) > 0);

  std::string raw = bytes;
  put<std::int64_t>(raw, chunkAt, -513199251287703552);
  const std::string msg = checkBytes(dir / "raw.vdb", raw);
  CHECK(has(msg, fmt::format("grid 'density': the VDB file is truncated or corrupt: a leaf buffer's chunk claims "
                             "513199251287703552 bytes where 1024 are expected (at byte {})",
                             chunkAt)));

  std::string huge = bytes;
  put<std::int64_t>(huge, chunkAt, std::int64_t(1) << 62);
  CHECK(has(checkBytes(dir / "huge.vdb", huge), "a leaf buffer's chunk claims 4611686018427387904 compressed bytes"));

  const std::string cut = checkBytes(dir / "cut.vdb", bytes.substr(0, g.blockPos + 100));
  CHECK(has(cut, "the VDB file is truncated or corrupt: the grid ends at byte"));

  // Through the VDB source: a clean InputError naming file, frame and grid, not a crash.
  VdbSequenceOptions o;
  o.pattern = (dir / "raw.vdb").string();
  CHECK_THROWS_WITH_AS(makeVdbSequence(o)->load(3, {}),
                       doctest::Contains("frame 3, grid 'density': the VDB file is truncated or corrupt"), InputError);
}

TEST_CASE("vdb structure: not a VDB file, and any one flipped bit or cut, give InputError or pass") {
  TempDir dir("plume-vdb-structure");
  CHECK(has(checkBytes(dir / "empty.vdb", ""), "not a VDB file"));
  CHECK(has(checkBytes(dir / "text.vdb", "this is not a volume\n"), "not a VDB file"));
  writeVdbRaw(dir / "small.vdb",
              {oneLeaf(false),
               vectorGrid("velocity", {0, 0, 0}, {3, 2, 2}, [](int x, int, int) { return glm::dvec3(x, 1, 2); })},
              VdbCompression::Zip);
  const std::string bytes = readBytes(dir / "small.vdb");
  int refused = 0, checked = 0;
  for (std::size_t i = 0; i < bytes.size(); i += 41, ++checked) {
    std::string b = bytes;
    b[i] ^= char(1 << (i % 8));
    if (!checkBytes(dir / "flip.vdb", b).empty()) ++refused;
    if (!checkBytes(dir / "cut.vdb", bytes.substr(0, i)).empty()) ++refused;
  }
  MESSAGE(refused << " of " << 2 * checked << " damaged copies refused");
  CHECK(refused > checked);  // every cut, and many flips
}
