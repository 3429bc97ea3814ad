#include "util/image.h"

#include <algorithm>
#include <cmath>

#include <OpenImageIO/imageio.h>

#include "util/error.h"
#include "util/fs.h"
#include "util/memory_budget.h"

namespace plume {

float linearToSrgb(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

float srgbToLinear(float v) {
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

Image readImage(const std::filesystem::path& path) {
  // 8-bit formats keep straight (unassociated) alpha, as painted: no premultiplication.
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path.string(), &config);
  if (!in) throw InputError(fmt::format("cannot read image: {}", OIIO::geterror()), {.file = path.string()});
  const OIIO::ImageSpec& spec = in->spec();
  // Sized by the file's header: checked before anything is allocated.
  if (spec.width < 1 || spec.height < 1 || spec.width > kMaxImageSide || spec.height > kMaxImageSide ||
      spec.nchannels < 1 || spec.nchannels > 64)
    throw InputError(fmt::format("the image's header says {}×{} pixels of {} channel(s); a damaged file?", spec.width,
                                 spec.height, spec.nchannels),
                     {.file = path.string()});
  memory::require(std::uint64_t(spec.width) * std::uint64_t(spec.height) * std::uint64_t(spec.nchannels) * 4,
                  fmt::format("reading a {}×{} image of {} channel(s)", spec.width, spec.height, spec.nchannels),
                  {.file = path.string()});
  Image img(spec.width, spec.height, spec.nchannels);
  img.channelNames.assign(spec.channelnames.begin(), spec.channelnames.end());
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, img.pixels.data()))
    throw InputError(fmt::format("cannot decode image: {}", in->geterror()), {.file = path.string()});
  in->close();
  return img;
}

void writeImage(const std::filesystem::path& path, const Image& image, bool encodeSrgb, bool fullFloat) {
  if (image.empty()) throw InternalError("writeImage: empty image for " + path.string());
  fs::writeAtomically(path, [&](const std::filesystem::path& tmp) {
    auto out = OIIO::ImageOutput::create(tmp.string());
    if (!out) throw InputError(fmt::format("no image writer: {}", OIIO::geterror()), {.file = path.string()});
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    const bool isFloatFormat = ext == ".exr" || ext == ".hdr";
    OIIO::TypeDesc type =
        isFloatFormat ? (fullFloat ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::HALF) : OIIO::TypeDesc::UINT8;
    OIIO::ImageSpec spec(image.width, image.height, image.channels, type);
    if (image.channelNames.size() == std::size_t(image.channels))
      spec.channelnames.assign(image.channelNames.begin(), image.channelNames.end());
    if (image.channels == 4 && image.channelNames.empty()) spec.alpha_channel = 3;
    if (ext == ".exr") spec.attribute("compression", "zip");
    if (!isFloatFormat) spec.attribute("oiio:UnassociatedAlpha", 1);
    std::vector<float> data = image.pixels;
    if (!isFloatFormat) {
      for (std::size_t i = 0; i < data.size(); ++i) {
        bool isAlpha = image.channels == 4 && i % 4 == 3;
        float v = data[i];
        if (!std::isfinite(v)) v = 0.0f;
        data[i] = (encodeSrgb && !isAlpha) ? linearToSrgb(v) : std::clamp(v, 0.0f, 1.0f);
      }
    }
    if (!out->open(tmp.string(), spec) || !out->write_image(OIIO::TypeDesc::FLOAT, data.data()) || !out->close())
      throw InputError(fmt::format("cannot write image: {}", out->geterror()), {.file = path.string()});
  });
}

}  // namespace plume
