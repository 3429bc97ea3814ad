#include "util/error.h"

#include <algorithm>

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

std::string tidyMessage(std::string_view text, std::size_t maxChars) {
  std::string out;
  out.reserve(std::min(text.size(), maxChars + 4));
  bool space = false;
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v') {
      space = !out.empty();
      continue;
    }
    if (space) out += ' ';
    space = false;
    out += c >= 0x20 && c < 0x7f ? ch : '?';
    if (out.size() >= maxChars) {
      out += "…";
      return out;
    }
  }
  return out;
}

}  // namespace plume
