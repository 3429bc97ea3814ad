#include "ui/gpu_worker.h"

#include <exception>
#include <future>

#include "ui/job.h"
#include "util/log.h"

namespace plume::ui {

GpuWorker::GpuWorker(std::unique_ptr<gpu::Context> context) : context_(std::move(context)) {
  std::promise<void> started;
  std::future<void> ready = started.get_future();
  thread_ = std::thread([this, &started] {
    setThisThreadNice(priority::kEdit);  // previews and timeline frames paint below the UI thread
    try {
      context_->makeCurrent();
      description_ = context_->describe();
      started.set_value();
    } catch (...) {
      started.set_exception(std::current_exception());
      return;
    }
    run();
    context_->doneCurrent();
  });
  try {
    ready.get();
  } catch (...) {
    thread_.join();
    throw;
  }
}

GpuWorker::~GpuWorker() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void GpuWorker::post(std::function<void()> job) {
  {
    std::lock_guard lock(mutex_);
    jobs_.push_back(std::move(job));
  }
  wake_.notify_one();
}

void GpuWorker::run() {
  for (;;) {
    std::function<void()> job;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
      if (jobs_.empty()) return;
      job = std::move(jobs_.front());
      jobs_.pop_front();
    }
    try {
      job();
    } catch (const std::exception& e) {
      log::error("GL worker job failed: {}", e.what());
    }
  }
}

}  // namespace plume::ui
