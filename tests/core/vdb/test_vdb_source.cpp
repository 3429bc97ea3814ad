/// VDB sequences on small synthetic files written in a TempDir: frame patterns, aliases and
/// explicit mappings, half/BLOSC and float/ZIP storage, staggered velocity, affine transforms,
/// units, non-finite policies, empty grids, export round trip.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <thread>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/vdb_source.h"
#include "support/test_support.h"
#include "util/error.h"
#include "vdb_test_helpers.h"

using namespace plume;
using namespace plume::scene;
using plume::test::scalarGrid;
using plume::test::TempDir;
using plume::test::vectorGrid;

namespace {

const GridInfo* findInfo(const std::vector<GridInfo>& infos, const std::string& name) {
  for (const GridInfo& g : infos)
    if (g.name == name) return &g;
  return nullptr;
}

std::shared_ptr<const VolumeSource> single(const std::filesystem::path& file, VdbSequenceOptions o = {}) {
  o.pattern = file.string();
  return makeVdbSequence(std::move(o));
}

glm::dvec3 apply(const glm::dmat4& m, const glm::dvec3& p) {
  return glm::dvec3(m * glm::dvec4(p, 1.0));
}

}  // namespace

TEST_CASE("vdb: frame patterns expand # runs and printf fields") {
  CHECK(expandFramePattern("smoke_####.vdb", 42) == "smoke_0042.vdb");
  CHECK(expandFramePattern("/a/b/smoke_#.vdb", 7) == "/a/b/smoke_7.vdb");
  CHECK(expandFramePattern("smoke_%04d.vdb", 42) == "smoke_0042.vdb");
  CHECK(expandFramePattern("smoke_%d.vdb", 1234) == "smoke_1234.vdb");
  CHECK(expandFramePattern("s_%02d_##.vdb", 5) == "s_05_05.vdb");
  CHECK(expandFramePattern("100%%_%03d.vdb", 9) == "100%_009.vdb");
  CHECK(expandFramePattern("static.vdb", 3) == "static.vdb");
  CHECK(expandFramePattern("smoke_####.vdb", 12345) == "smoke_12345.vdb");
}

TEST_CASE("vdb: grid name aliases map to canonical channels") {
  for (const char* n : {"density", "dens", "smoke", "Density"}) CHECK(canonicalChannelForGridName(n) == "density");
  for (const char* n : {"temperature", "heat", "temp"}) CHECK(canonicalChannelForGridName(n) == "temperature");
  for (const char* n : {"flame", "flames"}) CHECK(canonicalChannelForGridName(n) == "flame");
  CHECK(canonicalChannelForGridName("fuel") == "fuel");
  for (const char* n : {"vel", "velocity", "v", "Velocity"}) CHECK(canonicalChannelForGridName(n) == "velocity");
  CHECK(canonicalChannelForGridName("color") == "color");
  CHECK(canonicalChannelForGridName("Cd") == "color");
  CHECK(canonicalChannelForGridName("color_r") == "color_r");
  CHECK(canonicalChannelForGridName("color_g") == "color_g");
  CHECK(canonicalChannelForGridName("color_b") == "color_b");
  CHECK(canonicalChannelForGridName("Cd.x") == "color_r");
  CHECK(canonicalChannelForGridName("Cd.y") == "color_g");
  CHECK(canonicalChannelForGridName("Cd.z") == "color_b");
  CHECK(canonicalChannelForGridName("shadow") == "");
  CHECK(canonicalChannelForGridName("densityX") == "");
}

TEST_CASE("vdb: half-precision BLOSC float grid loads densely over its active box") {
  TempDir dir("plume-vdb");
  const auto file = dir / "half.vdb";
  auto f = [](int x, int y, int z) { return 0.25f * float(x) + 0.5f * float(y) - 0.125f * float(z); };
  VdbRawGrid g = scalarGrid("density", {3, -2, 5}, {4, 3, 2}, f);
  g.half = true;
  writeVdbRaw(file, {g}, VdbCompression::Blosc);

  auto src = single(file);
  VolumeFrame fr = src->load(0, {});
  REQUIRE(fr.find("density"));
  const DenseGrid& d = *fr.find("density");
  CHECK(d.dims() == glm::ivec3(4, 3, 2));
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 4; ++i) CHECK(d.at(i, j, k) == f(3 + i, -2 + j, 5 + k));
  const glm::dvec3 w = apply(d.indexToWorld(), glm::dvec3(0.0));
  CHECK(w.x == doctest::Approx(0.3));
  CHECK(w.y == doctest::Approx(-0.2));
  CHECK(w.z == doctest::Approx(0.5));
  CHECK(d.voxelSize().x == doctest::Approx(0.1));

  auto infos = src->inspect(0, {});
  REQUIRE(infos.size() == 1);
  const GridInfo& info = infos[0];
  CHECK(info.name == "density");
  CHECK(info.channel == "density");
  CHECK(info.type == "float");
  CHECK(info.gridClass == "fog volume");
  CHECK(info.storage == "half, blosc");
  CHECK(info.activeVoxels == 24);
  CHECK(info.indexMin == glm::ivec3(3, -2, 5));
  CHECK(info.indexMax == glm::ivec3(6, 0, 6));
  CHECK(info.min == doctest::Approx(f(3, -2, 6)));
  CHECK(info.max == doctest::Approx(f(6, 0, 5)));
  CHECK(info.worldBounds.lo.x == doctest::Approx(0.25));
  CHECK(info.worldBounds.hi.x == doctest::Approx(0.65));
  CHECK(info.voxelSize.y == doctest::Approx(0.1));
  CHECK(src->channels() == std::vector<std::string>{"density"});
}

TEST_CASE("vdb: full-precision ZIP float grid keeps exact values") {
  TempDir dir("plume-vdb");
  const auto file = dir / "zip.vdb";
  auto f = [](int x, int y, int z) { return 1.0f / 3.0f + 0.1f * float(x * y - z); };
  writeVdbRaw(file, {scalarGrid("heat", {0, 0, 0}, {5, 4, 3}, f)}, VdbCompression::Zip);
  VdbSequenceOptions heatOnly;  // the file has no density: ask for the temperature alone
  heatOnly.channels = {"temperature"};
  auto src = single(file, heatOnly);
  VolumeFrame fr = src->load(0, {});
  REQUIRE(fr.find("temperature"));
  const DenseGrid& t = *fr.find("temperature");
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 5; ++i) CHECK(t.at(i, j, k) == f(i, j, k));
  auto infos = src->inspect(0, {});
  REQUIRE(infos.size() == 1);
  // OpenVDB leaves ZIP off fog volumes (only the active mask), and applies it to other classes.
  CHECK(infos[0].storage == "full, active-mask");
  CHECK(infos[0].channel == "temperature");
  VdbRawGrid unknown = scalarGrid("heat", {0, 0, 0}, {2, 2, 2}, f);
  unknown.gridClass = "unknown";
  writeVdbRaw(dir / "unknown.vdb", {unknown}, VdbCompression::Zip);
  CHECK(single(dir / "unknown.vdb")->inspect(0, {})[0].storage == "full, zip");
  writeVdbRaw(dir / "none.vdb", {scalarGrid("heat", {0, 0, 0}, {2, 2, 2}, f)}, VdbCompression::None);
  CHECK(single(dir / "none.vdb")->inspect(0, {})[0].storage == "full, active-mask");
}

TEST_CASE("vdb: staggered velocity with a linear field is exact at cell centres") {
  TempDir dir("plume-vdb");
  const auto file = dir / "vel.vdb";
  // A linear field; component a of voxel (x,y,z) is sampled on the face at index - 1/2 along a.
  auto u = [](glm::dvec3 p) {
    return glm::dvec3(1.0 + 2.0 * p.x + 0.5 * p.y, -1.0 + 0.25 * p.x + 3.0 * p.z, 0.5 - p.y + 0.75 * p.z);
  };
  auto faces = [&](int x, int y, int z) {
    return glm::dvec3(u({x - 0.5, y, z}).x, u({x, y - 0.5, z}).y, u({x, y, z - 0.5}).z);
  };
  const glm::ivec3 origin(-2, 1, 0), dims(5, 4, 3);
  // One extra layer of faces on the + side so every cell of the inner box has both faces.
  VdbRawGrid g = vectorGrid("vel", origin, dims + 1, faces, "staggered");
  writeVdbRaw(file, {g}, VdbCompression::Blosc);

  VdbSequenceOptions o;
  o.units.velocityScale = 2.0;
  o.channels = {"velocity"};  // a velocity-only file
  auto src = single(file, o);
  VolumeFrame fr = src->load(0, {});
  REQUIRE(fr.velocity);
  const VectorGrid& v = *fr.velocity;
  CHECK(v.dims() == dims + 1);
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i) {
        const glm::dvec3 expect = 2.0 * u(glm::dvec3(origin + glm::ivec3(i, j, k)));
        const glm::dvec3 got = v.at(i, j, k);
        CHECK(got.x == doctest::Approx(expect.x).epsilon(1e-6));
        CHECK(got.y == doctest::Approx(expect.y).epsilon(1e-6));
        CHECK(got.z == doctest::Approx(expect.z).epsilon(1e-6));
      }
  // The velocity lattice is its own: cell (0,0,0) sits at VDB voxel `origin`.
  const glm::dvec3 w = apply(v.x.indexToWorld(), glm::dvec3(0.0));
  CHECK(w.x == doctest::Approx(-0.2));
  CHECK(w.y == doctest::Approx(0.1));

  // Forcing the centred layout reads the stored values unchanged.
  VdbSequenceOptions centred;
  centred.velocityLayout = "centred";
  centred.channels = {"velocity"};
  VolumeFrame raw = single(file, centred)->load(0, {});
  REQUIRE(raw.velocity);
  CHECK(raw.velocity->at(1, 1, 1).x == doctest::Approx(faces(origin.x + 1, origin.y + 1, origin.z + 1).x));

  auto info = src->inspect(0, {});
  REQUIRE(info.size() == 1);
  CHECK(info[0].type == "vec3");
  CHECK(info[0].gridClass == "staggered");
  CHECK(info[0].channel == "velocity");
  CHECK(info[0].minVec.x == doctest::Approx(faces(origin.x, origin.y, 0).x));
  CHECK(info[0].maxVec.x == doctest::Approx(faces(origin.x + dims.x, origin.y + dims.y, 0).x));
  CHECK(info[0].min >= 0.0);
  CHECK(info[0].max >= info[0].min);
}

TEST_CASE("vdb: affine transform with rotation and translation gives the right world bounds") {
  TempDir dir("plume-vdb");
  const auto file = dir / "affine.vdb";
  const glm::dmat4 m = glm::translate(glm::dmat4(1.0), glm::dvec3(1.0, 2.0, 3.0)) *
                       glm::rotate(glm::dmat4(1.0), glm::radians(30.0), glm::dvec3(0.0, 0.0, 1.0)) *
                       glm::scale(glm::dmat4(1.0), glm::dvec3(0.5));
  const glm::ivec3 origin(2, 0, -1), dims(3, 4, 5);
  writeVdbRaw(file, {scalarGrid(
                        "density", origin, dims, [](int, int, int) { return 1.0f; }, m)});
  VdbSequenceOptions o;
  o.worldFromFile = glm::translate(glm::dmat4(1.0), glm::dvec3(10.0, 0.0, 0.0));
  auto src = single(file, o);

  Box3 expect;
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 p((c & 1) ? origin.x + dims.x - 0.5 : origin.x - 0.5,
                       (c & 2) ? origin.y + dims.y - 0.5 : origin.y - 0.5,
                       (c & 4) ? origin.z + dims.z - 0.5 : origin.z - 0.5);
    expect.extend(apply(o.worldFromFile * m, p));
  }
  auto info = src->inspect(0, {});
  REQUIRE(info.size() == 1);
  for (int a = 0; a < 3; ++a) {
    CHECK(info[0].worldBounds.lo[a] == doctest::Approx(expect.lo[a]));
    CHECK(info[0].worldBounds.hi[a] == doctest::Approx(expect.hi[a]));
    CHECK(info[0].voxelSize[a] == doctest::Approx(0.5));
  }
  VolumeFrame fr = src->load(0, {});
  const DenseGrid& d = *fr.find("density");
  for (int a = 0; a < 3; ++a) {
    CHECK(d.worldBounds().lo[a] == doctest::Approx(expect.lo[a]));
    CHECK(d.worldBounds().hi[a] == doctest::Approx(expect.hi[a]));
  }
  const glm::dvec3 centre = apply(d.indexToWorld(), glm::dvec3(1.0, 2.0, 3.0));
  const glm::dvec3 direct = apply(o.worldFromFile * m, glm::dvec3(origin + glm::ivec3(1, 2, 3)));
  CHECK(glm::length(centre - direct) < 1e-12);
}

TEST_CASE("vdb: aliases, vec3 colour split and explicit mapping override") {
  TempDir dir("plume-vdb");
  const auto file = dir / "aliases.vdb";
  auto c = [](float k) { return [k](int x, int, int) { return k + float(x); }; };
  writeVdbRaw(file,
              {scalarGrid("smoke", {0, 0, 0}, {2, 2, 2}, c(1.0f)), scalarGrid("density", {0, 0, 0}, {2, 2, 2}, c(2.0f)),
               scalarGrid("heat", {0, 0, 0}, {2, 2, 2}, c(3.0f)), scalarGrid("flames", {0, 0, 0}, {2, 2, 2}, c(4.0f)),
               scalarGrid("shadow", {0, 0, 0}, {2, 2, 2}, c(5.0f)),
               vectorGrid("Cd", {0, 0, 0}, {2, 2, 2}, [](int, int, int) { return glm::dvec3(0.1, 0.2, 0.3); }),
               vectorGrid("vel", {0, 0, 0}, {2, 2, 2}, [](int, int, int) { return glm::dvec3(1, 2, 3); })});
  {
    VolumeFrame fr = single(file)->load(0, {});
    CHECK(fr.find("density")->at(0, 0, 0) == 2.0f);  // exact name wins over the "smoke" alias
    CHECK(fr.find("temperature")->at(1, 0, 0) == 4.0f);
    CHECK(fr.find("flame")->at(0, 0, 0) == 4.0f);
    CHECK(fr.find("color_r")->at(0, 0, 0) == 0.1f);
    CHECK(fr.find("color_g")->at(0, 0, 0) == 0.2f);
    CHECK(fr.find("color_b")->at(0, 0, 0) == 0.3f);
    REQUIRE(fr.velocity);
    CHECK(fr.velocity->at(1, 1, 1) == glm::dvec3(1, 2, 3));  // class unknown: centred
    CHECK(fr.find("shadow") == nullptr);
    CHECK(single(file)->channels() ==
          std::vector<std::string>{"color_b", "color_g", "color_r", "density", "flame", "temperature", "velocity"});
  }
  {
    VdbSequenceOptions o;
    o.gridMapping = {{"density", "smoke"}, {"temperature", "shadow"}, {"color_g", "heat"}};
    o.channels = {"density", "temperature", "color"};
    VolumeFrame fr = single(file, o)->load(0, {});
    CHECK(fr.find("density")->at(0, 0, 0) == 1.0f);
    CHECK(fr.find("temperature")->at(0, 0, 0) == 5.0f);
    CHECK(fr.find("color_g")->at(0, 0, 0) == 3.0f);  // explicit float beats the aliased vec3
    CHECK(fr.find("color_r")->at(0, 0, 0) == 0.1f);
    CHECK(fr.find("flame") == nullptr);  // filtered out by `channels`
    CHECK_FALSE(fr.velocity);
    auto infos = single(file, o)->inspect(0, {});
    CHECK(infos.size() == 7);
    CHECK(findInfo(infos, "smoke")->channel == "density");
    CHECK(findInfo(infos, "shadow")->channel == "temperature");
    CHECK(findInfo(infos, "Cd")->channel == "color");
    CHECK(findInfo(infos, "Cd")->type == "vec3");
  }
}

TEST_CASE("vdb: units map temperature to Kelvin and scale velocity, density untouched") {
  TempDir dir("plume-vdb");
  const auto file = dir / "units.vdb";
  writeVdbRaw(file, {scalarGrid("temperature", {0, 0, 0}, {2, 1, 1}, [](int x, int, int) { return 0.5f * float(x); }),
                     scalarGrid("density", {0, 0, 0}, {2, 1, 1}, [](int, int, int) { return 0.75f; }),
                     vectorGrid("velocity", {0, 0, 0}, {2, 1, 1}, [](int, int, int) { return glm::dvec3(1, -2, 4); })});
  VdbSequenceOptions o;
  o.units.temperatureScale = 1000.0;
  o.units.temperatureOffset = 300.0;
  o.units.velocityScale = 0.15625;
  o.units.extinctionScale = 50.0;
  VolumeFrame fr = single(file, o)->load(3, {});
  CHECK(fr.frame == 3);
  const DenseGrid& t = *fr.find("temperature");
  CHECK(t.at(0, 0, 0) == doctest::Approx(300.0));
  CHECK(t.at(1, 0, 0) == doctest::Approx(800.0));
  CHECK(t.background() == doctest::Approx(300.0));
  CHECK(t.sampleTrilinear({10.0, 0.0, 0.0}) == doctest::Approx(300.0));
  CHECK(fr.find("density")->at(1, 0, 0) == 0.75f);
  CHECK(fr.velocity->at(1, 0, 0).x == doctest::Approx(0.15625));
  CHECK(fr.velocity->at(1, 0, 0).y == doctest::Approx(-0.3125));
  CHECK(fr.velocity->at(1, 0, 0).z == doctest::Approx(0.625));
  // inspect() reports values as stored.
  auto infos = single(file, o)->inspect(3, {});
  CHECK(findInfo(infos, "temperature")->max == doctest::Approx(0.5));
}

TEST_CASE("vdb: non-finite values are zeroed or clamped with a warning when asked") {
  TempDir dir("plume-vdb");
  const auto file = dir / "nan.vdb";
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  writeVdbRaw(file, {scalarGrid("density", {0, 0, 0}, {4, 1, 1}, [&](int x, int, int) {
                return x == 0 ? 1.0f : x == 1 ? nan : x == 2 ? inf : 3.0f;
              })});
  {
    test::WarningCapture warnings;
    VdbSequenceOptions o;
    o.nonFinite = NonFinitePolicy::Zero;
    const DenseGrid d = *single(file, o)->load(0, {}).find("density");
    CHECK(d.at(0, 0, 0) == 1.0f);
    CHECK(d.at(1, 0, 0) == 0.0f);
    CHECK(d.at(2, 0, 0) == 0.0f);
    CHECK(d.at(3, 0, 0) == 3.0f);
    CHECK(warnings.all().find("2 non-finite") != std::string::npos);
    CHECK(warnings.all().find("density") != std::string::npos);
  }
  {
    test::WarningCapture warnings;
    VdbSequenceOptions o;
    o.nonFinite = NonFinitePolicy::Clamp;
    const DenseGrid d = *single(file, o)->load(0, {}).find("density");
    CHECK(d.at(1, 0, 0) == 1.0f);  // NaN → 0 clamped into the finite range [1, 3]
    CHECK(d.at(2, 0, 0) == 3.0f);  // +Inf → the finite maximum
    CHECK(d.range().nonFinite == 0);
    CHECK(warnings.count() >= 1);
  }
  auto infos = single(file)->inspect(0, {});
  CHECK(infos[0].nonFinite == 2);
  CHECK(infos[0].min == 1.0);
  CHECK(infos[0].max == 3.0);
}

TEST_CASE("vdb: a grid without active voxels loads empty and inspects as 0 voxels") {
  TempDir dir("plume-vdb");
  const auto file = dir / "empty.vdb";
  writeVdbRaw(file, {scalarGrid("density", {0, 0, 0}, {2, 2, 2}, [](int, int, int) { return 1.0f; }),
                     scalarGrid("flame", {0, 0, 0}, {0, 0, 0}, [](int, int, int) { return 0.0f; })});
  test::WarningCapture warnings;
  VolumeFrame fr = single(file)->load(0, {});
  REQUIRE(fr.find("flame"));
  CHECK(fr.find("flame")->empty());
  CHECK(fr.find("flame")->sampleTrilinear({0.0, 0.0, 0.0}) == 0.0f);
  CHECK(warnings.all().find("flame") != std::string::npos);
  CHECK(warnings.all().find("no active voxels") != std::string::npos);
  auto infos = single(file)->inspect(0, {});
  const GridInfo* flame = findInfo(infos, "flame");
  REQUIRE(flame);
  CHECK(flame->activeVoxels == 0);
  CHECK(flame->worldBounds.empty());
  CHECK(flame->indexMax.x < flame->indexMin.x);
}

TEST_CASE("vdb: sequences read the file of each frame with the offset; concurrent loads") {
  TempDir dir("plume-vdb");
  for (int n = 10; n < 14; ++n)
    writeVdbRaw(dir / fmt::format("seq_{:04d}.vdb", n),
                {scalarGrid("density", {0, 0, 0}, {2, 2, 2}, [n](int, int, int) { return float(n); })});
  VdbSequenceOptions o;
  o.pattern = (dir.path() / "seq_####.vdb").string();
  o.fileFrameOffset = 10;
  auto src = makeVdbSequence(o);
  CHECK(src->describe().find("seq_####.vdb") != std::string::npos);
  CHECK(src->channels() == std::vector<std::string>{"density"});
  std::vector<float> got(4, -1.0f);
  std::vector<std::thread> threads;
  for (int f = 0; f < 4; ++f)
    threads.emplace_back([&, f] { got[std::size_t(f)] = src->load(f, {.threads = 1}).find("density")->at(0, 0, 0); });
  for (auto& t : threads) t.join();
  CHECK(got == std::vector<float>{10.0f, 11.0f, 12.0f, 13.0f});
  o.pattern = (dir.path() / "seq_%04d.vdb").string();
  CHECK(makeVdbSequence(o)->load(2, {}).find("density")->at(1, 1, 1) == 12.0f);
}

TEST_CASE("vdb: writeVdbFrame round trip (cell-centred velocity, BLOSC, half)") {
  TempDir dir("plume-vdb");
  const glm::dmat4 m =
      glm::translate(glm::dmat4(1.0), glm::dvec3(-1.0, 0.5, 2.0)) * glm::scale(glm::dmat4(1.0), glm::dvec3(0.25));
  VolumeFrame fr;
  fr.frame = 4;
  DenseGrid d({4, 3, 2}, m);
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 4; ++i) d.at(i, j, k) = 0.5f + float(i + j + k);
  fr.scalars["density"] = d;
  VectorGrid v{DenseGrid({4, 3, 2}, m), DenseGrid({4, 3, 2}, m), DenseGrid({4, 3, 2}, m)};
  for (std::size_t n = 0; n < v.x.data().size(); ++n) {
    v.x.data()[n] = 1.0f + float(n);
    v.y.data()[n] = -2.0f;
    v.z.data()[n] = 0.5f * float(n);
  }
  fr.velocity = v;
  for (bool half : {false, true}) {
    const auto file = dir / (half ? "half.vdb" : "full.vdb");
    writeVdbFrame(file, fr, half);
    auto src = single(file);
    VolumeFrame back = src->load(4, {});
    const DenseGrid& bd = *back.find("density");
    REQUIRE(back.velocity);
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 4; ++i) {
          const glm::dvec3 world = apply(m, glm::dvec3(i, j, k));
          const glm::dvec3 p = apply(bd.worldToIndex(), world);
          CHECK(bd.sampleTrilinear(p) == doctest::Approx(d.at(i, j, k)));
          const glm::dvec3 q = apply(back.velocity->x.worldToIndex(), world);
          CHECK(back.velocity->sampleTrilinear(q).x == doctest::Approx(v.x.at(i, j, k)));
          CHECK(back.velocity->sampleTrilinear(q).z == doctest::Approx(v.z.at(i, j, k)));
        }
    auto infos = src->inspect(4, {});
    CHECK(findInfo(infos, "velocity")->gridClass == "unknown");
    CHECK(findInfo(infos, "velocity")->type == "vec3");
    CHECK(findInfo(infos, "density")->storage == (half ? "half, blosc" : "full, blosc"));
  }
  int leftovers = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) leftovers += e.path().extension() != ".vdb";
  CHECK(leftovers == 0);
}
