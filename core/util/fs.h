#pragma once
/// Atomic file output: a non-zero exit never leaves a half-written file in place of a good one.
#include <filesystem>
#include <functional>
#include <string_view>

namespace plume::fs {

/// Calls write(tmp) with a temporary path in the target's folder that keeps the target's
/// extension (so format-by-extension writers work), fsyncs it and renames it over `target`.
/// On any exception the temporary is removed and the target is left untouched. The first write
/// into a folder removes the temporaries killed Plume processes left there (removeStaleTemporaries).
/// Plume replaces only regular files: a target that is a symbolic link, a directory, a device,
/// a fifo or a socket is refused before anything is written (symbolic links to folders along
/// the path are followed). Throws InputError naming the path — for those, and when the folder
/// cannot be created or written (exit 3).
void writeAtomically(const std::filesystem::path& target,
                     const std::function<void(const std::filesystem::path& tmp)>& write);

/// Throws InputError naming `target` unless it is absent or a regular file (see writeAtomically);
/// for writers that cannot go through writeAtomically.
void requireReplaceable(const std::filesystem::path& target);

/// Removes, in `dir`, the temporary files writeAtomically leaves when its process was killed
/// mid-write (`.NAME.tmpPID-N.EXT` whose process PID no longer runs). Returns how many.
int removeStaleTemporaries(const std::filesystem::path& dir);

/// Writes text atomically (temp file, fsync, rename).
void writeTextAtomically(const std::filesystem::path& target, std::string_view text);

/// Reads a whole file; throws InputError naming it when it cannot be read.
std::string readText(const std::filesystem::path& path);

/// Creates `dir` and its parents when missing; throws InputError naming the folder and the
/// reason (permissions, a file in the way, a read-only file system) when it cannot.
void createFolder(const std::filesystem::path& dir);

/// Per-user cache folder for Plume ($PLUME_CACHE_DIR, else $XDG_CACHE_HOME/plume, else ~/.cache/plume).
std::filesystem::path cacheDir();

}  // namespace plume::fs
