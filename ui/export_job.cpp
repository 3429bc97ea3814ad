#include "ui/export_job.h"

#include <csignal>
#include <cstdlib>
#include <cstring>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include "util/log.h"

extern char** environ;

namespace plume::ui {
namespace {

using Clock = std::chrono::steady_clock;

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

std::filesystem::path cliPath() {
  if (const char* p = std::getenv("PLUME_CLI"); p && *p) return p;
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path("plume-cli") : self.parent_path() / "plume-cli";
}

bool haveFfmpeg() { return std::system("command -v ffmpeg >/dev/null 2>&1") == 0; }

std::vector<std::string> exportArguments(const std::filesystem::path& project, const ExportSettings& s) {
  std::vector<std::string> a = {"render",  project.string(), "--frames", fmt::format("{}:{}", s.first, s.last),
                                "--out",   s.out.string(),   "--canvas", std::to_string(s.canvasWidth)};
  if (!s.exr) a.push_back("--no-exr");
  if (!s.gif) a.push_back("--no-gif");
  if (s.mp4) {
    a.push_back("--video");
    a.push_back((s.out / "animation.mp4").string());
  }
  return a;
}

std::string exportCommandLine(const std::filesystem::path& project, const ExportSettings& s) {
  std::string line = "plume-cli";
  for (const std::string& a : exportArguments(project, s)) line += " " + (a.find_first_of(" '\"$") == std::string::npos ? a : quoted(a));
  return line;
}

ExportJob::ExportJob(std::filesystem::path project, std::shared_ptr<const learn::Style> style, ExportSettings settings,
                     std::function<void()> wake)
    : project_(std::move(project)), settings_(std::move(settings)), wake_(std::move(wake)), started_(Clock::now()),
      stageStart_(started_) {
  thread_ = std::thread([this, style = std::move(style)] { run(style); });
}

ExportJob::~ExportJob() {
  cancel();
  if (thread_.joinable()) thread_.join();
}

void ExportJob::cancel() {
  std::lock_guard lock(mutex_);
  if (done_) return;
  cancelled_ = true;
  if (pid_ > 0) ::kill(pid_, SIGTERM);
}

bool ExportJob::done() const {
  std::lock_guard lock(mutex_);
  return done_;
}

bool ExportJob::cancelled() const {
  std::lock_guard lock(mutex_);
  return cancelled_;
}

int ExportJob::exitCode() const {
  std::lock_guard lock(mutex_);
  return exitCode_;
}

std::string ExportJob::error() const {
  std::lock_guard lock(mutex_);
  if (!error_.empty()) return error_;
  std::string out;
  for (const std::string& l : lines_) out += (out.empty() ? "" : "\n") + l;
  return out;
}

JobProgress ExportJob::progress() const {
  std::lock_guard lock(mutex_);
  return progress_;
}

double ExportJob::elapsed() const { return std::chrono::duration<double>(Clock::now() - started_).count(); }

double ExportJob::remaining() const {
  std::lock_guard lock(mutex_);
  const double inStage = std::chrono::duration<double>(Clock::now() - stageStart_).count();
  const double f = progress_.fraction;
  // The render's last stage (strokes and painting) is most of it; estimate from that stage.
  return f > 0.02 && f < 1.0 ? inStage * (1.0 - f) / f : 0.0;
}

void ExportJob::readProgress(int fd) {
  std::string buffer;
  char chunk[4096];
  for (ssize_t n; (n = ::read(fd, chunk, sizeof chunk)) > 0;) {
    buffer.append(chunk, std::size_t(n));
    for (std::size_t nl; (nl = buffer.find('\n')) != std::string::npos;) {
      const std::string line = buffer.substr(0, nl);
      buffer.erase(0, nl + 1);
      std::lock_guard lock(mutex_);
      if (line.rfind("progress ", 0) == 0) {
        const std::size_t space = line.find(' ', 9);
        const std::string stage = space == std::string::npos ? "" : line.substr(space + 1);
        if (stage != progress_.stage) stageStart_ = Clock::now();
        progress_ = {std::atof(line.c_str() + 9), stage};
      } else if (!line.empty()) {
        lines_.push_back(line);
        if (lines_.size() > 30) lines_.erase(lines_.begin());
      }
    }
  }
}

void ExportJob::run(std::shared_ptr<const learn::Style> style) {
  auto finish = [&](int code, std::string why) {
    {
      std::lock_guard lock(mutex_);
      exitCode_ = code;
      if (!why.empty()) error_ = std::move(why);
      done_ = true;
      pid_ = 0;
    }
    if (wake_) wake_();
  };
  try {
    learn::saveStyle(*style, project_ / "style.json");
  } catch (const std::exception& e) {
    return finish(-1, fmt::format("could not write the style: {}", e.what()));
  }
  std::vector<std::string> args = exportArguments(project_, settings_);
  args.insert(args.begin(), cliPath().string());
  args.push_back("--progress-lines");
  args.push_back("-q");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  int pipeFd[2];
  if (::pipe(pipeFd) != 0) return finish(-1, std::string("cannot make a pipe: ") + std::strerror(errno));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipeFd[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipeFd[0]);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  int rc;
  {
    std::lock_guard lock(mutex_);
    rc = cancelled_ ? ECANCELED : posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    if (rc == 0) pid_ = pid;
  }
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipeFd[1]);
  if (rc != 0) {
    ::close(pipeFd[0]);
    return finish(-1, rc == ECANCELED ? "cancelled" : fmt::format("cannot run {}: {}", args[0], std::strerror(rc)));
  }
  log::info("export: {}", exportCommandLine(project_, settings_));
  readProgress(pipeFd[0]);
  ::close(pipeFd[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  finish(WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status), "");
}

}  // namespace plume::ui
