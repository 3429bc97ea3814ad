#include "learn/color_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include <fmt/format.h>

#include "util/error.h"
#include "util/hash.h"
#include "util/parallel.h"

namespace plume::learn {

namespace {

constexpr int L = kLeafSize;
static_assert(L % 8 == 0, "kLeafSize must be a multiple of 8");
constexpr float kPad = 1e18f;  // padding coordinate: its squared distance is huge but finite
constexpr float kInf = std::numeric_limits<float>::infinity();

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define PLUME_SIMD_CLONES __attribute__((target_clones("default", "arch=haswell")))
#else
#define PLUME_SIMD_CLONES
#endif

/// out[i] = |x_i − q|² for the L points of a feature-major leaf.
PLUME_SIMD_CLONES void leafDistances(const float* __restrict leaf, int d, const float* __restrict q,
                                     float* __restrict out) {
  for (int i = 0; i < L; ++i) out[i] = 0.0f;
  for (int k = 0; k < d; ++k) {
    const float qk = q[k];
    const float* col = leaf + k * L;
    for (int i = 0; i < L; ++i) {
      const float t = col[i] - qk;
      out[i] += t * t;
    }
  }
}

/// Squared distance from q to the box [lo, hi] (dp floats each, dp a multiple of 8, padded with 0).
PLUME_SIMD_CLONES float boxDistance(const float* __restrict lo, const float* __restrict hi, const float* __restrict q,
                                    int dp) {
  float acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (int j = 0; j < dp; j += 8)
    for (int l = 0; l < 8; ++l) {
      const float a = lo[j + l] - q[j + l], b = q[j + l] - hi[j + l];
      float t = a > b ? a : b;
      t = t > 0.0f ? t : 0.0f;
      acc[l] += t * t;
    }
  return ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
}

/// Inserts (dist, idx) into the ascending top-k list (ties by index).
inline void insertTop(int k, int& count, int* idx, float* dist, float dv, int iv) {
  if (count == k && !(dv < dist[k - 1] || (dv == dist[k - 1] && iv < idx[k - 1]))) return;
  for (int i = 0; i < count; ++i)
    if (idx[i] == iv) return;  // already there (a seed)
  int p = count < k ? count++ : k - 1;
  while (p > 0 && (dv < dist[p - 1] || (dv == dist[p - 1] && iv < idx[p - 1]))) {
    dist[p] = dist[p - 1];
    idx[p] = idx[p - 1];
    --p;
  }
  dist[p] = dv;
  idx[p] = iv;
}

}  // namespace

void KdTree::build(std::span<const float> points, int n, int d) {
  PLUME_CHECK_OP(points.size(), ==, std::size_t(n) * d);
  n_ = n;
  d_ = d;
  dp_ = (d + 7) / 8 * 8;
  points_.assign(points.begin(), points.end());
  nodes_.clear();
  boxLo_.clear();
  boxHi_.clear();
  leafData_.clear();
  leafIndex_.clear();
  if (n == 0) return;
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  const float* p = points.data();
  int leaves = 0;
  // Iterative build with an explicit stack; children are created in a fixed
  // order.
  struct Task {
    int node, begin, end;
  };
  nodes_.push_back({0, n});
  std::vector<Task> stack = {{0, 0, n}};
  while (!stack.empty()) {
    Task t = stack.back();
    stack.pop_back();
    std::vector<float> lo(d, kInf), hi(d, -kInf);
    for (int i = t.begin; i < t.end; ++i)
      for (int k = 0; k < d; ++k) {
        const float v = p[std::size_t(order[i]) * d + k];
        lo[k] = std::min(lo[k], v);
        hi[k] = std::max(hi[k], v);
      }
    boxLo_.resize(nodes_.size() * dp_, 0.0f);
    boxHi_.resize(nodes_.size() * dp_, 0.0f);
    std::copy(lo.begin(), lo.end(), boxLo_.begin() + std::size_t(t.node) * dp_);
    std::copy(hi.begin(), hi.end(), boxHi_.begin() + std::size_t(t.node) * dp_);
    if (t.end - t.begin <= L) {
      nodes_[t.node].leaf = leaves++;
      leafData_.resize(std::size_t(leaves) * d * L, kPad);
      leafIndex_.resize(std::size_t(leaves) * L, -1);
      float* leaf = leafData_.data() + std::size_t(leaves - 1) * d * L;
      int* li = leafIndex_.data() + std::size_t(leaves - 1) * L;
      for (int i = t.begin; i < t.end; ++i) {
        li[i - t.begin] = order[i];
        for (int k = 0; k < d; ++k) leaf[k * L + (i - t.begin)] = p[std::size_t(order[i]) * d + k];
      }
      continue;
    }
    int dim = 0;
    for (int k = 1; k < d; ++k)
      if (hi[k] - lo[k] > hi[dim] - lo[dim]) dim = k;
    const int mid = t.begin + (t.end - t.begin) / 2;
    std::nth_element(order.begin() + t.begin, order.begin() + mid, order.begin() + t.end, [&](int a, int b) {
      const float va = d ? p[std::size_t(a) * d + dim] : 0.0f, vb = d ? p[std::size_t(b) * d + dim] : 0.0f;
      return va < vb || (va == vb && a < b);
    });
    const int left = int(nodes_.size()), right = left + 1;
    nodes_.push_back({t.begin, mid});
    nodes_.push_back({mid, t.end});
    nodes_[t.node].left = left;
    nodes_[t.node].right = right;
    nodes_[t.node].dim = dim;
    nodes_[t.node].split = d ? p[std::size_t(order[mid]) * d + dim] : 0.0f;
    stack.push_back({right, mid, t.end});
    stack.push_back({left, t.begin, mid});
  }
  boxLo_.resize(nodes_.size() * dp_, 0.0f);
  boxHi_.resize(nodes_.size() * dp_, 0.0f);
}

int KdTree::query(const float* q, int k, int maxLeaves, int* idx, float* dist, const int* seeds, int nSeeds) const {
  if (n_ == 0 || k <= 0) return 0;
  k = std::min(k, n_);
  int count = 0;
  for (int s = 0; s < nSeeds; ++s) {
    const int i = seeds[s];
    if (i < 0 || i >= n_) continue;
    const float* x = points_.data() + std::size_t(i) * d_;
    float v = 0.0f;
    for (int j = 0; j < d_; ++j) {
      const float t = x[j] - q[j];
      v += t * t;
    }
    insertTop(k, count, idx, dist, v, i);
  }
  thread_local std::vector<float> qp;
  qp.assign(std::size_t(dp_), 0.0f);
  std::copy(q, q + d_, qp.begin());
  auto boxDist = [&](int node) {
    return boxDistance(boxLo_.data() + std::size_t(node) * dp_, boxHi_.data() + std::size_t(node) * dp_, qp.data(),
                       dp_);
  };
  thread_local std::vector<std::pair<float, int>> heap;
  heap.clear();
  auto cmp = [](const std::pair<float, int>& a, const std::pair<float, int>& b) { return a > b; };
  heap.push_back({boxDist(0), 0});
  float d2[L];
  int leavesVisited = 0;
  auto worst = [&] { return count < k ? kInf : dist[k - 1]; };
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), cmp);
    auto [bound, node] = heap.back();
    heap.pop_back();
    if (bound > worst()) break;
    while (nodes_[node].leaf < 0) {
      // The near child is the query's side of the split plane; only the far child's box
      // distance is needed (the near one's bound is the parent's, for the best-first order).
      const Node& nd = nodes_[node];
      const bool goLeft = d_ == 0 || q[nd.dim] < nd.split;
      const int nearNode = goLeft ? nd.left : nd.right, farNode = goLeft ? nd.right : nd.left;
      const float farBound = std::max(boxDist(farNode), bound);
      if (farBound <= worst()) {
        heap.push_back({farBound, farNode});
        std::push_heap(heap.begin(), heap.end(), cmp);
      }
      node = nearNode;
    }
    const int leaf = nodes_[node].leaf;
    leafDistances(leafData_.data() + std::size_t(leaf) * d_ * L, d_, q, d2);
    const int* li = leafIndex_.data() + std::size_t(leaf) * L;
    const float w = worst();
    for (int i = 0; i < L; ++i)
      if (d2[i] <= w && li[i] >= 0) insertTop(k, count, idx, dist, d2[i], li[i]);
    if (maxLeaves > 0 && ++leavesVisited >= maxLeaves) break;
  }
  return count;
}

int bruteForceKnn(std::span<const float> points, int n, int d, const float* q, int k, int* idx, float* dist) {
  int count = 0;
  k = std::min(k, n);
  for (int i = 0; i < n; ++i) {
    float s = 0.0f;
    const float* x = points.data() + std::size_t(i) * d;
    for (int j = 0; j < d; ++j) {
      const float t = x[j] - q[j];
      s += t * t;
    }
    insertTop(k, count, idx, dist, s, i);
  }
  return count;
}

void ColorModelSettings::validate() const {
  if (k < 1 || k > 64) throw InputError(fmt::format("color k = {} is outside 1..64", k), {.key = "k"});
  if (samplesPerExemplar < 1)
    throw InputError(fmt::format("color samples_per_exemplar = {} must be ≥ 1", samplesPerExemplar),
                     {.key = "samples_per_exemplar"});
  if (maxLeaves < 1)
    throw InputError(fmt::format("color max_leaves = {} must be ≥ 1", maxLeaves), {.key = "max_leaves"});
}

void ColorModel::rebuild() {
  const int n = size();
  PLUME_CHECK_OP(points.size(), ==, std::size_t(n) * dims());
  tree.build(points, n, dims());
  double sum[4] = {0, 0, 0, 0};
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 4; ++c) sum[c] += rgba[std::size_t(i) * 4 + c];
  for (int c = 0; c < 4; ++c) meanRgba[c] = n ? float(sum[c] / n) : 0.0f;
  majorityLabel = 0;
  if (!labels.empty()) {
    std::map<int, int> counts;
    for (int l : labels) ++counts[l];
    int best = -1;
    for (auto [l, c] : counts)
      if (c > best) best = c, majorityLabel = l;
  }
}

void ColorModel::predict(const float* q, float* rgbaOut, int* labelOut, Chain* chain) const {
  if (dims() == 0 || size() == 0) {
    for (int c = 0; c < 4; ++c) rgbaOut[c] = meanRgba[c];
    if (labelOut) *labelOut = majorityLabel;
    return;
  }
  int idx[64];
  float dist[64];
  const int d = dims();
  int found = 0;
  if (chain && chain->queryDims == d && chain->count > 0 && std::equal(q, q + d, chain->query)) {
    found = chain->count;
    std::copy(chain->idx, chain->idx + found, idx);
    ++chain->reused;
  } else {
    found = tree.query(q, k, search == KnnSearch::Exact ? 0 : maxLeaves, idx, dist, chain ? chain->idx : nullptr,
                       chain ? chain->count : 0);
    if (chain) {
      std::copy(idx, idx + found, chain->idx);
      chain->count = found;
      chain->queryDims = d <= Chain::kMaxDims ? d : 0;
      if (chain->queryDims) std::copy(q, q + d, chain->query);
    }
  }
  float acc[4] = {0, 0, 0, 0};
  for (int i = 0; i < found; ++i)
    for (int c = 0; c < 4; ++c) acc[c] += rgba[std::size_t(idx[i]) * 4 + c];
  for (int c = 0; c < 4; ++c) rgbaOut[c] = acc[c] / float(found);
  if (labelOut) {
    if (labels.empty()) {
      *labelOut = 0;
      return;
    }
    // Majority of the neighbours; ties go to the label of the nearest neighbour
    // among the tied.
    int best = labels[idx[0]], bestCount = 0;
    for (int i = 0; i < found; ++i) {
      int c = 0;
      for (int j = 0; j < found; ++j) c += labels[idx[j]] == labels[idx[i]];
      if (c > bestCount) best = labels[idx[i]], bestCount = c;
    }
    *labelOut = best;
  }
}

ColorModel fitColorModel(const std::vector<const TrainingFrame*>& frames, const std::vector<int>& columns,
                         const std::vector<std::string>& names, const ColorModelSettings& settings,
                         const RunContext& ctx) {
  settings.validate();
  if (frames.empty()) throw InputError("colour model: no exemplar frames");
  PLUME_CHECK_OP(columns.size(), ==, names.size());
  ColorModel m;
  m.features = names;
  m.k = settings.k;
  m.search = settings.search;
  m.maxLeaves = settings.maxLeaves;
  bool labels = true;
  for (const auto* f : frames) labels = labels && !f->targets.labels.empty();
  const int p = int(columns.size());
  std::vector<std::vector<int>> picks(frames.size());
  std::size_t total = 0;
  for (std::size_t fi = 0; fi < frames.size(); ++fi) {
    const int n = frames[fi]->features.pixels();
    std::vector<int>& pick = picks[fi];
    pick.resize(n);
    std::iota(pick.begin(), pick.end(), 0);
    if (n > settings.samplesPerExemplar) {
      // Partial Fisher–Yates: the same indices for every frame of this size.
      Rng rng(hashValues({ctx.seed, 0xC01051ull, std::uint64_t(n)}));
      for (int i = 0; i < settings.samplesPerExemplar; ++i) {
        const int j = i + int(rng.uniform() * (n - i));
        std::swap(pick[i], pick[std::min(j, n - 1)]);
      }
      pick.resize(settings.samplesPerExemplar);
      std::sort(pick.begin(), pick.end());
    }
    total += pick.size();
  }
  if (total == 0) throw InputError("colour model: the exemplars have no pixels");
  m.points.resize(total * p);
  m.rgba.resize(total * 4);
  if (labels) m.labels.resize(total);
  std::size_t row = 0;
  for (std::size_t fi = 0; fi < frames.size(); ++fi) {
    const FeatureStack& fs = frames[fi]->features;
    const ExemplarTargets& t = frames[fi]->targets;
    const int d = fs.dims();
    for (int i : picks[fi]) {
      for (int c = 0; c < p; ++c) m.points[row * p + c] = fs.values[std::size_t(i) * d + columns[c]];
      for (int c = 0; c < 4; ++c) m.rgba[row * 4 + c] = t.rgba[std::size_t(i) * 4 + c];
      if (labels) m.labels[row] = t.labels[i];
      ++row;
    }
  }
  ctx.cancel.check();
  m.rebuild();
  return m;
}

void srgbToLab(const float* rgb, double* lab) {
  double lin[3];
  for (int c = 0; c < 3; ++c) {
    const double v = std::clamp(double(rgb[c]), 0.0, 1.0);
    lin[c] = v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
  }
  const double x = (0.4124564 * lin[0] + 0.3575761 * lin[1] + 0.1804375 * lin[2]) / 0.95047;
  const double y = 0.2126729 * lin[0] + 0.7151522 * lin[1] + 0.0721750 * lin[2];
  const double z = (0.0193339 * lin[0] + 0.1191920 * lin[1] + 0.9503041 * lin[2]) / 1.08883;
  auto f = [](double t) { return t > 216.0 / 24389.0 ? std::cbrt(t) : (24389.0 / 27.0 * t + 16.0) / 116.0; };
  const double fx = f(x), fy = f(y), fz = f(z);
  lab[0] = 116.0 * fy - 16.0;
  lab[1] = 500.0 * (fx - fy);
  lab[2] = 200.0 * (fy - fz);
}

double deltaE(const float* rgbA, const float* rgbB) {
  double a[3], b[3];
  srgbToLab(rgbA, a);
  srgbToLab(rgbB, b);
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

}  // namespace plume::learn
