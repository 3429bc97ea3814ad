/// Benchmark of the distance from silhouettes (eq. 17, core/features/silhouette.h): the fast
/// method (K Gauss–Legendre thresholds, sub-pixel level sets) against the reference (many
/// equal-probability thresholds, two exact pixel-centre distance transforms each), on three
/// deterministic synthetic transmittance fields: a disc (a sphere of constant extinction seen
/// in projection), two overlapping soft blobs, and a noisy plume.
///
/// Per K it prints the time, and inside the mask (1 − T > 0.01) the relative L2 error and the
/// largest error in pixels against the reference, and against the fast method with K = 128
/// (the convergence of the quadrature alone, without the reference's ±½-pixel quantisation).
///
/// Usage: bench_silhouette [--size N] [--reference-thresholds N] [--threads N]
///        (defaults 512, 512 and 0 = all hardware threads).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "features/silhouette.h"
#include "util/error.h"

using namespace plume;

namespace {

double seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// A sphere of radius 0.3 (in image widths) and optical depth 6 through its centre.
std::vector<float> discField(int n) {
  std::vector<float> t(std::size_t(n) * n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      double u = (x + 0.5) / n - 0.5, v = (y + 0.5) / n - 0.5, r = 0.3;
      double c2 = r * r - u * u - v * v;
      double tau = c2 > 0.0 ? 6.0 * std::sqrt(c2) / r : 0.0;
      t[std::size_t(y) * n + x] = float(std::exp(-tau));
    }
  return t;
}

/// Two overlapping Gaussian blobs of optical depth.
std::vector<float> blobsField(int n) {
  std::vector<float> t(std::size_t(n) * n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      double u = (x + 0.5) / n, v = (y + 0.5) / n;
      double a = (u - 0.38) * (u - 0.38) + (v - 0.45) * (v - 0.45);
      double b = (u - 0.64) * (u - 0.64) + (v - 0.58) * (v - 0.58);
      double tau = 4.0 * std::exp(-a / (2 * 0.09 * 0.09)) + 2.5 * std::exp(-b / (2 * 0.07 * 0.07));
      t[std::size_t(y) * n + x] = float(std::exp(-tau));
    }
  return t;
}

double hashUnit(int x, int y, int octave) {
  std::uint32_t h =
      std::uint32_t(x) * 0x8da6b343u ^ std::uint32_t(y) * 0xd8163841u ^ std::uint32_t(octave) * 0xcb1ab31fu;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return double(h & 0xffffffu) / double(0xffffff);
}

/// Value noise with smooth interpolation, octaves of lattice spacing 1/(4·2^o) of the width.
double fbm(double u, double v) {
  double sum = 0.0, amp = 0.5;
  for (int o = 0; o < 5; ++o) {
    double f = 4.0 * double(1 << o);
    double x = u * f, y = v * f;
    int ix = int(std::floor(x)), iy = int(std::floor(y));
    double fx = x - ix, fy = y - iy;
    fx = fx * fx * (3 - 2 * fx);
    fy = fy * fy * (3 - 2 * fy);
    double a = hashUnit(ix, iy, o), b = hashUnit(ix + 1, iy, o), c = hashUnit(ix, iy + 1, o),
           d = hashUnit(ix + 1, iy + 1, o);
    sum += amp * ((a * (1 - fx) + b * fx) * (1 - fy) + (c * (1 - fx) + d * fx) * fy);
    amp *= 0.5;
  }
  return sum;
}

/// A rising plume: a column widening towards the top of the image, modulated by noise.
std::vector<float> plumeField(int n) {
  std::vector<float> t(std::size_t(n) * n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      double u = (x + 0.5) / n, v = 1.0 - (y + 0.5) / n;  // v up
      double centre = 0.5 + 0.08 * std::sin(7.0 * v);
      double width = 0.05 + 0.22 * v;
      double d = (u - centre) / width;
      double profile = std::exp(-d * d) * std::clamp((0.95 - v) * 8.0, 0.0, 1.0) * std::clamp(v * 10.0, 0.0, 1.0);
      double noise = fbm(u, v);
      double tau = 5.0 * profile * std::max(0.0, 2.2 * noise - 0.55);
      t[std::size_t(y) * n + x] = float(std::exp(-tau));
    }
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  int size = 512, refCount = 512, threads = 0;
  for (int i = 1; i < argc; ++i) {
    auto next = [&]() -> int {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "missing value after %s\n", argv[i]);
        std::exit(2);
      }
      return std::atoi(argv[++i]);
    };
    if (!std::strcmp(argv[i], "--size"))
      size = next();
    else if (!std::strcmp(argv[i], "--reference-thresholds"))
      refCount = next();
    else if (!std::strcmp(argv[i], "--threads"))
      threads = next();
    else {
      std::fprintf(stderr, "usage: bench_silhouette [--size N] [--reference-thresholds N] [--threads N]\n");
      return 2;
    }
  }
  try {
    RunContext ctx;
    ctx.threads = threads;
    struct Field {
      const char* name;
      std::vector<float> t;
    };
    std::vector<Field> fields = {
        {"disc", discField(size)}, {"two blobs", blobsField(size)}, {"plume", plumeField(size)}};
    std::printf("distance from silhouettes, %d×%d, reference %d thresholds, threads %d\n", size, size, refCount,
                threads);
    for (const Field& f : fields) {
      features::SilhouetteSettings set;
      auto start = std::chrono::steady_clock::now();
      std::vector<float> ref = features::silhouetteDistanceReference(f.t, size, size, set, refCount, ctx);
      double refSeconds = seconds(start);
      set.thresholds = 128;
      std::vector<float> fine = features::silhouetteDistance(f.t, size, size, set, ctx);
      std::printf("\n%s: reference %.2f s\n", f.name, refSeconds);
      std::printf("  %4s %10s %10s %12s %12s %12s %10s\n", "K", "ms", "speed-up", "relL2(ref)", "max px(ref)",
                  "relL2(K128)", "max px(K128)");
      for (int k : {2, 4, 8, 16, 32, 64}) {
        set.thresholds = k;
        start = std::chrono::steady_clock::now();
        std::vector<float> fast = features::silhouetteDistance(f.t, size, size, set, ctx);
        double s = seconds(start);
        features::SilhouetteError e = features::silhouetteError(fast, ref, f.t, size);
        features::SilhouetteError c = features::silhouetteError(fast, fine, f.t, size);
        std::printf("  %4d %10.1f %10.1f %12.4f %12.3f %12.5f %10.3f\n", k, 1e3 * s, refSeconds / s, e.relL2,
                    e.maxPixels, c.relL2, c.maxPixels);
        std::fflush(stdout);
      }
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return e.exitCode();
  }
  return 0;
}
