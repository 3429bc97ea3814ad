/// Thread priorities (util/thread_priority.h): with a worker nice value set, every TBB worker
/// that runs a chunk of a parallel loop is lowered to it, while the calling thread — one of ours,
/// marked by setThisThreadNice — keeps its own. Linux only (nice values are per thread there).
#include <doctest/doctest.h>

#include <mutex>
#include <set>
#include <thread>

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include "util/parallel.h"
#include "util/thread_priority.h"

namespace {

int niceOfThisThread() { return getpriority(PRIO_PROCESS, id_t(syscall(SYS_gettid))); }

}  // namespace

TEST_CASE("parallel loops lower TBB's workers to the worker nice value, never the caller") {
  if (std::thread::hardware_concurrency() < 2) return;  // no worker to see
  // On a thread of its own, so the test process's main thread keeps its priority.
  std::thread([] {
    plume::setThisThreadNice(2);
    plume::setWorkerNice(6);
    const auto self = std::this_thread::get_id();
    std::mutex mutex;
    std::set<int> workerNice, callerNice;
    plume::RunContext ctx;
    ctx.threads = 2;
    for (int round = 0; round < 50 && workerNice.empty(); ++round)
      plume::parallelFor(ctx, 0, 4096, [&](std::int64_t) {
        const int n = niceOfThisThread();
        std::lock_guard lock(mutex);
        (std::this_thread::get_id() == self ? callerNice : workerNice).insert(n);
        std::this_thread::yield();
      });
    CHECK(callerNice == std::set<int>{2});
    REQUIRE_MESSAGE(!workerNice.empty(), "no TBB worker ran a chunk in 50 loops");
    CHECK(workerNice == std::set<int>{6});
  }).join();
}
