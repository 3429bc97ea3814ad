#pragma once
/// `A:B[:S]` frame ranges (inclusive of A and B, step S ≥ 1), as every CLI command takes them.
#include <string>
#include <vector>

namespace plume {

struct FrameRange {
  int first = 0;
  int last = 0;
  int step = 1;
  std::vector<int> frames() const;
};

/// Parses "A:B[:S]" or a single frame "A". Throws UsageError naming the text.
FrameRange parseFrameRange(const std::string& text);

}  // namespace plume
