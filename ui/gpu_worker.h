#pragma once
/// A background thread that owns a GL context of the UI's share group (a hidden GLFW window
/// sharing objects with the main window) and runs GL jobs on it: uploads now, background
/// painting later. GL contexts are current on one thread at a time and Dear ImGui renders on
/// the main thread, so GL work off the main thread needs its own context; objects it creates
/// (textures, buffers, fences) are visible to the main context, and a job publishes a result
/// by inserting a gpu::Fence that the main thread polls before drawing with it
/// (docs/architecture.md, "GL contexts and threads").
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "gpu/context.h"

namespace plume::ui {

class GpuWorker {
 public:
  /// Starts the thread and makes `context` current on it (it must not be current anywhere).
  /// Throws GpuUnavailable when that fails; the context is then released on the calling thread.
  explicit GpuWorker(std::unique_ptr<gpu::Context> context);
  /// Runs the jobs already queued, stops the thread, then destroys the context on the calling
  /// thread (GLFW windows must be destroyed on the main thread).
  ~GpuWorker();
  GpuWorker(const GpuWorker&) = delete;
  GpuWorker& operator=(const GpuWorker&) = delete;

  /// Queues `job` to run on the worker thread with its context current. Jobs run in order;
  /// an exception escaping a job is logged and does not stop the worker. Thread-safe.
  void post(std::function<void()> job);

  /// The worker context's description, taken on the worker thread at start.
  const std::string& description() const { return description_; }

 private:
  void run();

  std::unique_ptr<gpu::Context> context_;
  std::string description_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> jobs_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace plume::ui
