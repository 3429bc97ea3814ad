#pragma once
/// Image operators on screen feature images (paper §5.2, spec §3.3): the 2D uniform cubic
/// B-spline gradient, a separable Gaussian blur, bilinear sampling, centre cropping and the exact
/// Euclidean distance transform of Felzenszwalb and Huttenlocher.
///
/// Conventions, shared by every screen feature module:
///   - an image is a row-major W×H vector of floats, row 0 at the TOP of the picture, pixel
///     (x, y) at index y·W + x, its centre at (x, y) in pixel units (as FrameFeatures channels);
///   - a 2D vector has x pointing right and y pointing UP. Rows go down, so the y component of
///     an image gradient is −∂/∂row: a value that grows towards the top has a positive y slope.
#include <cstdint>
#include <vector>

#include "util/run_context.h"

namespace plume::features {

/// A 2D vector per pixel: x right, y up (see the header comment), W×H each, row 0 at the top.
struct VectorField {
  int width = 0;
  int height = 0;
  std::vector<float> x;
  std::vector<float> y;

  /// A zero field of the given size.
  static VectorField zeros(int width, int height);
  std::size_t size() const { return x.size(); }
};

/// Gradient of an image with the 2D uniform cubic B-spline of spec §3.3, evaluated at the pixel
/// nodes with the pixel values as spline coefficients:
///   g_x(x, y) = Σ_{d∈{−1,0,1}} w(d)·½·(f(x+1, y+d) − f(x−1, y+d)),  w = (1/6, 2/3, 1/6),
/// and symmetrically along columns, with the sign turned so that y points up. Units: value
/// per pixel. Border policy: samples beyond the image are linearly extrapolated,
/// f(−1) = 2f(0) − f(1) (and likewise past the last pixel). The released code pads with zeros,
/// which invents a gradient of size f/2 along every border whose value is not 0 (transmittance
/// is 1 there, silhouette distance is negative); clamping would halve the true slope at the
/// border. Linear extrapolation keeps constant images at exactly zero gradient and linear
/// images exact everywhere, border included. An axis of length 1 has zero derivative.
VectorField bsplineGradient(const std::vector<float>& image, int width, int height, const RunContext& ctx);

/// Bilinear resize of one channel with OpenCV INTER_LINEAR semantics: destination pixel d reads
/// the source at (d + ½)·src/dst − ½, clamped to the image (row-major, any sizes ≥ 1).
std::vector<float> resizeBilinear(const std::vector<float>& src, int srcWidth, int srcHeight, int dstWidth,
                                  int dstHeight);

/// |v| per pixel.
std::vector<float> vectorNorm(const VectorField& v);

/// Separable Gaussian blur with standard deviation `sigma` pixels (≤ 0 returns a copy), kernel
/// truncated at 3σ and normalised to sum 1; borders clamp to the edge pixel.
std::vector<float> gaussianBlur(const std::vector<float>& image, int width, int height, double sigma,
                                const RunContext& ctx);

/// Bilinear sample at continuous pixel coordinates (x right, row-index y down; pixel centres
/// at integers); coordinates are clamped to the image, so the edge pixels extend outwards.
float sampleBilinear(const std::vector<float>& image, int width, int height, double x, double y);

/// The centred cropWidth × cropHeight window of an image (offsets (W − cw)/2, (H − ch)/2,
/// rounded down). Throws InputError when the window does not fit.
std::vector<float> cropCentre(const std::vector<float>& image, int width, int height, int cropWidth, int cropHeight);

/// Value used for "no site" in the distance transforms (larger than any squared distance of
/// an image up to 2^15 pixels on a side).
inline constexpr float kDistanceInfinity = 1e20f;

/// Exact squared Euclidean distance transform of Felzenszwalb and Huttenlocher (lower envelope
/// of parabolas, O(N) per row and column): result(p) = min_q |p − q|² + cost(q), distances
/// between pixel centres in pixels. Use cost = 0 at sites and kDistanceInfinity elsewhere for
/// the plain distance to the nearest site. When `nearest` is non-null it receives the index
/// y·W + x of the minimising pixel (−1 where no site exists). All-infinite input gives
/// kDistanceInfinity everywhere.
std::vector<float> squaredDistanceTransform(const std::vector<float>& cost, int width, int height,
                                            const RunContext& ctx, std::vector<std::int32_t>* nearest = nullptr);

}  // namespace plume::features
