#pragma once
// What every plume-cli command shares: the global options, progress on stderr, the RunContext,
// and the summary printer. Commands register themselves with CLI11 and hand main an action.
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

#include "util/json_reader.h"
#include "util/run_context.h"

namespace plume::cli {

struct Globals {
  int threads = 0;
  std::uint64_t seed = 0;
  bool json = false;
  bool quiet = false;
  /// Machine-readable progress: `progress FRACTION STAGE` lines on stderr (the app's exports).
  bool progressLines = false;
};

/// The command main runs after a successful parse (so its errors reach main's handler).
using Action = std::function<int()>;

/// Adds the global options to a sub-command (they are accepted before and after its name) and
/// makes `action` the command's work.
void addCommand(CLI::App* sub, Globals& g, Action& selected, Action action);

/// Progress on stderr: one line per stage with an ETA, updated in place at most 5 times a
/// second on a terminal; elsewhere (logs, CI) only each stage's completion line. With
/// --progress-lines instead `progress FRACTION STAGE` lines, at most 5 a second and at each
/// stage's end, for a program reading them.
class ProgressPrinter {
 public:
  explicit ProgressPrinter(const Globals& g);
  ~ProgressPrinter();
  void operator()(double fraction, std::string_view stage);

 private:
  bool enabled_;
  bool tty_;
  bool lines_;
  bool done_ = false;
  std::mutex mutex_;
  std::string stage_;
  std::chrono::steady_clock::time_point start_, last_;
};

/// A RunContext with the globals' threads and seed reporting to `progress`.
/// The command's context: threads, seed, progress, and the process's interrupt token (SIGINT
/// and SIGTERM cancel it; see installInterruptHandlers).
RunContext makeContext(const Globals& g, ProgressPrinter& progress);

/// Makes SIGINT and SIGTERM cancel the commands' RunContext (the work stops at its next cancel
/// check and exits 130 with a message); a second signal, two seconds or more after the first, ends
/// the process at once (copies of the first that arrive with it are ignored).
void installInterruptHandlers();

/// The signal that cancelled the process's work, 0 when none did.
int interruptSignal();

/// Prints the JSON summary (--json) or the text.
void emit(const Globals& g, const json::Json& summary, const std::string& text);

/// Frames of `spec` (A:B[:S]) or, when empty, every frame from first to last.
std::vector<int> framesOrAll(const std::string& spec, int first, int last);

// Registration of each command family (one file each).
void registerSceneCommands(CLI::App& app, Globals& g, Action& selected);
void registerFeatureCommands(CLI::App& app, Globals& g, Action& selected);
void registerProjectCommands(CLI::App& app, Globals& g, Action& selected);
void registerRenderCommands(CLI::App& app, Globals& g, Action& selected);

}  // namespace plume::cli
