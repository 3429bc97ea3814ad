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

/// Throws InputError (exit 3, context `where`) when `bytes`, beside what the accounts hold,
/// exceeds the budget: "`what` needs N, over the memory budget of M (--memory-limit)", saying how
/// much of it the accounts hold when they hold any.
void require(std::uint64_t bytes, std::string_view what, const ErrorContext& where);

/// Memory a long-lived cache holds — the app's loaded feature frames, its painted frames, its undo
/// steps — counted against the budget while the account lives, so a job the app starts is checked
/// against what is left beside them. Thread-safe; an account is owned by one cache.
class Account {
 public:
  Account() = default;
  ~Account() { set(0); }
  Account(const Account&) = delete;
  Account& operator=(const Account&) = delete;
  Account(Account&& other) noexcept : bytes_(other.bytes_) { other.bytes_ = 0; }
  Account& operator=(Account&& other) noexcept {
    if (this != &other) {
      set(0);
      bytes_ = other.bytes_;
      other.bytes_ = 0;
    }
    return *this;
  }
  /// What the cache holds now, bytes.
  void set(std::uint64_t bytes);
  std::uint64_t bytes() const { return bytes_; }

 private:
  std::uint64_t bytes_ = 0;
};

/// What the live accounts hold together, bytes.
std::uint64_t held();

/// A cache's share of the budget: `fraction` of it, at most `cap` bytes.
std::uint64_t share(double fraction, std::uint64_t cap);

}  // namespace plume::memory
