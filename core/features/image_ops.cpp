#include "features/image_ops.h"

#include <algorithm>
#include <cmath>

#include "util/error.h"
#include "util/parallel.h"

namespace plume::features {

VectorField VectorField::zeros(int width, int height) {
  VectorField v;
  v.width = width;
  v.height = height;
  v.x.assign(std::size_t(width) * std::size_t(height), 0.0f);
  v.y.assign(v.x.size(), 0.0f);
  return v;
}

namespace {

void checkSize(const std::vector<float>& image, int width, int height, const char* what) {
  if (width < 0 || height < 0 || image.size() != std::size_t(width) * std::size_t(height))
    throw InputError(fmt::format("{}: image has {} values, expected {}×{}", what, image.size(), width, height));
}

/// f(i) on one axis of n samples, linearly extrapolated beyond [0, n − 1].
struct Extrapolated {
  const float* data;
  std::ptrdiff_t stride;
  int n;
  double operator()(int i) const {
    if (n == 1) return data[0];
    if (i < 0) return 2.0 * data[0] - data[stride];
    if (i >= n) return 2.0 * data[std::ptrdiff_t(n - 1) * stride] - data[std::ptrdiff_t(n - 2) * stride];
    return data[std::ptrdiff_t(i) * stride];
  }
};

}  // namespace

VectorField bsplineGradient(const std::vector<float>& image, int width, int height, const RunContext& ctx) {
  checkSize(image, width, height, "bsplineGradient");
  VectorField g = VectorField::zeros(width, height);
  if (width == 0 || height == 0) return g;
  // Value of pixel (x, y) with both axes extrapolated (a bilinear-preserving extension).
  auto value = [&](int x, int y) -> double {
    int cy = std::clamp(y, 0, height - 1);
    Extrapolated row{image.data() + std::size_t(cy) * width, 1, width};
    double v = row(x);
    if (y == cy || height == 1) return v;
    int inner = y < 0 ? 1 : height - 2;
    Extrapolated rowInner{image.data() + std::size_t(inner) * width, 1, width};
    return 2.0 * v - rowInner(x);
  };
  const double w[3] = {1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0};
  parallelFor(ctx, 0, height, [&](std::int64_t yi) {
    const int y = int(yi);
    for (int x = 0; x < width; ++x) {
      double gx = 0.0, gr = 0.0;
      for (int d = -1; d <= 1; ++d) {
        if (width > 1) gx += w[d + 1] * 0.5 * (value(x + 1, y + d) - value(x - 1, y + d));
        if (height > 1) gr += w[d + 1] * 0.5 * (value(x + d, y + 1) - value(x + d, y - 1));
      }
      std::size_t p = std::size_t(y) * width + x;
      g.x[p] = float(gx);
      g.y[p] = float(-gr);  // rows go down, y goes up
    }
  });
  return g;
}

std::vector<float> resizeBilinear(const std::vector<float>& src, int sw, int sh, int dw, int dh) {
  std::vector<float> out(std::size_t(dw) * dh);
  auto axis = [](int d, int s, int n, int& i0, int& i1, double& f) {
    double x = std::clamp((d + 0.5) * double(s) / double(n) - 0.5, 0.0, double(s - 1));
    i0 = int(x);
    i1 = std::min(i0 + 1, s - 1);
    f = x - i0;
  };
  for (int y = 0; y < dh; ++y) {
    int y0, y1;
    double fy;
    axis(y, sh, dh, y0, y1, fy);
    for (int x = 0; x < dw; ++x) {
      int x0, x1;
      double fx;
      axis(x, sw, dw, x0, x1, fx);
      auto v = [&](int i, int j) { return double(src[std::size_t(j) * sw + i]); };
      out[std::size_t(y) * dw + x] =
          float((v(x0, y0) * (1 - fx) + v(x1, y0) * fx) * (1 - fy) + (v(x0, y1) * (1 - fx) + v(x1, y1) * fx) * fy);
    }
  }
  return out;
}

std::vector<float> vectorNorm(const VectorField& v) {
  std::vector<float> n(v.x.size());
  for (std::size_t i = 0; i < n.size(); ++i) n[i] = std::hypot(v.x[i], v.y[i]);
  return n;
}

std::vector<float> gaussianBlur(const std::vector<float>& image, int width, int height, double sigma,
                                const RunContext& ctx) {
  checkSize(image, width, height, "gaussianBlur");
  if (!(sigma > 0.0) || image.empty()) return image;
  const int radius = std::max(1, int(std::ceil(3.0 * sigma)));
  std::vector<double> kernel(std::size_t(2 * radius + 1));
  double sum = 0.0;
  for (int k = -radius; k <= radius; ++k) {
    kernel[std::size_t(k + radius)] = std::exp(-0.5 * double(k) * k / (sigma * sigma));
    sum += kernel[std::size_t(k + radius)];
  }
  for (double& k : kernel) k /= sum;
  std::vector<float> tmp(image.size()), out(image.size());
  parallelFor(ctx, 0, height, [&](std::int64_t yi) {
    const float* row = image.data() + std::size_t(yi) * width;
    for (int x = 0; x < width; ++x) {
      double s = 0.0;
      for (int k = -radius; k <= radius; ++k)
        s += kernel[std::size_t(k + radius)] * row[std::clamp(x + k, 0, width - 1)];
      tmp[std::size_t(yi) * width + x] = float(s);
    }
  });
  parallelFor(ctx, 0, height, [&](std::int64_t yi) {
    const int y = int(yi);
    for (int x = 0; x < width; ++x) {
      double s = 0.0;
      for (int k = -radius; k <= radius; ++k)
        s += kernel[std::size_t(k + radius)] * tmp[std::size_t(std::clamp(y + k, 0, height - 1)) * width + x];
      out[std::size_t(y) * width + x] = float(s);
    }
  });
  return out;
}

float sampleBilinear(const std::vector<float>& image, int width, int height, double x, double y) {
  if (width <= 0 || height <= 0) return 0.0f;
  x = std::clamp(x, 0.0, double(width - 1));
  y = std::clamp(y, 0.0, double(height - 1));
  int x0 = std::min(int(x), std::max(width - 2, 0));
  int y0 = std::min(int(y), std::max(height - 2, 0));
  int x1 = std::min(x0 + 1, width - 1), y1 = std::min(y0 + 1, height - 1);
  double fx = x - x0, fy = y - y0;
  auto at = [&](int i, int j) { return double(image[std::size_t(j) * width + i]); };
  double top = at(x0, y0) * (1.0 - fx) + at(x1, y0) * fx;
  double bottom = at(x0, y1) * (1.0 - fx) + at(x1, y1) * fx;
  return float(top * (1.0 - fy) + bottom * fy);
}

std::vector<float> cropCentre(const std::vector<float>& image, int width, int height, int cropWidth, int cropHeight) {
  checkSize(image, width, height, "cropCentre");
  if (cropWidth < 0 || cropHeight < 0 || cropWidth > width || cropHeight > height)
    throw InputError(
        fmt::format("cropCentre: {}×{} window does not fit a {}×{} image", cropWidth, cropHeight, width, height));
  const int ox = (width - cropWidth) / 2, oy = (height - cropHeight) / 2;
  std::vector<float> out(std::size_t(cropWidth) * cropHeight);
  for (int y = 0; y < cropHeight; ++y)
    std::copy_n(image.begin() + std::ptrdiff_t(std::size_t(y + oy) * width + ox), cropWidth,
                out.begin() + std::ptrdiff_t(std::size_t(y) * cropWidth));
  return out;
}

namespace {

/// One line of the Felzenszwalb–Huttenlocher transform: d(q) = min_p (q − p)² + f(p), with the
/// minimiser in arg. v, z are scratch of n and n + 1 entries.
void distanceLine(const float* f, int n, float* d, int* arg, int* v, double* z) {
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (!(f[q] < kDistanceInfinity)) continue;
    if (k < 0) {
      k = 0;
      v[0] = q;
      z[0] = -1e300;
      z[1] = 1e300;
      continue;
    }
    double s;
    while (true) {
      int p = v[k];
      s = ((double(f[q]) + double(q) * q) - (double(f[p]) + double(p) * p)) / (2.0 * (q - p));
      if (s <= z[k] && k > 0) {
        --k;
        continue;
      }
      break;
    }
    if (s <= z[k]) {
      // k == 0 and the new parabola dominates the only one kept.
      v[0] = q;
      z[0] = -1e300;
      z[1] = 1e300;
      continue;
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = 1e300;
  }
  if (k < 0) {
    for (int q = 0; q < n; ++q) {
      d[q] = kDistanceInfinity;
      arg[q] = -1;
    }
    return;
  }
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[j + 1] < q) ++j;
    double dq = double(q) - v[j];
    d[q] = float(std::min(dq * dq + double(f[v[j]]), double(kDistanceInfinity)));
    arg[q] = v[j];
  }
}

}  // namespace

std::vector<float> squaredDistanceTransform(const std::vector<float>& cost, int width, int height,
                                            const RunContext& ctx, std::vector<std::int32_t>* nearest) {
  checkSize(cost, width, height, "squaredDistanceTransform");
  const std::size_t n = cost.size();
  std::vector<float> colDist(n), out(n);
  std::vector<std::int32_t> colArg(n);
  // Columns: row index of the best site in the column.
  parallelFor(
      ctx, 0, width,
      [&](std::int64_t xi) {
        const int x = int(xi);
        const std::size_t hs = static_cast<std::size_t>(height);
        std::vector<float> f(hs), d(hs);
        std::vector<int> arg(hs), v(hs);
        std::vector<double> z(hs + 1);
        for (int y = 0; y < height; ++y) f[std::size_t(y)] = cost[std::size_t(y) * width + x];
        distanceLine(f.data(), height, d.data(), arg.data(), v.data(), z.data());
        for (int y = 0; y < height; ++y) {
          colDist[std::size_t(y) * width + x] = d[std::size_t(y)];
          colArg[std::size_t(y) * width + x] = arg[std::size_t(y)];
        }
      },
      16);
  if (nearest) nearest->assign(n, -1);
  parallelFor(
      ctx, 0, height,
      [&](std::int64_t yi) {
        const int y = int(yi);
        const std::size_t ws = static_cast<std::size_t>(width);
        std::vector<int> arg(ws), v(ws);
        std::vector<double> z(ws + 1);
        const std::size_t row = std::size_t(y) * width;
        distanceLine(colDist.data() + row, width, out.data() + row, arg.data(), v.data(), z.data());
        if (nearest)
          for (int x = 0; x < width; ++x) {
            int bx = arg[std::size_t(x)];
            if (bx < 0) continue;
            int by = colArg[row + std::size_t(bx)];
            (*nearest)[row + x] = by < 0 ? -1 : by * width + bx;
          }
      },
      16);
  return out;
}

}  // namespace plume::features
