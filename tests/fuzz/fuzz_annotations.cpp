/// Fuzz target: stroke annotations — Plume's strokes JSON and the release's annotation_NNN.json.
#include "fuzz_support.h"
#include "learn/annotation.h"
#include "project/project.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto file = plume::fuzz::scratchFile("strokes.json");
  return plume::fuzz::readInput(file, data, size, [](const std::filesystem::path& f) {
    try {
      (void)plume::project::readStrokes(f);
    } catch (const plume::InputError&) {
    }
    (void)plume::learn::readReleaseAnnotations(f);
  });
}
