/// The box of a grid that loading densifies (see vdb_medium_box.h).
#include "scene/vdb_medium_box.h"

#include <algorithm>
#include <numeric>
#include <unordered_map>

#include "scene/vdb_common.h"

namespace plume::scene::vdb_detail {

namespace {

constexpr int kLeafDim = 8;
constexpr int kNeighbourLeaves = 2;     ///< leaves this many nodes apart (one node between) group
constexpr double kFastPathFill = 0.125; ///< nodes filling this share of the whole box: no grouping

double volume(const openvdb::CoordBBox& b) {
  if (b.empty()) return 0.0;
  const openvdb::Coord d = b.dim();
  return double(d.x()) * double(d.y()) * double(d.z());
}

template <typename GridT>
void collectPieces(const GridT& grid, std::vector<VoxelPiece>& out) {
  using TreeT = typename GridT::TreeType;
  for (auto leaf = grid.tree().cbeginLeaf(); leaf; ++leaf) {
    const auto voxels = std::int64_t(leaf->onVoxelCount());
    if (voxels == 0) continue;
    openvdb::CoordBBox box;
    leaf->evalActiveBoundingBox(box, true);
    out.push_back({box, voxels, false});
  }
  typename TreeT::ValueOnCIter tiles = grid.tree().cbeginValueOn();
  tiles.setMaxDepth(TreeT::ValueOnCIter::LEAF_DEPTH - 1);
  for (; tiles; ++tiles) {
    openvdb::CoordBBox box;
    tiles.getBoundingBox(box);
    out.push_back({box, std::int64_t(std::min(volume(box), 9.0e18)), true});
  }
}

struct DisjointSets {
  std::vector<int> parent;
  explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int i) {
    while (parent[std::size_t(i)] != i) i = parent[std::size_t(i)] = parent[std::size_t(parent[std::size_t(i)])];
    return i;
  }
  void unite(int a, int b) { parent[std::size_t(find(a))] = find(b); }
};

struct CoordHash {
  std::size_t operator()(const openvdb::Coord& c) const {
    std::uint64_t h = std::uint32_t(c.x());
    h = h * 0x9E3779B97F4A7C15ull ^ std::uint32_t(c.y());
    h = h * 0x9E3779B97F4A7C15ull ^ std::uint32_t(c.z());
    return std::size_t(h ^ (h >> 29));
  }
};

/// Unites leaves whose nodes lie within kNeighbourLeaves nodes, and tiles with any piece within a
/// node of them.
void groupNeighbours(const std::vector<VoxelPiece>& pieces, DisjointSets& sets) {
  std::unordered_map<openvdb::Coord, int, CoordHash> leafAt;
  leafAt.reserve(pieces.size());
  std::vector<int> tiles;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    if (pieces[i].tile)
      tiles.push_back(int(i));
    else
      leafAt.emplace(pieces[i].box.min() >> 3, int(i));
  }
  const int r = kNeighbourLeaves;
  for (const auto& [node, i] : leafAt)
    for (int dz = -r; dz <= r; ++dz)
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          if (std::make_tuple(dz, dy, dx) <= std::make_tuple(0, 0, 0)) continue;  // each pair once
          if (auto it = leafAt.find(node.offsetBy(dx, dy, dz)); it != leafAt.end()) sets.unite(i, it->second);
        }
  for (int t : tiles) {
    openvdb::CoordBBox reach = pieces[std::size_t(t)].box;
    reach.expand(kLeafDim * (r - 1) + kLeafDim);
    for (std::size_t j = 0; j < pieces.size(); ++j)
      if (int(j) != t && reach.hasOverlap(pieces[j].box)) sets.unite(t, int(j));
  }
}

/// The groups of pieces, largest (most voxels) first.
std::vector<VoxelPiece> groups(const std::vector<VoxelPiece>& pieces) {
  DisjointSets sets(pieces.size());
  groupNeighbours(pieces, sets);
  std::unordered_map<int, VoxelPiece> byRoot;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    VoxelPiece& g = byRoot[sets.find(int(i))];
    g.box.expand(pieces[i].box);
    g.voxels += pieces[i].voxels;
  }
  std::vector<VoxelPiece> out;
  out.reserve(byRoot.size());
  for (auto& [root, g] : byRoot) out.push_back(g);
  std::sort(out.begin(), out.end(), [](const VoxelPiece& a, const VoxelPiece& b) {
    if (a.voxels != b.voxels) return a.voxels > b.voxels;
    return a.box.min() < b.box.min();  // deterministic order
  });
  return out;
}

openvdb::CoordBBox grown(openvdb::CoordBBox box) {
  const openvdb::Coord d = box.dim();
  for (int a = 0; a < 3; ++a) {
    const int by = std::max(kLeafDim, d[a] / 4);
    box.min()[a] -= by;
    box.max()[a] += by;
  }
  return box;
}

}  // namespace

std::vector<VoxelPiece> activePieces(const openvdb::GridBase& grid) {
  std::vector<VoxelPiece> out;
  dispatch(grid, [&](const auto& typed) { collectPieces(typed, out); });
  return out;
}

MediumBox chooseMediumBox(const std::vector<VoxelPiece>& pieces, const OutlierOptions& options) {
  MediumBox m;
  double nodeVolume = 0.0;
  for (const VoxelPiece& p : pieces) {
    m.box.expand(p.box);
    m.activeVoxels += p.voxels;
    nodeVolume += p.tile ? volume(p.box) : double(kLeafDim * kLeafDim * kLeafDim);
  }
  if (pieces.empty() || volume(m.box) <= nodeVolume / kFastPathFill) return m;

  const std::vector<VoxelPiece> found = groups(pieces);
  openvdb::CoordBBox core;
  for (const VoxelPiece& g : found)
    if (core.empty() || double(g.voxels) >= options.fraction * double(m.activeVoxels)) core.expand(g.box);
  const openvdb::CoordBBox reach = grown(core);
  openvdb::CoordBBox kept = core;
  for (const VoxelPiece& g : found) {
    if (core.isInside(g.box)) continue;
    if (reach.isInside(g.box)) {
      kept.expand(g.box);
    } else {
      m.outliers.push_back(g);
      m.outlierVoxels += g.voxels;
    }
  }
  if (options.policy != OutlierOptions::Policy::Keep) m.box = kept;
  return m;
}

MediumBox findMediumBox(const openvdb::GridBase& grid, const OutlierOptions& options) {
  return chooseMediumBox(activePieces(grid), options);
}

}  // namespace plume::scene::vdb_detail
