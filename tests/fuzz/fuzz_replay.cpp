/// Fuzz target: the app's replay files (`plume --replay FILE`, ui/replay.h).
#include "fuzz_support.h"
#include "ui/replay.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto file = plume::fuzz::scratchFile("replay.json");
  return plume::fuzz::readInput(file, data, size,
                                [](const std::filesystem::path& f) { (void)plume::ui::readReplay(f); });
}
