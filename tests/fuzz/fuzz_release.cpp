/// Fuzz target: the released code's camera_NNN.json, light_NNN.json and HDF5 volumes.
#include "fuzz_support.h"
#include "scene/release_import.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto file = plume::fuzz::scratchFile("release_001.json");
  return plume::fuzz::readInput(file, data, size, [](const std::filesystem::path& f) {
    for (auto read : {+[](const std::filesystem::path& p) { (void)plume::scene::readReleaseCamera(p, 64, 48); },
                      +[](const std::filesystem::path& p) { (void)plume::scene::readReleaseLights(p, {{1, 1, 1}}); },
                      +[](const std::filesystem::path& p) { (void)plume::scene::readReleaseVolume(p); }}) {
      try {
        read(f);
      } catch (const plume::InputError&) {
      }
    }
  });
}
