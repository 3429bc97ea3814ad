#pragma once
/// Previews of a rendered frame sequence: an animated GIF (OpenImageIO, always available) and an
/// MP4 (H.264 through Debian's `ffmpeg`, used only when it is installed). Both show the frames
/// composited over an opaque background, since neither format keeps a useful alpha channel;
/// the PNG/EXR sequences beside them keep it.
#include <filesystem>
#include <optional>
#include <vector>

#include <glm/vec3.hpp>

#include "util/image.h"
#include "util/run_context.h"

namespace plume::project {

struct VideoSettings {
  double fps = 24.0;                ///< playback rate, frames per second, > 0
  int maxSide = 512;                ///< GIF frames are downscaled to at most this side (px), ≥ 16; 0 = full size
  glm::vec3 background{1.0f};       ///< sRGB-encoded opaque background the frames are composited over
};

/// Writes an animated GIF of `frames` (8-bit sRGB PNG paths, straight alpha, all of one size),
/// atomically. Throws InputError naming a frame that cannot be read or differs in size.
void writeGif(const std::filesystem::path& out, const std::vector<std::filesystem::path>& frames,
              const VideoSettings& settings, const RunContext& ctx);

/// The `ffmpeg` executable on PATH, if any.
std::optional<std::filesystem::path> findFfmpeg();

/// Writes an H.264 MP4 (yuv420p, even dimensions) of `frames` with `ffmpeg`, atomically. Throws
/// InputError when ffmpeg is missing or fails (its last output lines in the message).
void writeMp4(const std::filesystem::path& out, const std::vector<std::filesystem::path>& frames,
              const VideoSettings& settings, const RunContext& ctx);

/// Flattens a straight-alpha sRGB image over `background` (sRGB), blending in linear light;
/// returns 3 channels.
Image flattenOver(const Image& straightSrgb, glm::vec3 background);

}  // namespace plume::project
