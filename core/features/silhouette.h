#pragma once
/// Distance from silhouettes (paper §5.2.8, eq. 17; spec §5.9).
///
/// ξ_M(u) = ∫₀¹ ξ_M(u, η) p_dist(η) dη, where ξ_M(u, η) is the signed distance from pixel u to
/// the level set {T = η} of the screen transmittance T, positive inside (T ≤ η: the opaque
/// side), negative outside, and p_dist is N(η₀ = 0.9, σ_η = 0.2²) restricted to [0, 1] (the
/// truncated Gaussian renormalised to unit mass on [0, 1]). Thresholds whose inside set is empty
/// (η below the smallest T) contribute nothing, as in the released code; their mass is not
/// redistributed. The estimator is eq. (17) itself: the released code's running-sum
/// accumulation (spec §5.9 Step E, flagged as a bug) is not reproduced.
///
/// Outside the given image the scene is vacuum (T = 1): the image is padded with T = 1, so a
/// medium touching the border has a silhouette along the border. To let the medium outside the
/// frame count (spec §4.4), render a larger "context" transmittance image with the frame's
/// angular pixel density (e.g. 2× the field of view and 2× the pixels) and call
/// silhouetteDistanceInFrame, which evaluates the frame's central window only (the frame
/// engine does this by default, FeatureSettings::silhouetteContext).
///
/// Units: distances are fractions of the output frame's width (the released code divides by
/// the 2× context width, i.e. half of this; standardisation divides by the shot's maximum, so
/// the standardised feature is the same).
///
/// Fast method (silhouetteDistance): the integral over η is taken in the CDF variable
/// t = F(η) ∈ [F(T_min), 1] with K Gauss–Legendre nodes; at each node the signed distance to
/// {T = η} is computed to sub-pixel accuracy: the level set is located on the edges between
/// 4-neighbouring pixel centres by linear interpolation of T, one exact Felzenszwalb–Huttenlocher
/// transform finds each pixel's nearest boundary pixel, and the distance is the exact distance
/// to the crossing points on the edges of the 3×3 neighbourhoods of the nearest boundary pixels
/// of the pixel and of its four neighbours (so ties across a medial axis see both sides; the
/// remaining error is a small fraction of a pixel where two far-apart crossings compete). Because
/// the sub-pixel distance moves continuously with η (where the topology does not change), a
/// handful of nodes converges: bench/bench_silhouette.cpp measures K = 2…64 against the
/// reference.
///
/// Reference method (silhouetteDistanceReference, for tests and the benchmark only): N
/// thresholds at the midpoints of N equal-probability intervals of p_dist, each with two exact
/// pixel-centre Euclidean distance transforms (the released code's d⁺ − d⁻, no sub-pixel
/// location, hence ±½ pixel quantisation), thresholds with a uniform binarisation skipped.
#include <vector>

#include "util/run_context.h"

namespace plume::features {

/// Parameters of eq. (17)'s threshold distribution and of the fast quadrature.
struct SilhouetteSettings {
  /// Mean η₀ of the threshold distribution, transmittance units, (0, 1] (default 0.9, spec §5.9).
  double thresholdMean = 0.9;
  /// Standard deviation σ_η of the threshold distribution, > 0 (default 0.2, spec §5.9).
  double thresholdSigma = 0.2;
  /// Gauss–Legendre nodes K of the fast method, 1..256 (default 32: on the 512² benchmark
  /// fields, error against the 512-threshold reference ≤ 0.6% relative L2 and < 0.8 pixel at
  /// most, at ~1/8–1/13 of its time; K = 16 doubles the speed with ≤ 1.6 pixels on a noisy plume).
  int thresholds = 32;

  /// Throws InputError naming the first member out of range.
  void validate() const;
};

/// CDF F(η) of p_dist (the Gaussian truncated to [0, 1]); 0 below 0, 1 above 1.
double thresholdCdf(const SilhouetteSettings& settings, double eta);
/// Inverse of thresholdCdf on [0, 1] (bisection to double precision).
double thresholdQuantile(const SilhouetteSettings& settings, double t);

/// Nodes η_k and weights w_k of the fast quadrature of eq. (17) for an image whose smallest
/// transmittance is minTransmittance: Gauss–Legendre in t = F(η) over [F(minT), 1], so
/// Σ w_k = 1 − F(minT). Empty when minT ≥ 1 (nothing is ever inside).
struct ThresholdQuadrature {
  std::vector<double> eta;
  std::vector<double> weight;
};
ThresholdQuadrature thresholdQuadrature(const SilhouetteSettings& settings, double minTransmittance);

/// Gauss–Legendre nodes and weights on [−1, 1], n ≥ 1 (Newton on P_n, double precision).
void gaussLegendre(int n, std::vector<double>& nodes, std::vector<double>& weights);

/// Sub-pixel signed distance in pixels from each pixel to the level set {T = η} (positive where
/// T ≤ η), with vacuum (T = 1) outside the image; all zeros when the padded binarisation is
/// uniform (η < min T, or η ≥ 1).
std::vector<float> signedDistanceToLevel(const std::vector<float>& transmittance, int width, int height, double eta,
                                         const RunContext& ctx);

/// Eq. (17) by the fast method. unitPixels: pixels per unit of distance (0 = the image width).
/// Throws InputError for a size mismatch or bad settings.
std::vector<float> silhouetteDistance(const std::vector<float>& transmittance, int width, int height,
                                      const SilhouetteSettings& settings, const RunContext& ctx,
                                      double unitPixels = 0.0);

/// Eq. (17) on a context transmittance image of contextWidth × contextHeight pixels whose
/// central frameWidth × frameHeight window (offset ⌊(context − frame)/2⌋) is the output frame
/// (same pixel density), for that window only, in fractions of the frame width. The distance
/// transforms span the context; the sub-pixel search and the sums only the window. A margin
/// that is exactly vacuum (every value 1) gives the frame-only result, computed as such.
/// Throws InputError when the frame does not fit or the image size is wrong.
std::vector<float> silhouetteDistanceInFrame(const std::vector<float>& context, int contextWidth, int contextHeight,
                                             int frameWidth, int frameHeight, const SilhouetteSettings& settings,
                                             const RunContext& ctx);

/// Error of a silhouette-distance field against a reference, over the pixels the medium covers
/// (opacity 1 − T > 0.01): relative L2 and the largest difference in pixels (× unitPixels).
struct SilhouetteError {
  double relL2 = 0.0;
  double maxPixels = 0.0;
};
SilhouetteError silhouetteError(const std::vector<float>& field, const std::vector<float>& reference,
                                const std::vector<float>& transmittance, double unitPixels);

/// Reference for eq. (17): `count` equal-probability thresholds, exact pixel-centre distance
/// transforms, no sub-pixel location (see the header comment). Slow; tests and benchmarks only.
std::vector<float> silhouetteDistanceReference(const std::vector<float>& transmittance, int width, int height,
                                               const SilhouetteSettings& settings, int count, const RunContext& ctx,
                                               double unitPixels = 0.0);

}  // namespace plume::features
