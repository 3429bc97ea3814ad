/// Images read from files are sized by their headers: checked before anything is allocated.
#include <doctest/doctest.h>

#include <fstream>

#include "support/test_support.h"
#include "util/error.h"
#include "util/image.h"
#include "util/memory_budget.h"

TEST_CASE("an image whose header claims an absurd size is refused before it is allocated") {
  plume::test::TempDir dir;
  // A PGM header claiming 100000 × 100000 pixels, with no pixels after it.
  std::ofstream(dir / "huge.pgm", std::ios::binary) << "P5\n100000 100000\n255\n";
  CHECK_THROWS_WITH_AS(plume::readImage(dir / "huge.pgm"), doctest::Contains("100000×100000 pixels"), plume::InputError);
  // Within the side limit but over the memory budget.
  std::ofstream(dir / "big.pgm", std::ios::binary) << "P5\n60000 60000\n255\n";
  plume::memory::setBudget(std::uint64_t(1) << 30);
  CHECK_THROWS_WITH_AS(plume::readImage(dir / "big.pgm"), doctest::Contains("reading a 60000×60000 image"),
                       plume::InputError);
  plume::memory::setBudget(0);
}
