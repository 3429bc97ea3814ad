#include "util/fs.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <set>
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

const char* kindOf(std::filesystem::file_type t) {
  switch (t) {
    case std::filesystem::file_type::directory: return "a folder";
    case std::filesystem::file_type::symlink: return "a symbolic link";
    case std::filesystem::file_type::block: return "a block device";
    case std::filesystem::file_type::character: return "a character device";
    case std::filesystem::file_type::fifo: return "a fifo";
    case std::filesystem::file_type::socket: return "a socket";
    default: return "not a regular file";
  }
}

/// The PID of a writeAtomically temporary's name `.STEM.tmpPID-N.EXT`, or 0.
long temporaryPid(const std::string& name) {
  if (name.size() < 8 || name[0] != '.') return 0;
  const std::size_t at = name.rfind(".tmp");
  if (at == std::string::npos || at == 0) return 0;
  std::size_t i = at + 4, digits = 0;
  long pid = 0;
  while (i < name.size() && name[i] >= '0' && name[i] <= '9' && digits < 10) pid = pid * 10 + (name[i++] - '0'), ++digits;
  if (digits == 0 || i >= name.size() || name[i] != '-') return 0;
  std::size_t j = i + 1, counter = 0;
  while (j < name.size() && name[j] >= '0' && name[j] <= '9') ++j, ++counter;
  if (counter == 0 || (j < name.size() && name[j] != '.')) return 0;
  return pid;
}

/// The first time this process writes into `dir`, removes what killed Plume processes left there
/// (removeStaleTemporaries): a rerun after a SIGKILL leaves its output folders clean. One
/// directory listing per folder per process.
void sweepOnce(const std::filesystem::path& dir) {
  static std::mutex mutex;
  static std::set<std::filesystem::path> swept;
  std::error_code ec;
  std::filesystem::path key = std::filesystem::absolute(dir, ec).lexically_normal();
  if (ec) key = dir;
  {
    const std::lock_guard lock(mutex);
    if (!swept.insert(key).second) return;
  }
  removeStaleTemporaries(dir);
}

}  // namespace

void requireReplaceable(const std::filesystem::path& target) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::symlink_status(target, ec);
  if (ec || st.type() == std::filesystem::file_type::not_found || st.type() == std::filesystem::file_type::regular)
    return;
  throw InputError(fmt::format("refusing to write over {}: Plume replaces only regular files", kindOf(st.type())),
                   {.file = target.string()});
}

void writeAtomically(const std::filesystem::path& target,
                     const std::function<void(const std::filesystem::path& tmp)>& write) {
  static std::atomic<unsigned> counter{0};
  requireReplaceable(target);
  std::filesystem::path dir = target.parent_path().empty() ? "." : target.parent_path();
  createFolder(dir);
  sweepOnce(dir);
  std::filesystem::path tmp =
      dir / fmt::format(".{}.tmp{}-{}{}", target.stem().string(), ::getpid(), counter++, target.extension().string());
  std::error_code ec;
  try {
    write(tmp);
    fsyncPath(tmp);
    std::filesystem::rename(tmp, target);
    fsyncPath(dir);
  } catch (const std::filesystem::filesystem_error& e) {
    std::filesystem::remove(tmp, ec);
    throw InputError(fmt::format("cannot write the file: {}", e.code().message()), {.file = target.string()});
  } catch (...) {
    std::filesystem::remove(tmp, ec);
    throw;
  }
}

int removeStaleTemporaries(const std::filesystem::path& dir) {
  std::error_code ec;
  int removed = 0;
  for (auto it = std::filesystem::directory_iterator(dir, ec); !ec && it != std::filesystem::directory_iterator();
       it.increment(ec)) {
    const long pid = temporaryPid(it->path().filename().string());
    if (pid <= 0 || pid == long(::getpid()) || !it->is_regular_file()) continue;
    if (::kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;  // its writer may still run
    std::error_code rm;
    if (std::filesystem::remove(it->path(), rm)) ++removed;
  }
  return removed;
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
