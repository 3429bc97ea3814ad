#pragma once
/// Where Plume's resource folder (`resources/`: example projects, brushes) is at run time:
/// $PLUME_RESOURCES when set, else `../share/plume/resources` beside the executable (an
/// installed tree), else the source tree's `resources/` the binary was built from.
#include <filesystem>
#include <optional>

namespace plume {

/// The resource folder, or nullopt when none of the places above holds one.
std::optional<std::filesystem::path> resourceDir();

/// The example project bundled for `builtin:NAME` (resources/examples/NAME), or nullopt.
std::optional<std::filesystem::path> bundledExample(const std::string& builtinName);

}  // namespace plume
