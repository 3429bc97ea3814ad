#include "cli/common.h"

#include <time.h>

#include <atomic>
#include <csignal>

#include <cstdio>
#include <iostream>

#include <unistd.h>

#include "util/frame_range.h"

namespace plume::cli {

void addCommand(CLI::App* sub, Globals& g, Action& selected, Action action) {
  sub->add_option("--threads", g.threads, "worker threads (0 = all)")->check(CLI::NonNegativeNumber);
  sub->add_option("--seed", g.seed, "random seed");
  sub->add_flag("--json", g.json, "print one JSON summary on stdout");
  sub->add_flag("-q,--quiet", g.quiet, "no progress on stderr");
  sub->add_flag("--progress-lines", g.progressLines, "progress as 'progress FRACTION STAGE' lines on stderr");
  sub->callback([&selected, action = std::move(action)] { selected = action; });
}

ProgressPrinter::ProgressPrinter(const Globals& g)
    : enabled_(!g.quiet || g.progressLines), tty_(isatty(fileno(stderr)) != 0), lines_(g.progressLines) {}

ProgressPrinter::~ProgressPrinter() {
  if (enabled_ && tty_ && !lines_ && !stage_.empty()) std::fprintf(stderr, "\n");
}

void ProgressPrinter::operator()(double fraction, std::string_view stage) {
  if (!enabled_) return;
  std::lock_guard lock(mutex_);
  auto now = std::chrono::steady_clock::now();
  if (lines_) {
    const bool next = stage != stage_ || fraction >= 1.0 || now - last_ >= std::chrono::milliseconds(200);
    if (!next) return;
    stage_ = std::string(stage);
    last_ = now;
    std::fprintf(stderr, "progress %.4f %s\n", fraction, stage_.c_str());
    std::fflush(stderr);
    return;
  }
  if (stage != stage_) {
    if (!stage_.empty() && tty_) std::fprintf(stderr, "\n");
    stage_ = std::string(stage);
    start_ = now;
    last_ = now - std::chrono::seconds(1);
    done_ = false;
  }
  const bool finished = fraction >= 1.0;
  if (done_ || (!finished && (!tty_ || now - last_ < std::chrono::milliseconds(200)))) return;
  last_ = now;
  double elapsed = std::chrono::duration<double>(now - start_).count();
  double eta = fraction > 0.01 ? elapsed * (1.0 - fraction) / fraction : 0.0;
  if (finished) {
    done_ = true;
    std::fprintf(stderr, "%s%-24s done in %.1fs%s", tty_ ? "\r" : "", stage_.c_str(), elapsed, tty_ ? "" : "\n");
  } else {
    std::fprintf(stderr, "\r%-24s %5.1f%%  %6.1fs elapsed  ETA %6.1fs", stage_.c_str(), 100.0 * fraction, elapsed, eta);
  }
  std::fflush(stderr);
}

namespace {

/// The token every command's context shares; the signal handler trips it through `flag`.
/// Never destroyed: a signal may arrive while static destructors run at exit, and the handler
/// must still find the flag alive.
CancelToken& processToken() {
  static CancelToken* token = new CancelToken;
  return *token;
}
std::atomic<bool>* gInterruptFlag = nullptr;
volatile std::sig_atomic_t gInterruptSignal = 0;

volatile std::sig_atomic_t gFirstSignalSecond = 0;

extern "C" void onInterrupt(int sig) {
  timespec now{};
  ::clock_gettime(CLOCK_MONOTONIC, &now);  // async-signal-safe
  const long second = long(now.tv_sec) + 1;  // + 1: never 0
  if (gInterruptSignal == 0) {
    gInterruptSignal = sig;
    gFirstSignalSecond = std::sig_atomic_t(second);
    if (gInterruptFlag) gInterruptFlag->store(true, std::memory_order_relaxed);  // lock-free: signal-safe
    return;
  }
  // A second signal ends the process at once — but not the same signal's copy a second later or
  // less (`timeout` and shells send it to the process and to its group).
  if (second - long(gFirstSignalSecond) >= 2) ::_exit(128 + sig);
}

}  // namespace

void installInterruptHandlers() {
  gInterruptFlag = processToken().flag();
  std::signal(SIGINT, onInterrupt);
  std::signal(SIGTERM, onInterrupt);
}

int interruptSignal() {
  return int(gInterruptSignal);
}

RunContext makeContext(const Globals& g, ProgressPrinter& progress) {
  RunContext ctx;
  ctx.cancel = processToken();
  ctx.threads = g.threads;
  ctx.seed = g.seed;
  ctx.progress = [&progress](double f, std::string_view s) { progress(f, s); };
  return ctx;
}

void emit(const Globals& g, const json::Json& summary, const std::string& text) {
  if (g.json)
    std::cout << summary.dump(1) << "\n";
  else
    std::cout << text;
}

std::vector<int> framesOrAll(const std::string& spec, int first, int last) {
  return spec.empty() ? FrameRange{first, last, 1}.frames() : parseFrameRange(spec).frames();
}

}  // namespace plume::cli
