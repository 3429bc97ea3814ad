/// Fuzz target: a VDB file through Plume's loader (the structural check, OpenVDB, the medium box,
/// densification under the memory budget) and through inspect(), as `info` reads it.
#include "fuzz_support.h"
#include "scene/vdb_source.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto file = plume::fuzz::scratchFile("frame.vdb");
  return plume::fuzz::readInput(file, data, size, [](const std::filesystem::path& f) {
    plume::scene::VdbSequenceOptions o;
    o.pattern = f.string();
    const auto source = plume::scene::makeVdbSequence(o);
    (void)source->inspect(1, {});
    (void)source->load(1, {});
  });
}
