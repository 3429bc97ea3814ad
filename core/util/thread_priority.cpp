#include "util/thread_priority.h"

#include <atomic>

#if defined(__linux__)
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

namespace plume {
namespace {

constexpr int kUnset = -1000;
std::atomic<int> gWorkerNice{kUnset};
thread_local bool tOurs = false;         // a thread of ours: its nice value is its own business
thread_local int tApplied = kUnset;      // the worker nice value this (TBB) thread took

void applyNice(int nice) {
#if defined(__linux__)
  setpriority(PRIO_PROCESS, id_t(syscall(SYS_gettid)), nice);
#else
  (void)nice;
#endif
}

}  // namespace

void setWorkerNice(int nice) { gWorkerNice.store(nice, std::memory_order_relaxed); }

void setThisThreadNice(int nice) {
  tOurs = true;
  applyNice(nice);
}

namespace detail {

void noteLoopThread() {
  if (tOurs) return;
  const int nice = gWorkerNice.load(std::memory_order_relaxed);
  if (nice == tApplied) return;
  tApplied = nice;
  if (nice != kUnset) applyNice(nice);
}

}  // namespace detail
}  // namespace plume
