/// Fuzz target: an OBJ surface.
#include "fuzz_support.h"
#include "scene/mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto file = plume::fuzz::scratchFile("surface.obj");
  return plume::fuzz::readInput(file, data, size,
                                [](const std::filesystem::path& f) { (void)plume::scene::loadObj(f); });
}
