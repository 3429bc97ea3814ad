#include "features/feature_io.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfThreading.h>

#include "util/fs.h"
#include "util/hash.h"
#include "util/image.h"

namespace plume::features {
namespace {

using json::Json;

/// OpenEXR's decoding threads: its global pool, made once with a thread per core when nothing
/// (OpenImageIO) has made one.
int exrThreads() {
  static const int threads = [] {
    if (Imf::globalThreadCount() == 0) Imf::setGlobalThreadCount(int(std::max(1u, std::thread::hardware_concurrency())));
    return Imf::globalThreadCount();
  }();
  return threads;
}

/// zlib level of the feature images: 1 writes a 512² frame's 30 float channels about 4× faster
/// than the default 6 for files about 5 % larger (float data barely compresses).
int kFeatureZipLevel = 1;

/// Piecewise-linear colour map through evenly spaced control colours.
glm::dvec3 lookup(const std::vector<glm::dvec3>& stops, double t) {
  t = std::clamp(t, 0.0, 1.0) * double(stops.size() - 1);
  std::size_t i = std::min(stops.size() - 2, std::size_t(t));
  double f = t - double(i);
  return stops[i] * (1.0 - f) + stops[i + 1] * f;
}

/// Perceptually ordered sequential map (dark blue → teal → yellow, after viridis).
const std::vector<glm::dvec3> kSequential = {
    {0.267, 0.005, 0.329}, {0.229, 0.322, 0.546}, {0.128, 0.567, 0.551}, {0.369, 0.789, 0.383}, {0.993, 0.906, 0.144}};
/// Diverging map (blue ← white → red) for signed channels.
const std::vector<glm::dvec3> kDiverging = {
    {0.230, 0.299, 0.754}, {0.706, 0.796, 0.965}, {0.865, 0.865, 0.865}, {0.957, 0.733, 0.620}, {0.706, 0.016, 0.150}};

double percentile(std::vector<float> v, double q) {
  if (v.empty()) return 0.0;
  std::size_t k = std::min(v.size() - 1, std::size_t(q * double(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  return v[k];
}

/// Finite values of a channel inside the mask (everything when the frame has no mask or the
/// mask is empty).
std::vector<float> maskedValues(const FrameFeatures& f, const std::vector<float>& values) {
  std::vector<float> out;
  const std::vector<float>* mask = f.has("mask") ? &f.channel("mask") : nullptr;
  for (std::size_t i = 0; i < values.size(); ++i)
    if (std::isfinite(values[i]) && (!mask || (*mask)[i] > 0.5f)) out.push_back(values[i]);
  if (out.empty())
    for (float v : values)
      if (std::isfinite(v)) out.push_back(v);
  return out;
}

}  // namespace

std::filesystem::path featureImagePath(const std::filesystem::path& dir, int frame) {
  return dir / fmt::format("features_{:04d}.exr", frame);
}

std::filesystem::path featureMetadataPath(const std::filesystem::path& dir, int frame) {
  return dir / fmt::format("features_{:04d}.json", frame);
}

std::filesystem::path featurePreviewPath(const std::filesystem::path& dir, const std::string& view, int frame) {
  return dir / fmt::format("preview_{}_{:04d}.png", view, frame);
}

void writeFeatureFrame(const std::filesystem::path& dir, const FrameFeatures& f, const Json& metadata) {
  if (f.channels.empty()) throw InternalError(fmt::format("frame {} has no feature channels", f.frame));
  std::vector<std::string> names;
  for (const auto& [name, values] : f.channels) {
    if (values.size() != std::size_t(f.width) * f.height)
      throw InternalError(
          fmt::format("feature channel '{}' has {} values for {}×{}", name, values.size(), f.width, f.height));
    names.push_back(name);
  }
  const std::filesystem::path exr = featureImagePath(dir, f.frame);
  // Straight from the channels' buffers (no interleaved copy), compressed by OpenEXR's threads.
  fs::writeAtomically(exr, [&](const std::filesystem::path& tmp) {
    try {
      Imf::Header header(f.width, f.height);
      header.compression() = Imf::ZIP_COMPRESSION;
      header.zipCompressionLevel() = kFeatureZipLevel;
      for (const std::string& name : names) header.channels().insert(name, Imf::Channel(Imf::FLOAT));
      Imf::OutputFile file(tmp.c_str(), header, exrThreads());
      Imf::FrameBuffer buffer;
      for (const auto& [name, values] : f.channels)
        buffer.insert(name, Imf::Slice(Imf::FLOAT, const_cast<char*>(reinterpret_cast<const char*>(values.data())),
                                       sizeof(float), sizeof(float) * std::size_t(f.width)));
      file.setFrameBuffer(buffer);
      file.writePixels(f.height);
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      throw InputError(fmt::format("cannot write the feature image: {}", e.what()), {.file = exr.string(), .frame = f.frame});
    }
  });
  Json meta = metadata;
  meta["frame"] = f.frame;
  meta["width"] = f.width;
  meta["height"] = f.height;
  meta["channels"] = names;
  meta["timings_s"] = {
      {"load", f.timings.load},         {"prepare", f.timings.prepare}, {"camera_depth", f.timings.cameraDepth},
      {"shadows", f.timings.shadows},   {"ambient", f.timings.ambient}, {"sources", f.timings.sources},
      {"surfaces", f.timings.surfaces}, {"march", f.timings.march},     {"screen", f.timings.screen},
      {"total", f.timings.total}};
  fs::writeTextAtomically(featureMetadataPath(dir, f.frame), meta.dump(1));
}

FrameFeatures readFeatureFrame(const std::filesystem::path& dir, int frame, Json* metadata,
                               const std::set<std::string>* layers) {
  const std::filesystem::path exr = featureImagePath(dir, frame);
  if (!std::filesystem::exists(exr)) throw InputError("feature image is missing", {.file = exr.string(), .frame = frame});
  Json meta = json::parseFile(featureMetadataPath(dir, frame), json::kFeatureMetadata);
  FrameFeatures f;
  f.frame = frame;
  // OpenEXR decodes straight into a buffer per channel (no interleaved copy to split again).
  try {
    Imf::InputFile file(exr.c_str(), exrThreads());
    const Imath::Box2i window = file.header().dataWindow();
    f.width = window.max.x - window.min.x + 1;
    f.height = window.max.y - window.min.y + 1;
    const std::size_t n = std::size_t(f.width) * std::size_t(f.height);
    Imf::FrameBuffer buffer;
    for (auto it = file.header().channels().begin(); it != file.header().channels().end(); ++it) {
      if (it.channel().xSampling != 1 || it.channel().ySampling != 1)
        throw InputError(fmt::format("feature channel '{}' is subsampled", it.name()), {.file = exr.string(), .frame = frame});
      if (layers && !layers->count(it.name())) continue;
      std::vector<float>& v = f.channels[it.name()];
      v.resize(n);
      // OpenEXR addresses the slice from the data window's origin.
      char* origin = reinterpret_cast<char*>(v.data()) -
                     (std::ptrdiff_t(window.min.x) + std::ptrdiff_t(window.min.y) * f.width) * std::ptrdiff_t(sizeof(float));
      buffer.insert(it.name(), Imf::Slice(Imf::FLOAT, origin, sizeof(float), sizeof(float) * std::size_t(f.width)));
    }
    file.setFrameBuffer(buffer);
    file.readPixels(window.min.y, window.max.y);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(fmt::format("cannot read the feature image: {}", e.what()), {.file = exr.string(), .frame = frame});
  }
  if (meta.value("width", 0) != f.width || meta.value("height", 0) != f.height)
    throw InputError("feature metadata does not match the image size",
                     {.file = featureMetadataPath(dir, frame).string(), .frame = frame});
  if (metadata) *metadata = std::move(meta);
  return f;
}

ColorMap colorMapFor(const std::string& channel) {
  for (const char* signedPrefix :
       {"apparent_normal", "gaussian_curvature", "mean_curvature", "apparent_relative_velocity_u",
        "apparent_relative_velocity_v", "silhouette_distance", "intensity_astar", "intensity_bstar"})
    if (channel.rfind(signedPrefix, 0) == 0) return ColorMap::Diverging;
  return ColorMap::Sequential;
}

PreviewRange previewRange(const FrameFeatures& f, const std::string& channel) {
  std::vector<float> inside = maskedValues(f, f.channel(channel));
  PreviewRange r{.map = colorMapFor(channel), .lo = percentile(inside, 0.01), .hi = percentile(inside, 0.99)};
  if (r.map == ColorMap::Diverging) {
    const double m = std::max(std::abs(r.lo), std::abs(r.hi));
    r.lo = -m;
    r.hi = m;
  }
  if (!(r.hi > r.lo)) r.hi = r.lo + 1.0;
  return r;
}

glm::dvec3 colorMapColor(ColorMap map, double t) {
  return lookup(map == ColorMap::Diverging ? kDiverging : kSequential, t);
}

Image previewChannel(const FrameFeatures& f, const std::string& channel) {
  const std::vector<float>& values = f.channel(channel);
  const PreviewRange r = previewRange(f, channel);
  const double span = r.hi - r.lo;
  Image img(f.width, f.height, 3);
  for (std::size_t i = 0; i < values.size(); ++i) {
    double v = std::isfinite(values[i]) ? values[i] : r.lo;
    glm::dvec3 c = colorMapColor(r.map, (v - r.lo) / span);
    for (int k = 0; k < 3; ++k) img.pixels[i * 3 + k] = float(c[k]);
  }
  return img;
}

Image previewIntensity(const FrameFeatures& f) {
  const auto& r = f.channel("intensity_r");
  const auto& g = f.channel("intensity_g");
  const auto& b = f.channel("intensity_b");
  std::vector<float> lum(r.size());
  for (std::size_t i = 0; i < r.size(); ++i) lum[i] = 0.2126f * r[i] + 0.7152f * g[i] + 0.0722f * b[i];
  double white = percentile(maskedValues(f, lum), 0.99);
  double exposure = white > 0.0 ? 1.0 / white : 1.0;
  Image img(f.width, f.height, 3);
  for (std::size_t i = 0; i < r.size(); ++i) {
    // Reinhard on luminance, hue kept: the 99th-percentile luminance maps to 0.5.
    const double l = std::max(0.0, double(lum[i]) * exposure);
    const double scale = l > 0.0 ? (l / (1.0 + l)) / l * exposure : 0.0;
    const float rgb[3] = {r[i], g[i], b[i]};
    for (int k = 0; k < 3; ++k) img.pixels[i * 3 + k] = linearToSrgb(float(std::max(0.0, double(rgb[k]) * scale)));
  }
  return img;
}

Image previewBasis(const FrameFeatures& f, const std::string& basis, int length) {
  const std::vector<float>& vx = f.channel(basis + ".x");
  const std::vector<float>& vy = f.channel(basis + ".y");
  const int W = f.width, H = f.height;
  const std::vector<float>* mask = f.has("mask") ? &f.channel("mask") : nullptr;
  std::vector<float> noise(vx.size());
  for (std::size_t i = 0; i < noise.size(); ++i) noise[i] = float(double(mix64(i + 0x9E37u) >> 11) * 0x1.0p-53);
  // Bilinear sample of the field at (x, y) in pixel-centre coordinates, screen y down.
  auto field = [&](double x, double y, double& dx, double& dy) {
    x = std::clamp(x, 0.0, double(W - 1));
    y = std::clamp(y, 0.0, double(H - 1));
    const int x0 = std::min(int(x), W - 2 < 0 ? 0 : W - 2), y0 = std::min(int(y), H - 2 < 0 ? 0 : H - 2);
    const int x1 = std::min(x0 + 1, W - 1), y1 = std::min(y0 + 1, H - 1);
    const double fx = x - x0, fy = y - y0;
    auto at = [&](const std::vector<float>& v, int i, int j) { return double(v[std::size_t(j) * W + i]); };
    auto lerp = [&](const std::vector<float>& v) {
      return (at(v, x0, y0) * (1 - fx) + at(v, x1, y0) * fx) * (1 - fy) +
             (at(v, x0, y1) * (1 - fx) + at(v, x1, y1) * fx) * fy;
    };
    dx = lerp(vx);
    dy = -lerp(vy);  // y up → rows down
  };
  Image img(W, H, 3);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      double sum = 0.0, count = 0.0;
      for (int dir : {1, -1}) {
        double px = x, py = y;
        for (int s = 0; s < length; ++s) {
          const int ix = int(std::lround(px)), iy = int(std::lround(py));
          if (ix < 0 || iy < 0 || ix >= W || iy >= H) break;
          if (s > 0 || dir == 1) {
            sum += noise[std::size_t(iy) * W + ix];
            count += 1.0;
          }
          double dx, dy;
          field(px, py, dx, dy);
          double mx, my;  // midpoint step (RK2)
          field(px + 0.5 * dir * dx, py + 0.5 * dir * dy, mx, my);
          const double n = std::hypot(mx, my);
          if (!(n > 1e-6)) break;
          px += dir * mx / n;
          py += dir * my / n;
        }
      }
      const std::size_t p = std::size_t(y) * W + x;
      double v = count > 0 ? sum / count : 0.5;
      v = std::clamp(0.5 + (v - 0.5) * 2.5, 0.0, 1.0);  // restore contrast lost by averaging
      const double angle = std::atan2(double(vy[p]), double(vx[p]));
      const double hue = (angle < 0 ? angle + 2.0 * M_PI : angle) / (2.0 * M_PI) * 6.0;
      const double len = std::hypot(double(vx[p]), double(vy[p]));
      if (len < 0.5) v = 0.3;  // no direction here: flat
      glm::dvec3 rgb;
      const double c = 0.55 * std::min(1.0, len), xh = c * (1.0 - std::abs(std::fmod(hue, 2.0) - 1.0));
      switch (int(hue) % 6) {
        case 0: rgb = {c, xh, 0}; break;
        case 1: rgb = {xh, c, 0}; break;
        case 2: rgb = {0, c, xh}; break;
        case 3: rgb = {0, xh, c}; break;
        case 4: rgb = {xh, 0, c}; break;
        default: rgb = {c, 0, xh}; break;
      }
      const double inside = mask ? 0.4 + 0.6 * std::clamp(double((*mask)[p]), 0.0, 1.0) : 1.0;
      for (int k = 0; k < 3; ++k)
        img.pixels[p * 3 + std::size_t(k)] =
            float(inside * ((1.0 - 0.55) * v + rgb[std::size_t(k)] * (0.35 + 0.65 * v)));
    }
  return img;
}

std::vector<std::filesystem::path> writeFeaturePreviews(const std::filesystem::path& dir, const FrameFeatures& f) {
  std::vector<std::filesystem::path> out;
  if (f.has("intensity_r") && f.has("intensity_g") && f.has("intensity_b")) {
    out.push_back(featurePreviewPath(dir, "intensity", f.frame));
    writeImage(out.back(), previewIntensity(f));
  }
  for (const auto& [name, values] : f.channels) {
    const std::size_t dot = name.find('.');
    if (dot != std::string::npos) {
      if (name.compare(dot, std::string::npos, ".x") != 0) continue;
      const std::string basis = name.substr(0, dot);
      if (!f.has(basis + ".y")) continue;
      out.push_back(featurePreviewPath(dir, basis, f.frame));
      writeImage(out.back(), previewBasis(f, basis));
      continue;
    }
    out.push_back(featurePreviewPath(dir, name, f.frame));
    writeImage(out.back(), previewChannel(f, name));
  }
  return out;
}

}  // namespace plume::features
