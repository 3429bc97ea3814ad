#pragma once
/// Thread priorities (Linux nice values, per thread). The app runs its UI thread at the normal
/// priority and its workers below it, so on a machine with few cores the jobs share what the UI
/// thread leaves (docs/architecture.md, "Threads and priorities"). TBB's worker threads are not
/// ours to create: every parallel loop (util/parallel.h) lowers a TBB worker to the worker nice
/// value the first time the worker runs one of its chunks. Without a call to setWorkerNice
/// nothing changes (the CLI and the tests).
namespace plume {

/// The nice value TBB's worker threads take (≥ 0 lowers them; unset: theirs is kept).
void setWorkerNice(int nice);
/// This thread's nice value (Linux; elsewhere nothing). Marks the thread as one of ours, so a
/// parallel loop it runs does not change it.
void setThisThreadNice(int nice);

namespace detail {
/// Called by parallelFor at the start of every chunk; cheap after the first call on a thread.
void noteLoopThread();
}  // namespace detail

}  // namespace plume
