#include "util/memory_budget.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>

#include <fmt/format.h>

namespace plume::memory {
namespace {

std::atomic<std::uint64_t> gBudget{0};  // 0: the default
std::atomic<std::uint64_t> gHeld{0};    // by the live accounts

}  // namespace

std::uint64_t physicalBytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGESIZE);
  return pages > 0 && size > 0 ? std::uint64_t(pages) * std::uint64_t(size) : 0;
}

std::uint64_t budget() {
  const std::uint64_t set = gBudget.load(std::memory_order_relaxed);
  if (set > 0) return set;
  const std::uint64_t physical = physicalBytes();
  return physical > 0 ? physical / 2 : (std::uint64_t(4) << 30);
}

void setBudget(std::uint64_t bytes) {
  gBudget.store(bytes, std::memory_order_relaxed);
}

std::uint64_t parseSize(std::string_view text) {
  std::size_t i = 0;
  while (i < text.size() && (std::isdigit(static_cast<unsigned char>(text[i])) || text[i] == '.')) ++i;
  const std::string number(text.substr(0, i));
  std::string unit(text.substr(i));
  for (char& c : unit) c = char(std::toupper(static_cast<unsigned char>(c)));
  if (unit.size() > 1 && unit.back() == 'B') unit.pop_back();
  if (unit.size() > 1 && unit.back() == 'I') unit.pop_back();
  double value = 0.0;
  try {
    std::size_t used = 0;
    value = number.empty() ? 0.0 : std::stod(number, &used);
    if (used != number.size()) value = 0.0;
  } catch (const std::exception&) {
    value = 0.0;
  }
  const double scale = unit.empty() || unit == "B" ? 1.0
                       : unit == "K"               ? 1024.0
                       : unit == "M"               ? 1024.0 * 1024.0
                       : unit == "G"               ? 1024.0 * 1024.0 * 1024.0
                       : unit == "T"               ? 1024.0 * 1024.0 * 1024.0 * 1024.0
                                                   : 0.0;
  const double bytes = value * scale;
  if (!(bytes >= 1.0) || !std::isfinite(bytes) || bytes > 1.8e19)
    throw UsageError(fmt::format("'{}' is not a memory size (for example 2G, 512M, 1.5G)", text));
  return std::uint64_t(bytes);
}

std::string formatBytes(std::uint64_t bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB"};
  double v = double(bytes);
  int u = 0;
  while (v >= 1024.0 && u < 5) v /= 1024.0, ++u;
  return u == 0 ? fmt::format("{} B", bytes) : fmt::format("{:.3g} {}", v, units[u]);
}

void require(std::uint64_t bytes, std::string_view what, const ErrorContext& where) {
  const std::uint64_t limit = budget(), taken = held();
  if (bytes <= limit && taken <= limit - bytes) return;
  const std::string beside =
      taken == 0 ? "" : fmt::format(", of which loaded frames and undo steps hold {}", formatBytes(taken));
  throw InputError(fmt::format("{} needs {}, over the memory budget of {}{} (--memory-limit)", what, formatBytes(bytes),
                               formatBytes(limit), beside),
                   where);
}

void Account::set(std::uint64_t bytes) {
  if (bytes >= bytes_)
    gHeld.fetch_add(bytes - bytes_, std::memory_order_relaxed);
  else
    gHeld.fetch_sub(bytes_ - bytes, std::memory_order_relaxed);
  bytes_ = bytes;
}

std::uint64_t held() {
  return gHeld.load(std::memory_order_relaxed);
}

std::uint64_t share(double fraction, std::uint64_t cap) {
  return std::min(cap, std::uint64_t(fraction * double(budget())));
}

}  // namespace plume::memory
