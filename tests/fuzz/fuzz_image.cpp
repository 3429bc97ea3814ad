/// Fuzz target: an image file as exemplar layers and feature caches are read (OpenImageIO, the
/// header's size checked first); the name says PNG, but OpenImageIO goes by the content.
#include "fuzz_support.h"
#include "util/image.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto file = plume::fuzz::scratchFile("layer.png");
  return plume::fuzz::readInput(file, data, size, [](const std::filesystem::path& f) { (void)plume::readImage(f); });
}
