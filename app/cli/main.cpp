// plume-cli: the headless front end. Parses options, calls core, maps errors to exit codes
// (0 ok, 2 usage, 3 bad input, 4 internal). All work lives in core/; each command family is
// registered from its own file in app/cli/.
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <string>

#include "cli/common.h"
#include "util/error.h"
#include "util/log.h"
#include "util/memory_budget.h"

int main(int argc, char** argv) {
  using namespace plume::cli;
  CLI::App app{"plume-cli — painterly stroke transfer for participating media (headless pipeline)"};
  app.require_subcommand(1);
  Globals g;
  app.add_option("--threads", g.threads, "worker threads (0 = all)")->check(CLI::NonNegativeNumber);
  app.add_option("--seed", g.seed, "random seed");
  app.add_flag("--json", g.json, "print one JSON summary on stdout");
  app.add_flag("-q,--quiet", g.quiet, "no progress on stderr");
  std::string memoryLimit;
  app.add_option("--memory-limit", memoryLimit,
                 "most memory an input may make Plume allocate, e.g. 2G, 512M (default: half of physical memory)");

  Action selected;
  registerSceneCommands(app, g, selected);
  registerFeatureCommands(app, g, selected);
  registerProjectCommands(app, g, selected);
  registerRenderCommands(app, g, selected);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  if (!selected) return 2;
  installInterruptHandlers();
  if (!memoryLimit.empty()) {
    try {
      plume::memory::setBudget(plume::memory::parseSize(memoryLimit));
    } catch (const plume::Error& e) {
      std::fprintf(stderr, "plume-cli: --memory-limit: %s\n", e.what());
      return 2;
    }
  }
  try {
    if (g.json) plume::log::setMinLevel(plume::log::Level::Warning);
    return selected();
  } catch (const plume::Cancelled& e) {
    std::fprintf(stderr,
                 "\nplume-cli: interrupted (%s): stopped. Every file written so far is complete (each is written "
                 "whole or not at all); run the same command again to do the rest.\n",
                 interruptSignal() == SIGTERM ? "SIGTERM" : "SIGINT");
    return e.exitCode();
  } catch (const plume::Error& e) {
    std::fprintf(stderr, "\nplume-cli: error: %s\n", e.what());
    return e.exitCode();
  } catch (const std::filesystem::filesystem_error& e) {
    // Permissions, a full disk, a file where a folder should be: the environment, not a bug.
    std::string paths = e.path1().string();
    if (!e.path2().empty()) paths += "', '" + e.path2().string();
    std::fprintf(stderr, "\nplume-cli: error: '%s': %s\n", paths.c_str(), e.code().message().c_str());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\nplume-cli: internal error: %s\n", e.what());
    return 4;
  }
}
