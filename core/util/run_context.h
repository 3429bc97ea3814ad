#pragma once
/// What every long-running core function takes: thread count, seed, progress and cancellation.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string_view>

#include "util/error.h"

namespace plume {

/// Shared flag a UI or signal handler sets to stop a job; jobs poll it between work items.
class CancelToken {
 public:
  void cancel() { flag_->store(true, std::memory_order_relaxed); }
  bool cancelled() const { return flag_->load(std::memory_order_relaxed); }
  /// Throws Cancelled when cancel() was called.
  void check() const {
    if (cancelled()) throw Cancelled();
  }
  /// The shared flag itself, for a signal handler (a lock-free atomic store is signal-safe).
  std::atomic<bool>* flag() const { return flag_.get(); }

 private:
  std::shared_ptr<std::atomic<bool>> flag_ = std::make_shared<std::atomic<bool>>(false);
};

/// Progress callback: fraction in [0,1] of the current stage and the stage's name.
using ProgressFn = std::function<void(double fraction, std::string_view stage)>;

struct RunContext {
  int threads = 0;         ///< worker threads; 0 = all hardware threads
  std::uint64_t seed = 0;  ///< root seed; per-item randomness is hash(seed, frame, id)
  ProgressFn progress;     ///< optional; may be called from worker threads
  CancelToken cancel;      ///< polled between work items

  void report(double fraction, std::string_view stage) const {
    if (progress) progress(fraction, stage);
  }
};

}  // namespace plume
