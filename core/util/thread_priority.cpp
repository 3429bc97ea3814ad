#include "util/thread_priority.h"

#include <atomic>

#if defined(__linux__)
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

namespace plume {
namespace {

std::atomic<int> gWorkerNice{-1000};  // unset
thread_local bool tKnown = false;     // a thread of ours, or a TBB worker already lowered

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
  tKnown = true;
  applyNice(nice);
}

namespace detail {

void noteLoopThread() {
  if (tKnown) return;
  tKnown = true;
  const int nice = gWorkerNice.load(std::memory_order_relaxed);
  if (nice > -1000) applyNice(nice);
}

}  // namespace detail
}  // namespace plume
