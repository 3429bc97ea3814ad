/// Fuzz target: a style file (style.json with its training blobs).
#include "fuzz_support.h"
#include "learn/style.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto file = plume::fuzz::scratchFile("style.json");
  return plume::fuzz::readInput(file, data, size,
                                [](const std::filesystem::path& f) { (void)plume::learn::loadStyle(f); });
}
