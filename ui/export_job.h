#pragma once
/// Exporting a shot from the app: the project's trained style is written to PROJECT/style.json,
/// then `plume-cli render PROJECT …` runs as a child process — so an export is, by construction,
/// exactly what `plume-cli render` of the saved project makes (the same program, the same files),
/// and a crash or a GL problem in the render cannot take the app, or the artist's work, with it.
/// Its progress comes from the child's `--progress-lines`; cancel sends it SIGTERM.
#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "learn/style.h"
#include "ui/job.h"

namespace plume::ui {

struct ExportSettings {
  int first = 1, last = 1;        ///< frames, inclusive
  int canvasWidth = 1024;         ///< pixels; the height follows the shot's aspect
  bool exr = true;                ///< frames/frame_NNNN.exr beside the PNGs
  bool gif = true;                ///< animation.gif
  bool mp4 = false;               ///< animation.mp4 (needs ffmpeg on PATH)
  std::filesystem::path out;      ///< the output folder
};

/// The plume-cli beside the running program (or $PLUME_CLI when set).
std::filesystem::path cliPath();
/// True when ffmpeg is on PATH (MP4 export).
bool haveFfmpeg();
/// The arguments of the export's `plume-cli render` (without the program).
std::vector<std::string> exportArguments(const std::filesystem::path& project, const ExportSettings& settings);
/// The same as one shell line, for the artist to copy.
std::string exportCommandLine(const std::filesystem::path& project, const ExportSettings& settings);

class ExportJob {
 public:
  /// Writes `style` to PROJECT/style.json and starts the render (on a thread of its own).
  ExportJob(std::filesystem::path project, std::shared_ptr<const learn::Style> style, ExportSettings settings,
            std::function<void()> wake = {});
  /// Stops the render when it still runs, and waits for it.
  ~ExportJob();
  ExportJob(const ExportJob&) = delete;
  ExportJob& operator=(const ExportJob&) = delete;

  void cancel();
  bool done() const;
  /// 0 when the render succeeded; else the child's exit code (or −signal), or −1 when it could not
  /// start (error() says why).
  int exitCode() const;
  /// The child's last lines of stderr that were not progress, or why it could not start.
  std::string error() const;
  JobProgress progress() const;
  /// Seconds since the start and the estimated remaining ones (0 when unknown).
  double elapsed() const;
  double remaining() const;
  const ExportSettings& settings() const { return settings_; }
  bool cancelled() const;

 private:
  void run(std::shared_ptr<const learn::Style> style);
  void readProgress(int fd);

  std::filesystem::path project_;
  ExportSettings settings_;
  std::function<void()> wake_;
  std::chrono::steady_clock::time_point started_;
  mutable std::mutex mutex_;
  JobProgress progress_;
  std::chrono::steady_clock::time_point stageStart_;
  std::vector<std::string> lines_;
  int pid_ = 0;
  int exitCode_ = -1;
  bool done_ = false;
  bool cancelled_ = false;
  std::string error_;
  std::thread thread_;
};

}  // namespace plume::ui
