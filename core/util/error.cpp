#include "util/error.h"

namespace plume {

std::string formatWithContext(const std::string& message, const ErrorContext& ctx) {
  std::string where;
  auto add = [&](const std::string& part) {
    where += where.empty() ? "" : ", ";
    where += part;
  };
  if (!ctx.file.empty()) add(fmt::format("file '{}'", ctx.file));
  if (ctx.frame) add(fmt::format("frame {}", *ctx.frame));
  if (!ctx.grid.empty()) add(fmt::format("grid '{}'", ctx.grid));
  if (!ctx.key.empty()) add(fmt::format("key '{}'", ctx.key));
  return where.empty() ? message : fmt::format("{}: {}", where, message);
}

Error::Error(const std::string& message, ErrorContext ctx)
    : std::runtime_error(formatWithContext(message, ctx)), message_(message), ctx_(std::move(ctx)) {}

}  // namespace plume
