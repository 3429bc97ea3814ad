#pragma once
/// A background CPU job for the app: runs a function on its own thread with a RunContext whose
/// progress it records and whose cancel token the UI trips. The UI thread polls it (never
/// waits); when the job ends it calls `wake` (the app's glfwPostEmptyEvent), so an app idling in
/// glfwWaitEvents shows the result at once. Destroying a job cancels it and joins the thread.
#include <chrono>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "util/run_context.h"
#include "util/thread_priority.h"

namespace plume::ui {

/// What a job reports while it runs.
struct JobProgress {
  double fraction = 0.0;  ///< of the current stage, [0, 1]
  std::string stage;      ///< the stage's name ("" before the first report)
};

/// The nice values of the app's threads (util/thread_priority.h): the UI thread first, then what
/// the artist waits for (an edit's retrain and preview, the features of the frame on screen, an
/// export's preparation), then the painted timeline, then the shot's features in the background.
/// TBB's workers run at kEdit.
namespace priority {
inline constexpr int kUi = 0, kEdit = 4, kSequence = 10, kBackground = 19;
}

template <class T>
class Job {
 public:
  using Fn = std::function<T(const RunContext&)>;

  /// Runs `fn` on its own thread at `nice` (priority::kEdit unless said).
  Job(std::string name, Fn fn, std::function<void()> wake = {}, int nice = priority::kEdit)
      : name_(std::move(name)), state_(std::make_shared<State>()) {
    RunContext ctx;
    ctx.cancel = cancel_;
    std::weak_ptr<State> weak = state_;
    ctx.progress = [weak](double fraction, std::string_view stage) {
      if (auto s = weak.lock()) {
        std::lock_guard lock(s->mutex);
        s->progress = {fraction, std::string(stage)};
      }
    };
    thread_ = std::thread([s = state_, fn = std::move(fn), ctx = std::move(ctx), wake = std::move(wake), nice] {
      setThisThreadNice(nice);
      std::optional<T> value;
      std::exception_ptr error;
      try {
        value.emplace(fn(ctx));
      } catch (...) {
        error = std::current_exception();
      }
      {
        std::lock_guard lock(s->mutex);
        s->value = std::move(value);
        s->error = error;
        s->done = true;
        s->finishedAt = std::chrono::steady_clock::now();
      }
      if (wake) wake();
    });
  }
  ~Job() {
    cancel_.cancel();
    if (thread_.joinable()) thread_.join();
  }
  Job(const Job&) = delete;
  Job& operator=(const Job&) = delete;

  const std::string& name() const { return name_; }
  void cancel() { cancel_.cancel(); }
  bool cancelled() const { return cancel_.cancelled(); }
  bool done() const {
    std::lock_guard lock(state_->mutex);
    return state_->done;
  }
  JobProgress progress() const {
    std::lock_guard lock(state_->mutex);
    return state_->progress;
  }
  /// When the job ended (valid once done()), to measure how soon the UI showed its result.
  std::chrono::steady_clock::time_point finishedAt() const {
    std::lock_guard lock(state_->mutex);
    return state_->finishedAt;
  }
  /// The result once done(): the value, or the job's exception rethrown. Call once.
  T take() {
    if (thread_.joinable()) thread_.join();
    std::lock_guard lock(state_->mutex);
    if (state_->error) std::rethrow_exception(state_->error);
    return std::move(*state_->value);
  }

 private:
  struct State {
    mutable std::mutex mutex;
    JobProgress progress;
    std::optional<T> value;
    std::exception_ptr error;
    bool done = false;
    std::chrono::steady_clock::time_point finishedAt;
  };
  std::string name_;
  CancelToken cancel_;
  std::shared_ptr<State> state_;
  std::thread thread_;
};

}  // namespace plume::ui
