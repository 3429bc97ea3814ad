// Does a painted frame keep the scene's own look? (issue 15, acceptance 3). Compares a painted
// frame with the Cycles render of the same frame and the project's features of it:
//  - per smoke region (the Cycles pixels inside the mask grouped by hue into ~60° sectors with
//    at least 2 % of the mask), the mean CIELAB hue of the painting against Cycles';
//  - the surfaces (object id ≥ 1): their mean L* against the background's, painting and Cycles;
//  - the halo: the mean L* of a 1–5 px band just outside the mask against the background's
//    (pixels more than 20 px from the mask).
// Usage: check_own_colours PAINTED.png CYCLES.png FEATURE_FOLDER FRAME [--sheet OUT.png]
// Prints one table; with --sheet writes Cycles | painting side by side at the painting's size.
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "features/feature_io.h"
#include "features/radiance.h"
#include "util/image.h"

using namespace plume;

namespace {

/// The image resampled (nearest) to w × h, RGB.
Image resized(const Image& img, int w, int h) {
  Image out(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        out.at(x, y, c) = img.at(std::min(img.width - 1, x * img.width / w), std::min(img.height - 1, y * img.height / h),
                                 std::min(c, img.channels - 1));
  return out;
}

std::vector<float> resizedChannel(const std::vector<float>& v, int w0, int h0, int w, int h) {
  std::vector<float> out(std::size_t(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      out[std::size_t(y) * w + x] = v[std::size_t(std::min(h0 - 1, y * h0 / h)) * w0 + std::min(w0 - 1, x * w0 / w)];
  return out;
}

glm::dvec3 labAt(const Image& img, std::size_t p) {
  const glm::dvec3 rgb(srgbToLinear(img.pixels[3 * p]), srgbToLinear(img.pixels[3 * p + 1]),
                       srgbToLinear(img.pixels[3 * p + 2]));
  return features::linearRgbToLab(rgb);
}

double hueDeg(const glm::dvec3& lab) { return std::atan2(lab.z, lab.y) * 180.0 / M_PI; }

/// Mean of hue angles (degrees) as the angle of their mean unit vector.
double meanHue(const std::vector<double>& hues) {
  double x = 0.0, y = 0.0;
  for (double h : hues) x += std::cos(h * M_PI / 180.0), y += std::sin(h * M_PI / 180.0);
  return std::atan2(y, x) * 180.0 / M_PI;
}

double hueDifference(double a, double b) { return std::abs(std::remainder(a - b, 360.0)); }

/// Distance in pixels (chessboard) to the nearest mask pixel, up to `cap`.
std::vector<int> distanceToMask(const std::vector<float>& mask, int w, int h, int cap) {
  std::vector<int> d(mask.size(), cap);
  for (std::size_t p = 0; p < mask.size(); ++p)
    if (mask[p] > 0.5f) d[p] = 0;
  for (int pass = 0; pass < cap; ++pass)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        int& v = d[std::size_t(y) * w + x];
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int nx = x + dx, ny = y + dy;
            if (nx >= 0 && ny >= 0 && nx < w && ny < h) v = std::min(v, d[std::size_t(ny) * w + nx] + 1);
          }
      }
  return d;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: check_own_colours PAINTED.png CYCLES.png FEATURE_FOLDER FRAME [--sheet OUT.png]\n");
    return 2;
  }
  try {
    const Image painted = readImage(argv[1]);
    const int w = painted.width, h = painted.height;
    const Image paint = resized(painted, w, h), cycles = resized(readImage(argv[2]), w, h);
    const features::FrameFeatures f = features::readFeatureFrame(argv[3], std::stoi(argv[4]));
    const std::vector<float> mask = resizedChannel(f.channel("mask"), f.width, f.height, w, h);
    const std::vector<float> object = resizedChannel(f.channel("object_id"), f.width, f.height, w, h);
    const std::size_t n = std::size_t(w) * h;
    const std::vector<int> dist = distanceToMask(mask, w, h, 21);

    // Regions by Cycles' hue, in 60° sectors.
    std::map<int, std::vector<std::size_t>> sectors;
    std::size_t inside = 0;
    for (std::size_t p = 0; p < n; ++p) {
      if (mask[p] < 0.5f || object[p] >= 0.5f) continue;
      ++inside;
      const glm::dvec3 lab = labAt(cycles, p);
      if (std::hypot(lab.y, lab.z) < 4.0) continue;  // grey: no hue to keep
      sectors[int(std::floor((hueDeg(lab) + 180.0) / 60.0))].push_back(p);
    }
    std::printf("%-28s %10s %10s %8s\n", "region", "Cycles", "painted", "diff");
    for (const auto& [sector, pixels] : sectors) {
      if (pixels.size() < 0.02 * double(inside)) continue;
      std::vector<double> a, b;
      for (std::size_t p : pixels) a.push_back(hueDeg(labAt(cycles, p))), b.push_back(hueDeg(labAt(paint, p)));
      const double ha = meanHue(a), hb = meanHue(b);
      std::printf("%-28s %9.1f° %9.1f° %7.1f°\n",
                  fmt::format("hue, {} px near {:.0f}°", pixels.size(), sector * 60.0 - 150.0).c_str(), ha, hb,
                  hueDifference(ha, hb));
    }
    auto meanL = [&](const Image& img, auto&& pick) {
      double s = 0.0;
      int k = 0;
      for (std::size_t p = 0; p < n; ++p)
        if (pick(p)) s += labAt(img, p).x, ++k;
      return k ? s / k : std::nan("");
    };
    auto background = [&](std::size_t p) { return dist[p] > 20; };
    auto surface = [&](std::size_t p) { return object[p] >= 0.5f; };
    auto band = [&](std::size_t p) { return dist[p] >= 1 && dist[p] <= 5 && object[p] < 0.5f; };
    for (const auto& [name, img] : {std::pair<const char*, const Image*>{"Cycles", &cycles}, {"painted", &paint}}) {
      const double bg = meanL(*img, background);
      std::printf("%-10s background L* %6.1f | surfaces L* %6.1f (%+.1f) | 1-5 px band L* %6.1f (%+.1f)\n", name, bg,
                  meanL(*img, surface), meanL(*img, surface) - bg, meanL(*img, band), meanL(*img, band) - bg);
    }
    for (int i = 5; i + 1 < argc; ++i)
      if (std::string(argv[i]) == "--sheet") {
        Image sheet(2 * w, h, 3);
        for (int y = 0; y < h; ++y)
          for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) sheet.at(x, y, c) = cycles.at(x, y, c), sheet.at(x + w, y, c) = paint.at(x, y, c);
        writeImage(argv[i + 1], sheet);
      }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "check_own_colours: %s\n", e.what());
    return 1;
  }
  return 0;
}
