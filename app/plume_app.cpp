// plume: the desktop authoring app. Parses options, then hands over to ui::runApp; all state,
// panels and GL live in ui/ and core/.
//
//   plume [PATH] [--size WxH] [--replay FILE [--report FILE]] [--screenshot FILE.png [--frames N]] [--ui-scale S]
//         [--memory-limit SIZE]
//
// PATH is a project folder, a scene or builtin:NAME. Exit codes: 0 ok, 2 usage, 3 a replay or
// screenshot run met an error, 4 no GL window / internal error.
#include <cstdio>
#include <string>
#include <string_view>

#include <fmt/format.h>

#include "ui/app.h"
#include "util/error.h"
#include "util/memory_budget.h"

namespace {

constexpr const char* kUsage =
    "usage: plume [PATH] [--size WxH] [--replay FILE [--report FILE]] [--screenshot FILE.png [--frames N]] [--ui-scale S]\n"
    "             [--memory-limit SIZE]\n"
    "  PATH              a project folder; or a scene file or folder, or builtin:NAME, to make a\n"
    "                    project for (the app offers it); default: nothing open\n"
    "  --size WxH        window size (default: the size it had last time, else 1600x960)\n"
    "  --replay FILE     drive the app from a replay (docs/app.md) and exit when it ends,\n"
    "                    printing the frame-timing report as JSON\n"
    "  --report FILE     also write the replay's report to FILE\n"
    "  --screenshot FILE once PATH has opened and the jobs are idle, save the window to FILE\n"
    "                    (PNG) and exit\n"
    "  --frames N        frames rendered before the screenshot (default 30)\n"
    "  --ui-scale S      scale the UI by S in [0.5, 4] (default: the monitor's content scale)\n"
    "  --memory-limit SIZE\n"
    "                    most memory the open shot may make Plume use, e.g. 8G (default: half of\n"
    "                    physical memory); the loaded frames and undo steps take shares of it\n";

int parseInt(std::string_view text, const char* option) {
  try {
    std::size_t used = 0;
    const int value = std::stoi(std::string(text), &used);
    if (used == text.size()) return value;
  } catch (const std::exception&) {
  }
  throw plume::UsageError(fmt::format("{} expects an integer, got '{}'", option, text));
}

plume::ui::AppOptions parseOptions(int argc, char** argv) {
  plume::ui::AppOptions options;
  bool sceneGiven = false;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    auto value = [&]() -> std::string_view {
      if (i + 1 >= argc) throw plume::UsageError(fmt::format("{} needs a value", arg));
      return argv[++i];
    };
    if (arg == "--screenshot") {
      options.screenshot = std::string(value());
    } else if (arg == "--frames") {
      options.screenshotFrames = parseInt(value(), "--frames");
      if (options.screenshotFrames < 1) throw plume::UsageError("--frames must be at least 1");
    } else if (arg == "--replay") {
      options.replay = std::string(value());
    } else if (arg == "--report") {
      options.replayReport = std::string(value());
    } else if (arg == "--memory-limit") {
      plume::memory::setBudget(plume::memory::parseSize(value()));
    } else if (arg == "--ui-scale") {
      const std::string text(value());
      char* end = nullptr;
      options.uiScale = std::strtof(text.c_str(), &end);
      if (end == text.c_str() || *end || !(options.uiScale >= 0.5f && options.uiScale <= 4.0f))
        throw plume::UsageError(fmt::format("--ui-scale expects a number in [0.5, 4], got '{}'", text));
    } else if (arg == "--size") {
      const std::string_view size = value();
      const std::size_t x = size.find('x');
      if (x == std::string_view::npos) throw plume::UsageError(fmt::format("--size expects WxH, got '{}'", size));
      options.width = parseInt(size.substr(0, x), "--size");
      options.height = parseInt(size.substr(x + 1), "--size");
      if (options.width < 320 || options.height < 240 || options.width > 16384 || options.height > 16384)
        throw plume::UsageError(fmt::format("--size {} is outside 320x240 .. 16384x16384", size));
    } else if (arg.starts_with("--")) {
      throw plume::UsageError(fmt::format("unknown option {}", arg));
    } else if (!sceneGiven) {
      options.path = std::string(arg);
      sceneGiven = true;
    } else {
      throw plume::UsageError(fmt::format("one path only; got '{}' and '{}'", options.path, arg));
    }
  }
  if (!options.replayReport.empty() && options.replay.empty()) throw plume::UsageError("--report needs --replay");
  if (!options.replay.empty() && !options.screenshot.empty())
    throw plume::UsageError("--replay and --screenshot do not go together (a replay takes screenshots itself)");
  return options;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::string_view(argv[i]) == "--help" || std::string_view(argv[i]) == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    }
  try {
    return plume::ui::runApp(parseOptions(argc, argv));
  } catch (const plume::UsageError& e) {
    std::fprintf(stderr, "plume: %s\n%s", e.what(), kUsage);
    return e.exitCode();
  } catch (const plume::Error& e) {
    std::fprintf(stderr, "plume: %s\n", e.what());
    return e.exitCode();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plume: internal error: %s\n", e.what());
    return 4;
  }
}
