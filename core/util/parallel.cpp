#include "util/parallel.h"

#include <map>
#include <memory>
#include <mutex>

namespace plume {

tbb::task_arena& taskArena(int threads) {
  static std::mutex mutex;
  static std::map<int, std::unique_ptr<tbb::task_arena>> arenas;
  std::lock_guard lock(mutex);
  auto& arena = arenas[threads];
  if (!arena) arena = std::make_unique<tbb::task_arena>(threads);
  return *arena;
}

}  // namespace plume
