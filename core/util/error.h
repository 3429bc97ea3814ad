#pragma once
/// Typed errors with context (file, frame, grid, JSON key path). Core throws; the front ends
/// catch at their boundary and map to exit codes (2 usage, 3 bad input, 4 internal) or dialogs.
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include <fmt/format.h>

namespace plume {

/// Where a problem was found. Every field is optional; the message names those that are set.
struct ErrorContext {
  std::string file;          ///< path of the offending file
  std::optional<int> frame;  ///< animation frame number
  std::string grid;          ///< volume grid name
  std::string key;           ///< JSON key path, e.g. "/volumes/0/grids/density"
};

/// Base of all Plume errors. `what()` is the full message including the context.
class Error : public std::runtime_error {
 public:
  Error(const std::string& message, ErrorContext ctx = {});
  const ErrorContext& context() const { return ctx_; }
  const std::string& message() const { return message_; }
  virtual int exitCode() const { return 4; }

 private:
  std::string message_;
  ErrorContext ctx_;
};

/// Bad user input: missing file, malformed scene, missing grid, NaN voxels... Exit code 3.
class InputError : public Error {
 public:
  using Error::Error;
  int exitCode() const override { return 3; }
};

/// Bad command-line usage. Exit code 2.
class UsageError : public Error {
 public:
  using Error::Error;
  int exitCode() const override { return 2; }
};

/// A broken invariant inside Plume (a bug). Exit code 4.
class InternalError : public Error {
 public:
  using Error::Error;
  int exitCode() const override { return 4; }
};

/// A job was cancelled through its CancelToken.
class Cancelled : public Error {
 public:
  Cancelled() : Error("cancelled") {}
  int exitCode() const override { return 130; }
};

/// Formats "what (file 'f', frame 3, grid 'density', key '/a/b')".
std::string formatWithContext(const std::string& message, const ErrorContext& ctx);

/// A library's message made fit to show: control characters and bytes outside printable ASCII
/// become '?', runs of whitespace one space, trimmed, at most `maxChars` characters ("…" after).
/// For text that comes from a library or a file, never for Plume's own messages.
std::string tidyMessage(std::string_view text, std::size_t maxChars = 300);

}  // namespace plume

/// Invariant check that prints both operands: PLUME_CHECK_OP(a, <, b).
#define PLUME_CHECK(cond)                                                                                          \
  do {                                                                                                             \
    if (!(cond)) throw ::plume::InternalError(fmt::format("check failed: {} ({}:{})", #cond, __FILE__, __LINE__)); \
  } while (0)
#define PLUME_CHECK_OP(a, op, b)                                                                                   \
  do {                                                                                                             \
    const auto& plume_a_ = (a);                                                                                    \
    const auto& plume_b_ = (b);                                                                                    \
    if (!(plume_a_ op plume_b_))                                                                                   \
      throw ::plume::InternalError(fmt::format("check failed: {} {} {} ({} vs {}) ({}:{})", #a, #op, #b, plume_a_, \
                                               plume_b_, __FILE__, __LINE__));                                     \
  } while (0)
