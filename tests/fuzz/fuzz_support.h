#pragma once
/// libFuzzer harness for Plume's readers (issue 18): each target writes the fuzzer's bytes to a
/// file of its own and runs one reader on it. A reader may refuse the input with InputError —
/// that is its job; anything else escaping (InternalError, std::bad_alloc, another exception), a
/// crash, a sanitizer report or a leak is a finding. The memory budget is 1 GiB, so an input
/// that asks for more is refused as it would be under `--memory-limit 1G`.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "util/error.h"
#include "util/memory_budget.h"

namespace plume::fuzz {

/// A file name of this process's own in the temporary folder, ending in `name`.
inline std::filesystem::path scratchFile(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("plume-fuzz-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

inline void writeBytes(const std::filesystem::path& file, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
}

/// Writes the input to `file` and runs `read` on it; InputError is an accepted outcome.
template <typename Read>
int readInput(const std::filesystem::path& file, const std::uint8_t* data, std::size_t size, Read&& read) {
  static const bool budget = [] {
    memory::setBudget(std::uint64_t(1) << 30);
    return true;
  }();
  (void)budget;
  writeBytes(file, data, size);
  try {
    read(file);
  } catch (const InputError&) {
  }
  return 0;
}

}  // namespace plume::fuzz
