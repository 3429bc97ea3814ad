/// Plume writes only over its own regular files (issue 17, "only Plume's own files"): a symbolic
/// link, a folder, a fifo or a device as an output is refused and left as it was; a folder that
/// cannot be made is an input error naming it; a killed writer's temporaries are swept, a live
/// one's never.
#include <doctest/doctest.h>

#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <fstream>

#include "support/test_support.h"
#include "util/error.h"
#include "util/fs.h"

using namespace plume;

namespace {

std::string contents(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void writeFile(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

}  // namespace

TEST_CASE("outputs replace regular files only") {
  test::TempDir dir;
  const auto regular = dir / "out.json";
  fs::writeTextAtomically(regular, "one");
  fs::writeTextAtomically(regular, "two");
  CHECK(contents(regular) == "two");

  SUBCASE("a symbolic link as the output is refused; the link and its target stay") {
    writeFile(dir / "artist.txt", "keep me");
    std::filesystem::create_symlink(dir / "artist.txt", dir / "link.json");
    CHECK_THROWS_WITH_AS(fs::writeTextAtomically(dir / "link.json", "x"), doctest::Contains("symbolic link"),
                         InputError);
    CHECK(std::filesystem::is_symlink(dir / "link.json"));
    CHECK(contents(dir / "artist.txt") == "keep me");
  }
  SUBCASE("a folder, a fifo and a device are refused") {
    std::filesystem::create_directories(dir / "folder.json");
    CHECK_THROWS_WITH_AS(fs::writeTextAtomically(dir / "folder.json", "x"), doctest::Contains("a folder"), InputError);
    REQUIRE(::mkfifo((dir / "pipe.json").c_str(), 0600) == 0);
    CHECK_THROWS_WITH_AS(fs::writeTextAtomically(dir / "pipe.json", "x"), doctest::Contains("fifo"), InputError);
    CHECK(std::filesystem::is_fifo(dir / "pipe.json"));
    // A device node of its own (the numbers of /dev/full), so a regression cannot replace the
    // system's; making one needs root, as CI has.
    if (::mknod((dir / "full.json").c_str(), S_IFCHR | 0600, makedev(1, 7)) == 0) {
      CHECK_THROWS_WITH_AS(fs::writeTextAtomically(dir / "full.json", "x"), doctest::Contains("character device"),
                           InputError);
      CHECK(std::filesystem::is_character_file(dir / "full.json"));
    } else {
      MESSAGE("not root: the device-node case is skipped");
    }
  }
  SUBCASE("a symbolic link to a folder along the path is followed") {
    std::filesystem::create_directories(dir / "real");
    std::filesystem::create_directory_symlink(dir / "real", dir / "via");
    fs::writeTextAtomically(dir / "via" / "a.json", "through");
    CHECK(contents(dir / "real" / "a.json") == "through");
  }
  SUBCASE("a folder that cannot be made is an input error naming it") {
    writeFile(dir / "blocker", "a file where a folder should be");
    try {
      fs::writeTextAtomically(dir / "blocker" / "sub" / "x.json", "x");
      FAIL("no error");
    } catch (const InputError& e) {
      CHECK(e.exitCode() == 3);
      CHECK(e.context().file.find("blocker") != std::string::npos);
    }
  }
}

TEST_CASE("a killed writer's temporaries are swept, a live writer's and other files are not") {
  test::TempDir dir;
  // PIDs above the kernel's pid_max never run.
  writeFile(dir / ".project.tmp999999999-0.json", "half a manifest");
  writeFile(dir / ".color_0001_00ff.tmp999999998-3.png", "half a layer");
  const std::string live = fmt::format(".notes.tmp{}-0.json", ::getppid());  // the test's parent runs
  writeFile(dir / live, "in progress");
  writeFile(dir / ".hidden_notes.txt", "the artist's");
  writeFile(dir / "backup.tmp1-2.json", "not a temporary name (no leading dot)");
  CHECK(fs::removeStaleTemporaries(dir.path()) == 2);
  CHECK_FALSE(std::filesystem::exists(dir / ".project.tmp999999999-0.json"));
  CHECK(std::filesystem::exists(dir / live));
  CHECK(std::filesystem::exists(dir / ".hidden_notes.txt"));
  CHECK(std::filesystem::exists(dir / "backup.tmp1-2.json"));
}

TEST_CASE("the first atomic write into a folder sweeps what killed writers left there") {
  test::TempDir dir;
  std::filesystem::create_directories(dir / "frames");
  writeFile(dir / "frames" / ".frame_0003.tmp999999997-1.png", "half a frame");
  writeFile(dir / "frames" / "frame_0002.png", "a frame");
  fs::writeTextAtomically(dir / "frames" / "frame_0001.png", "another frame");
  CHECK_FALSE(std::filesystem::exists(dir / "frames" / ".frame_0003.tmp999999997-1.png"));
  CHECK(std::filesystem::exists(dir / "frames" / "frame_0002.png"));
  // Once per folder per process: a temporary appearing later is left to the next process.
  writeFile(dir / "frames" / ".frame_0004.tmp999999996-1.png", "half a frame");
  fs::writeTextAtomically(dir / "frames" / "frame_0005.png", "a frame");
  CHECK(std::filesystem::exists(dir / "frames" / ".frame_0004.tmp999999996-1.png"));
}
