#pragma once
/// Float images and their file I/O through OpenImageIO. Row 0 is the top row (as PNG/EXR).
#include <filesystem>
#include <string>
#include <vector>

namespace plume {

/// The largest image side Plume reads, writes or is asked for, pixels (a camera, an exemplar, a
/// file's header): 65,536 is already far beyond any render; larger is a damaged file.
inline constexpr int kMaxImageSide = 65536;

/// Interleaved float image. Colour values are linear unless a function says otherwise.
struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;
  std::vector<std::string> channelNames;  ///< optional, one per channel (EXR channel names)
  std::vector<float> pixels;              ///< width*height*channels, row-major, top row first

  Image() = default;
  Image(int w, int h, int c, float fill = 0.0f)
      : width(w), height(h), channels(c), pixels(std::size_t(w) * h * c, fill) {}

  float& at(int x, int y, int c) { return pixels[(std::size_t(y) * width + x) * channels + c]; }
  float at(int x, int y, int c) const { return pixels[(std::size_t(y) * width + x) * channels + c]; }
  bool empty() const { return pixels.empty(); }
};

/// Reads any format OpenImageIO knows. 8-bit formats' alpha stays straight (unassociated), as
/// painted; write the same way. Throws InputError naming the file.
Image readImage(const std::filesystem::path& path);

/// Writes by extension (.png: 8-bit, .exr: half unless `fullFloat`, .tif...), atomically.
/// For 8-bit formats values are clamped to [0,1] and, when `encodeSrgb`, sRGB-encoded first.
void writeImage(const std::filesystem::path& path, const Image& image, bool encodeSrgb = false, bool fullFloat = false);

/// sRGB transfer functions.
float linearToSrgb(float v);
float srgbToLinear(float v);

}  // namespace plume
