#include <chrono>
#include <cmath>

#include "features/frame_stages.h"
#include "features/image_ops.h"
#include "features/silhouette.h"
#include "util/parallel.h"

// Stage 5 of the feature engine (frame_stages.h): the image-space channels (§5.2.1, §5.2.8) —
// distance from silhouettes over the transmittance level sets, and the magnitude of the
// tone-mapped lightness gradient.

namespace plume::features::detail {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

/// The silhouette context image (spec §4.4): the frame's transmittance in the centre, the
/// margin marched on a grid of `pitch` pixels (grid point (i, j) at context pixel (i·pitch,
/// j·pitch)) and interpolated bilinearly.
std::vector<float> contextTransmittance(FrameWork& w, int marginX, int marginY) {
  const int W = w.out.width, H = w.out.height;
  const int cw = W + 2 * marginX, ch = H + 2 * marginY;
  const int pitch = w.settings.silhouetteContextPitch;
  const int gw = (cw - 1) / pitch + 2, gh = (ch - 1) / pitch + 2;
  auto inFrame = [&](int cx, int cy) { return cx >= marginX && cx < marginX + W && cy >= marginY && cy < marginY + H; };
  std::vector<unsigned char> needed(std::size_t(gw) * gh, 0);
  for (int cy = 0; cy < ch; ++cy)
    for (int cx = 0; cx < cw; ++cx) {
      if (inFrame(cx, cy)) continue;
      const int gx = cx / pitch, gy = cy / pitch;
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) needed[std::size_t(gy + j) * gw + gx + i] = 1;
    }
  const int spp = w.settings.supersamples;
  const std::vector<glm::dvec2> offsets = pixelOffsets(spp, w.settings.filterWidth);
  std::vector<float> grid(needed.size(), 1.0f);
  parallelFor(w.ctx, 0, gh, [&](std::int64_t gy) {
    for (int gx = 0; gx < gw; ++gx) {
      const std::size_t g = std::size_t(gy) * gw + gx;
      if (!needed[g]) continue;
      // Frame pixel coordinates of the grid point's pixel (outside [0, W) × [0, H) mostly).
      const double px = double(gx * pitch - marginX), py = double(gy * pitch - marginY);
      double sum = 0.0;
      for (int k = 0; k < spp; ++k)
        sum += traceTransmittance(w, px + offsets[std::size_t(k)].x, py + offsets[std::size_t(k)].y);
      grid[g] = float(sum / spp);
    }
  });
  const std::vector<float>& frameT = w.out.channel("transmittance");
  std::vector<float> context(std::size_t(cw) * ch);
  for (int cy = 0; cy < ch; ++cy)
    for (int cx = 0; cx < cw; ++cx) {
      float v;
      if (inFrame(cx, cy)) {
        v = frameT[std::size_t(cy - marginY) * W + (cx - marginX)];
      } else {
        const int gx = cx / pitch, gy = cy / pitch;
        const float fx = float(cx - gx * pitch) / float(pitch), fy = float(cy - gy * pitch) / float(pitch);
        const std::size_t g = std::size_t(gy) * gw + gx;
        const float a = grid[g], b = grid[g + 1], c = grid[g + std::size_t(gw)], d = grid[g + std::size_t(gw) + 1];
        // Equal corners stay exact (a vacuum margin is exactly 1, see silhouetteDistanceInFrame).
        v = a == b && a == c && a == d ? a : (1.0f - fy) * ((1.0f - fx) * a + fx * b) + fy * ((1.0f - fx) * c + fx * d);
      }
      context[std::size_t(cy) * cw + cx] = v;
    }
  return context;
}

void silhouetteChannel(FrameWork& w) {
  const int W = w.out.width, H = w.out.height;
  SilhouetteSettings silhouette;
  silhouette.thresholds = w.settings.silhouetteThresholds;
  const int marginX = int(std::lround(0.5 * (w.settings.silhouetteContext - 1.0) * W));
  const int marginY = int(std::lround(0.5 * (w.settings.silhouetteContext - 1.0) * H));
  if (marginX > 0 || marginY > 0) {
    const auto t = Clock::now();
    const std::vector<float> context = contextTransmittance(w, marginX, marginY);
    w.out.timings.contextMarch = secondsSince(t);
    w.out.channels["silhouette_distance"] =
        silhouetteDistanceInFrame(context, W + 2 * marginX, H + 2 * marginY, W, H, silhouette, w.ctx);
  } else {
    w.out.channels["silhouette_distance"] = silhouetteDistance(w.out.channel("transmittance"), W, H, silhouette, w.ctx);
  }
}

}  // namespace

void screenPasses(FrameWork& w) {
  const auto t = Clock::now();
  if (w.plan.silhouette) silhouetteChannel(w);
  if (w.plan.gradient)
    w.out.channels["intensity_l_gradient"] =
        vectorNorm(bsplineGradient(w.out.channel("intensity_l_tonemapped"), w.out.width, w.out.height, w.ctx));
  w.out.timings.screen = secondsSince(t);
}

}  // namespace plume::features::detail
