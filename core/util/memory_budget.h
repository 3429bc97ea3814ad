#pragma once
/// One process-wide memory budget for allocations sized by input (issue 17): a dense grid from a
/// VDB's active box, an image from a camera size, an array from a JSON file. Each is sized first
/// and checked here, so a damaged or hostile file gives an error naming what it asked for instead
/// of exhausting the machine. Default: half of physical memory; `plume-cli --memory-limit SIZE`.
#include <cstdint>
#include <string>
#include <string_view>

#include "util/error.h"

namespace plume::memory {

/// Physical memory of the machine, bytes (0 when unknown).
std::uint64_t physicalBytes();

/// The budget, bytes: setBudget's value, else half of physical memory (4 GiB when unknown).
std::uint64_t budget();
void setBudget(std::uint64_t bytes);

/// "2G", "512M", "1.5G", "64K", "100000" (bytes; K/M/G/T are powers of 1024, a trailing "B" or
/// "iB" allowed). Throws UsageError for anything else or zero.
std::uint64_t parseSize(std::string_view text);

/// "1.5 GiB", "512 MiB", "12 KiB", "100 B".
std::string formatBytes(std::uint64_t bytes);

/// Throws InputError (exit 3, context `where`) when `bytes` exceeds the budget: "`what` needs N,
/// over the memory budget of M (--memory-limit)".
void require(std::uint64_t bytes, std::string_view what, const ErrorContext& where);

}  // namespace plume::memory
