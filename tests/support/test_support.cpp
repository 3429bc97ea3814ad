#include "support/test_support.h"

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

#include <fmt/format.h>

namespace plume::test {

TempDir::TempDir(const std::string& tag) {
  static std::atomic<int> counter{0};
  path_ = std::filesystem::temp_directory_path() / fmt::format("{}-{}-{}", tag, ::getpid(), counter++);
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::optional<std::filesystem::path> sharedScene(const std::string& name) {
  std::filesystem::path p = std::filesystem::path(PLUME_SHARED_DIR) / "data" / "scenes" / name;
  if (!std::filesystem::exists(p / "scene.json")) {
    std::cerr << "SKIP: shared development data not found at " << p
              << " (a fresh clone has no ../shared); test skipped\n";
    return std::nullopt;
  }
  return p;
}

static std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CliResult runCli(const std::string& args) {
  TempDir tmp("plume-cli-run");
  std::string cmd = fmt::format("'{}' {} >'{}' 2>'{}'", PLUME_CLI_PATH, args, (tmp.path() / "out").string(),
                                (tmp.path() / "err").string());
  int status = std::system(cmd.c_str());
  CliResult r;
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(tmp.path() / "out");
  r.err = slurp(tmp.path() / "err");
  return r;
}

void writeFile(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
}

}  // namespace plume::test

namespace plume::test {

bool sanitized() {
  const char* v = std::getenv("PLUME_SANITIZED");
  return v && *v && std::string(v) != "0";
}

double slowdown() { return sanitized() ? 10.0 : 1.0; }

}  // namespace plume::test
