#include "util/log.h"

#include <cstdio>
#include <mutex>

namespace plume::log {
namespace {

std::mutex gMutex;
Level gMinLevel = Level::Info;

void stderrSink(Level level, std::string_view message) {
  static const char* const kNames[] = {"debug", "info", "warning", "error"};
  std::fprintf(stderr, "[plume %s] %.*s\n", kNames[int(level)], int(message.size()), message.data());
}

Sink& sink() {
  static Sink s = stderrSink;
  return s;
}

}  // namespace

Sink setSink(Sink s) {
  std::lock_guard lock(gMutex);
  Sink old = std::move(sink());
  sink() = s ? std::move(s) : Sink(stderrSink);
  return old;
}

void setMinLevel(Level level) {
  std::lock_guard lock(gMutex);
  gMinLevel = level;
}

void write(Level level, std::string_view message) {
  std::lock_guard lock(gMutex);
  if (level < gMinLevel) return;
  sink()(level, message);
}

}  // namespace plume::log
