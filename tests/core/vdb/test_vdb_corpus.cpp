/// The damaged-VDB corpus (scripts/corrupt_corpus.py), a stratified subset: one-bit flips in the
/// header, the grid descriptors, the grids' metadata and transforms, the tree topology and the leaf
/// data of the shared Mantaflow caches, truncations, and edits (density renamed or gone, empty,
/// random bytes, text). Under a 2 GiB memory budget each one either fails with an InputError that
/// names the file in a short printable message, or reads as the undamaged file does, or is named
/// in a warning — except one kind that cannot be told apart in principle: a flipped bit in a
/// leaf's stored values is a valid value (the VDB format keeps no checksum), and for those the test
/// asserts that the damage stays in the leaf it hit (at most 8³ voxels differ). The whole corpus
/// runs through plume-cli with scripts/corrupt-run.sh.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "scene/vdb_source.h"
#include "support/test_support.h"
#include "util/error.h"
#include "util/memory_budget.h"
#include "vdb_test_helpers.h"

using namespace plume;
using namespace plume::scene;
using plume::test::TempDir;
using plume::test::WarningCapture;

namespace {

/// Cases run: a stratified 80 of the 240, or PLUME_VDB_CORPUS of them (240: the whole corpus).
int subsetSize() {
  const char* n = std::getenv("PLUME_VDB_CORPUS");
  return n ? std::clamp(std::atoi(n), 1, 240) : 80;
}

/// Voxels at which two frames differ, over every channel (dims differing: every voxel).
std::int64_t differingVoxels(const VolumeFrame& a, const VolumeFrame& b) {
  std::int64_t worst = 0;
  auto compare = [&](const DenseGrid& x, const DenseGrid& y) {
    if (x.dims() != y.dims()) return std::max<std::int64_t>(x.voxelCount(), 1);
    std::int64_t n = 0;
    for (std::size_t i = 0; i < x.data().size(); ++i) n += x.data()[i] != y.data()[i];
    return n;
  };
  if (a.scalars.size() != b.scalars.size() || a.velocity.has_value() != b.velocity.has_value()) return 1 << 30;
  for (const auto& [name, grid] : a.scalars) {
    const DenseGrid* other = b.find(name);
    if (!other) return 1 << 30;
    worst = std::max(worst, compare(grid, *other));
  }
  if (a.velocity)
    worst = std::max({worst, compare(a.velocity->x, b.velocity->x), compare(a.velocity->y, b.velocity->y),
                      compare(a.velocity->z, b.velocity->z)});
  return worst;
}

bool printable(const std::string& s) {
  for (unsigned char c : s)
    if (c < 0x20 && c != '\n' && c != '\t') return false;
  return true;
}

VolumeFrame loadFile(const std::string& file, int frame) {
  VdbSequenceOptions o;
  o.pattern = file;
  return makeVdbSequence(o)->load(frame, {});
}

/// The lines of `warnings`, with `from` (a path) replaced by `to`.
std::set<std::string> lines(const std::string& warnings, const std::string& from = "", const std::string& to = "") {
  std::set<std::string> out;
  std::istringstream in(warnings);
  for (std::string line; std::getline(in, line);) {
    for (std::size_t at; !from.empty() && (at = line.find(from)) != std::string::npos;) line.replace(at, from.size(), to);
    out.insert(line);
  }
  return out;
}

struct Undamaged {
  VolumeFrame frame;
  std::string warnings;
};

}  // namespace

TEST_CASE("vdb corpus: the flipped bit that once grew the process past 16 GB (small_fire frame 12, byte 153893) is an error") {
  const auto scene = test::sharedScene("small_fire");
  if (!scene) return;
  TempDir dir("plume-vdb-corpus");
  const auto file = dir / "small_fire_0012.vdb";
  std::filesystem::copy_file(*scene / "vdb" / "small_fire_0012.vdb", file);
  std::filesystem::permissions(file, std::filesystem::perms::owner_write, std::filesystem::perm_options::add);
  {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(153893);
    f.put(char(0x40));
  }
  memory::setBudget(std::uint64_t(2) << 30);
  WarningCapture warnings;
  std::string message;
  try {
    loadFile(file.string(), 12);
  } catch (const InputError& e) {
    message = e.what();
  }
  memory::setBudget(0);
  CHECK(message.find(file.string()) != std::string::npos);
  MESSAGE("byte 153893 of small_fire frame 12 set to 0x40: " << message);
}

TEST_CASE("vdb corpus: damaged shared caches fail clearly, read as the undamaged, or are named in a warning") {
  if (!test::sharedScene("small_fire")) return;
  TempDir dir("plume-vdb-corpus");
  const int kSubset = subsetSize();
  const std::string cmd = fmt::format("/usr/bin/python3 '{}/scripts/corrupt_corpus.py' --shared '{}' --out '{}' --subset {} >/dev/null",
                                      PLUME_SOURCE_DIR, PLUME_SHARED_DIR "/data", dir.path().string(), kSubset);
  REQUIRE(std::system(cmd.c_str()) == 0);
  const nlohmann::json cases = nlohmann::json::parse(std::ifstream(dir / "manifest.json"));
  REQUIRE(cases.size() == std::size_t(kSubset));

  memory::setBudget(std::uint64_t(2) << 30);
  std::map<std::string, Undamaged> undamaged;
  std::map<std::string, int> outcomes;
  for (const auto& c : cases) {
    const std::string name = c["name"], file = (dir / c["file"].get<std::string>()).string();
    const std::string source = c["source"];
    const int frame = c["frame"];
    CAPTURE(name);
    if (!undamaged.count(source)) {
      WarningCapture quiet;
      VolumeFrame f = loadFile(source, frame);
      undamaged.emplace(source, Undamaged{std::move(f), quiet.all()});
    }
    const Undamaged& reference = undamaged.at(source);
    WarningCapture warnings;
    try {
      const VolumeFrame damaged = loadFile(file, frame);
      const std::int64_t differ = differingVoxels(damaged, reference.frame);
      // Warned: a warning naming the file that the undamaged file does not give.
      const std::set<std::string> before = lines(reference.warnings, source, file);
      bool warned = false;
      for (const std::string& w : lines(warnings.all())) warned |= !before.count(w) && w.find(file) != std::string::npos;
      const bool validCopy = c.value("valid_vdb", false);  // a real VDB of another frame
      if (differ == 0 || warned || validCopy) {
        ++outcomes[differ == 0 ? "read as the undamaged" : "named in a warning or a valid file"];
      } else {
        // A flipped bit in a leaf's stored values: the damage stays in that leaf.
        CHECK(c["region"] == "data");
        CHECK(differ <= 512);
        ++outcomes["changed values in one leaf (undetectable)"];
      }
    } catch (const InputError& e) {
      const std::string message = e.what();
      CHECK(message.find(file) != std::string::npos);
      CHECK(message.size() < 600);
      CHECK(printable(message));
      ++outcomes["input error"];
    }
  }
  memory::setBudget(0);
  std::string summary;
  for (const auto& [outcome, n] : outcomes) summary += fmt::format("  {:3d} {}\n", n, outcome);
  MESSAGE("vdb corpus subset of " << kSubset << ":\n" << summary);
}
