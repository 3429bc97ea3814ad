#include "util/fs.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "util/error.h"

namespace plume::fs {
namespace {

void fsyncPath(const std::filesystem::path& p) {
  int fd = ::open(p.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

}  // namespace

void writeAtomically(const std::filesystem::path& target,
                     const std::function<void(const std::filesystem::path& tmp)>& write) {
  static std::atomic<unsigned> counter{0};
  std::filesystem::path dir = target.parent_path().empty() ? "." : target.parent_path();
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  std::filesystem::path tmp =
      dir / fmt::format(".{}.tmp{}-{}{}", target.stem().string(), ::getpid(), counter++, target.extension().string());
  try {
    write(tmp);
    fsyncPath(tmp);
    std::filesystem::rename(tmp, target);
    fsyncPath(dir);
  } catch (...) {
    std::filesystem::remove(tmp, ec);
    throw;
  }
}

void writeTextAtomically(const std::filesystem::path& target, std::string_view text) {
  writeAtomically(target, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out.write(text.data(), std::streamsize(text.size()));
    out.close();
    if (!out) throw InputError("cannot write file", {.file = target.string()});
  });
}

std::string readText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open file", {.file = path.string()});
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void createFolder(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw InputError(fmt::format("cannot create the folder: {}", ec ? ec.message() : "a file is in the way"),
                     {.file = dir.string()});
}

std::filesystem::path cacheDir() {
  if (const char* p = std::getenv("PLUME_CACHE_DIR"); p && *p) return p;
  if (const char* p = std::getenv("XDG_CACHE_HOME"); p && *p) return std::filesystem::path(p) / "plume";
  if (const char* p = std::getenv("HOME"); p && *p) return std::filesystem::path(p) / ".cache" / "plume";
  return std::filesystem::temp_directory_path() / "plume-cache";
}

}  // namespace plume::fs
