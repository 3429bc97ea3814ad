#pragma once
/// Colour (and region-label) transfer by k-nearest-neighbour regression in the standardised feature space
/// (paper §7; spec learning.md §3.2): the prediction is the unweighted mean of the k = 3 nearest training
/// pixels' RGBA (squared Euclidean distance in standardised units, no per-dimension scaling), and the
/// majority label of the same neighbours (ties: the label of the nearest neighbour among the tied).
///
/// Training pixels: every pixel of every exemplar (no mask), at most `samplesPerExemplar` per exemplar drawn
/// without replacement with a seeded RNG (the same pixel indices for every exemplar of the same size, as in
/// the released code).
///
/// Search: a kd-tree (median splits on the widest dimension; leaves of ≤ kLeafSize points stored
/// feature-major and padded, so a leaf's distances are one vectorised loop, with an AVX2 clone) queried
/// best-bin-first: cells in order of their box distance to the query. Queries along an image row are
/// chained: the previous pixel's neighbours seed the next search, so the bound is tight from the start,
/// and a query equal to the previous one (a flat background) reuses its neighbours. Node boxes are
/// padded to a multiple of 8 dimensions so box distances vectorise (with the leaf scan, the hot
/// loops of the search, bench/bench_models.cpp under perf).
/// `Exact` visits every cell whose box is nearer than the current k-th neighbour (exact k-NN);
/// `Approximate` stops after `maxLeaves` leaves. bench/bench_models.cpp measured, on a held-out 512² frame
/// against 4 × 100k training pixels (leaves of 64): with the 2 selected features both are exact (ΔE 0.000,
/// ~0.1 s); with all 15 features (the paper code's setting) 4 leaves give mean ΔE 0.50 against exact in
/// 0.29 s, 8 leaves ΔE 0.07 in 0.49 s, exact 0.74 s (2 threads, shared machine). Default: Approximate,
/// 4 leaves (target ΔE ≤ 1 against exact, transfer ≤ 0.3 s).
/// The released code uses faiss IVF-Flat (nlist 10, nprobe 1), also approximate. Ties are broken by
/// training index, so results are deterministic and independent of the thread count.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "learn/training_data.h"
#include "util/run_context.h"

namespace plume::learn {

/// Points per kd-tree leaf (a multiple of 8; leaves are padded to it).
inline constexpr int kLeafSize = 64;

enum class KnnSearch { Exact, Approximate };

/// kd-tree over n points of dimension d ≥ 0 (squared L2 distance).
class KdTree {
 public:
  /// Builds over `points` (n × d row-major, copied). Deterministic.
  void build(std::span<const float> points, int n, int d);
  int size() const { return n_; }
  int dims() const { return d_; }
  /// The min(k, n) nearest points to q (d floats) into idx/dist (ascending
  /// (distance, index)); maxLeaves ≤ 0: exact, else at most that many leaves
  /// are scanned. Returns the count found.
  /// seeds: nSeeds candidate indices (e.g. the previous pixel's neighbours) inserted first, so
  /// the search starts with a tight bound; the result is the same for Exact, and closer to it
  /// for Approximate (spatially coherent queries).
  int query(const float* q, int k, int maxLeaves, int* idx, float* dist, const int* seeds = nullptr,
            int nSeeds = 0) const;

 private:
  struct Node {
    int begin = 0, end = 0;  ///< range of the node's points in build order
    int left = -1, right = -1;
    int leaf = -1;       ///< leaf number, −1 for inner nodes
    int dim = 0;         ///< split dimension (inner nodes)
    float split = 0.0f;  ///< left points ≤ split ≤ right points along dim
  };
  int n_ = 0, d_ = 0;
  int dp_ = 0;  ///< d rounded up to a multiple of 8 (box stride; padding 0, so box distances vectorise)
  std::vector<Node> nodes_;
  std::vector<float> boxLo_, boxHi_;  ///< per node, dp_ floats each
  std::vector<float> leafData_;       ///< per leaf: d × kLeafSize floats, feature-major, padded
  std::vector<int> leafIndex_;        ///< per leaf: kLeafSize original indices (−1 = padding)
  std::vector<float> points_;         ///< n × d, original order (for seeds)
};

/// Exact k nearest neighbours by brute force (reference for tests and
/// benchmarks).
int bruteForceKnn(std::span<const float> points, int n, int d, const float* q, int k, int* idx, float* dist);

struct ColorModelSettings {
  int k = 3;                                  ///< neighbours averaged, 1..64 (default 3, spec §3.2)
  int samplesPerExemplar = 100000;            ///< training pixels kept per exemplar, ≥ 1 (default 100000)
  KnnSearch search = KnnSearch::Approximate;  ///< default chosen by bench_models
                                              ///< (ΔE ≤ 1 vs exact)
  int maxLeaves = 4;                          ///< leaves scanned by Approximate, ≥ 1 (default 4)

  /// Throws InputError naming the first member out of range.
  void validate() const;
};

/// A fitted colour / label model over a subset of the features.
struct ColorModel {
  std::vector<std::string> features;  ///< the feature names used, in order (may be empty)
  int k = 3;
  KnnSearch search = KnnSearch::Approximate;
  int maxLeaves = 4;
  std::vector<float> points;         ///< n × features.size(), standardised feature values
  std::vector<float> rgba;           ///< n × 4
  std::vector<int> labels;           ///< n region labels, or empty when the exemplars have none
  float meanRgba[4] = {0, 0, 0, 0};  ///< used when no feature is selected
  int majorityLabel = 0;
  KdTree tree;  ///< over `points` (rebuilt by rebuild(), not serialised)

  int size() const { return int(rgba.size() / 4); }
  int dims() const { return int(features.size()); }
  bool hasLabels() const { return !labels.empty(); }
  /// Rebuilds the tree and the fallbacks from points/rgba/labels.
  void rebuild();
  /// Neighbours of the previous query, reused as seeds by the next (one per pixel chain, e.g.
  /// an image row, so results do not depend on the thread count).
  /// A query equal to the previous one (bit for bit: background pixels, where the features are
  /// constant) reuses its neighbours without a search.
  struct Chain {
    static constexpr int kMaxDims = 32;  ///< queries of more dimensions are never reused
    int idx[64];
    int count = 0;
    float query[kMaxDims];
    int queryDims = 0;  ///< dimensions of `query`, 0 when none is stored
    long reused = 0;    ///< queries answered from the previous one (for benchmarks)
  };
  /// RGBA (4 floats) and label (when non-null) of a query of dims() floats; chain (optional)
  /// carries the neighbours from one query to the next.
  void predict(const float* q, float* rgbaOut, int* labelOut, Chain* chain = nullptr) const;
};

/// Fits on the columns `columns` (indices into every frame's features, named
/// `names`). Labels are learned when every frame has them. Throws InputError
/// for no frames or no pixels.
ColorModel fitColorModel(const std::vector<const TrainingFrame*>& frames, const std::vector<int>& columns,
                         const std::vector<std::string>& names, const ColorModelSettings& settings,
                         const RunContext& ctx);

/// CIELAB (D65, CIE 1976) of an sRGB-encoded colour in [0, 1].
void srgbToLab(const float* rgb, double* lab);
/// CIE76 ΔE between two sRGB-encoded colours.
double deltaE(const float* rgbA, const float* rgbB);

}  // namespace plume::learn
