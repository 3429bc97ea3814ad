/// Fuzz target: a project manifest (project.json) in a project folder of its own.
#include "fuzz_support.h"
#include "project/project.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto file = plume::fuzz::scratchFile("project/project.json");
  static const bool dir = std::filesystem::create_directories(file.parent_path()) || true;
  (void)dir;
  return plume::fuzz::readInput(file, data, size, [](const std::filesystem::path& f) {
    (void)plume::project::loadProject(f.parent_path());
  });
}
