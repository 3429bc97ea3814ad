#include "util/frame_range.h"

#include <charconv>

#include "util/error.h"

namespace plume {

std::vector<int> FrameRange::frames() const {
  std::vector<int> out;
  for (int f = first; f <= last; f += step) out.push_back(f);
  return out;
}

FrameRange parseFrameRange(const std::string& text) {
  std::vector<int> parts;
  std::size_t start = 0;
  while (true) {
    std::size_t colon = text.find(':', start);
    std::string part = text.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
    int v = 0;
    auto [ptr, ec] = std::from_chars(part.data(), part.data() + part.size(), v);
    if (part.empty() || ec != std::errc() || ptr != part.data() + part.size())
      throw UsageError(fmt::format("bad frame range '{}': expected A:B[:S] with integers", text));
    parts.push_back(v);
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  if (parts.size() > 3) throw UsageError(fmt::format("bad frame range '{}': expected A:B[:S]", text));
  FrameRange r{parts[0], parts.size() > 1 ? parts[1] : parts[0], parts.size() > 2 ? parts[2] : 1};
  if (r.step < 1) throw UsageError(fmt::format("bad frame range '{}': step must be ≥ 1", text));
  if (r.last < r.first) throw UsageError(fmt::format("bad frame range '{}': end is before start", text));
  return r;
}

}  // namespace plume
