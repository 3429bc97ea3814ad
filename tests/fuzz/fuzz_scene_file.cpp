/// Fuzz target: a Plume scene file or a Blender data export (scene.json), parsed and built into a
/// scene (the files it names need not exist: opening them is later, per frame).
#include "fuzz_support.h"
#include "scene/scene_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto file = plume::fuzz::scratchFile("scene.json");
  return plume::fuzz::readInput(file, data, size, [](const std::filesystem::path& f) {
    (void)plume::scene::readSceneFile(f);
  });
}
