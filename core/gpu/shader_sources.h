#pragma once
/// The GLSL files of shaders/, compiled into the binary at build time (cmake/PlumeEmbed.cmake,
/// library plume_shaders), so nothing depends on the working directory.
#include <string_view>

namespace plume::embedded::shaders {

/// Returns the source of the embedded shader file `filename` (e.g. "fullscreen.vert.glsl"), or
/// an empty view when no such file was embedded.
std::string_view find(std::string_view filename);

}  // namespace plume::embedded::shaders
