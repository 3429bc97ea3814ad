#pragma once
/// The one parallel-for helper. All parallel loops in core go through it so that the thread
/// count of the RunContext is honoured. Work items must not depend on execution order.
#include <cstdint>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "util/run_context.h"
#include "util/thread_priority.h"

namespace plume {

/// The shared task arena for a thread count (created once, reused by every loop: creating an
/// arena per call costs more than many short loops do).
tbb::task_arena& taskArena(int threads);

/// Calls body(i) for i in [begin, end) on ctx.threads workers (0 = all). Polls cancellation
/// once per chunk of `grain` items; throws Cancelled after the loop if it was cancelled.
template <typename Body>
void parallelFor(const RunContext& ctx, std::int64_t begin, std::int64_t end, Body&& body, std::int64_t grain = 1) {
  if (end <= begin) return;
  auto run = [&] {
    tbb::parallel_for(tbb::blocked_range<std::int64_t>(begin, end, grain),
                      [&](const tbb::blocked_range<std::int64_t>& r) {
                        detail::noteLoopThread();
                        if (ctx.cancel.cancelled()) return;
                        for (std::int64_t i = r.begin(); i != r.end(); ++i) body(i);
                      });
  };
  if (ctx.threads == 1) {
    for (std::int64_t i = begin; i < end; ++i) {
      if ((i - begin) % grain == 0) ctx.cancel.check();
      body(i);
    }
  } else if (ctx.threads > 1) {
    taskArena(ctx.threads).execute(run);
  } else {
    run();
  }
  ctx.cancel.check();
}

}  // namespace plume
