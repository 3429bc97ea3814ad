#pragma once
/// Checks shared by the feature tests.
#include <doctest/doctest.h>

#include <cmath>

#include "features/frame_features.h"
#include "util/run_context.h"

namespace plume::test {

/// The tests run on two worker threads (the CI machine's cores).
inline RunContext testContext() {
  RunContext ctx;
  ctx.threads = 2;
  return ctx;
}

/// Every channel of a frame is free of NaN and Inf (reported per channel).
inline void checkChannelsFinite(const features::FrameFeatures& f) {
  for (const auto& [channel, values] : f.channels) {
    const std::string& name = channel;  // doctest's macros are lambdas: clang 14 cannot capture bindings
    std::size_t bad = 0;
    for (float v : values) bad += std::isfinite(v) ? 0 : 1;
    INFO("channel " << name);
    CHECK(bad == 0);
  }
}

}  // namespace plume::test
