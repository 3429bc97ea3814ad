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

struct Group {
  VoxelPiece piece;              ///< the group's box and active voxels
  std::int64_t leafVoxels = 0;   ///< of them, in leaves
};

/// The groups of pieces, largest first. A group's size is its voxels in leaves before its voxels
/// in tiles: a solver writes its medium into leaves, and one flipped bit in an internal node's
/// value mask makes a whole tile (128³ or 4096³ voxels) active — such a tile alone, away from the
/// leaves, must not outweigh the medium.
std::vector<Group> groups(const std::vector<VoxelPiece>& pieces) {
  DisjointSets sets(pieces.size());
  groupNeighbours(pieces, sets);
  std::unordered_map<int, Group> byRoot;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    Group& g = byRoot[sets.find(int(i))];
    g.piece.box.expand(pieces[i].box);
    g.piece.voxels += pieces[i].voxels;
    if (!pieces[i].tile) g.leafVoxels += pieces[i].voxels;
  }
  std::vector<Group> out;
  out.reserve(byRoot.size());
  for (auto& [root, g] : byRoot) out.push_back(g);
  std::sort(out.begin(), out.end(), [](const Group& a, const Group& b) {
    if (a.leafVoxels != b.leafVoxels) return a.leafVoxels > b.leafVoxels;
    if (a.piece.voxels != b.piece.voxels) return a.piece.voxels > b.piece.voxels;
    return a.piece.box.min() < b.piece.box.min();  // deterministic order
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
  std::int64_t leafVoxels = 0;
  bool tiles = false;
  for (const VoxelPiece& p : pieces) {
    m.box.expand(p.box);
    m.activeVoxels += p.voxels;
    nodeVolume += p.tile ? volume(p.box) : double(kLeafDim * kLeafDim * kLeafDim);
    if (!p.tile) leafVoxels += p.voxels;
    tiles |= p.tile;
  }
  const bool tilesAndLeaves = tiles && leafVoxels > 0;
  if (pieces.empty() || (!tilesAndLeaves && volume(m.box) <= nodeVolume / kFastPathFill)) return m;

  // The core: the groups holding at least `fraction` of the voxels (of the leaves' voxels when
  // there are leaves), the largest always.
  const std::vector<Group> found = groups(pieces);
  const auto share = [&](const Group& g) {
    return leafVoxels > 0 ? double(g.leafVoxels) / double(leafVoxels) : double(g.piece.voxels) / double(m.activeVoxels);
  };
  openvdb::CoordBBox core;
  for (const Group& g : found)
    if (core.empty() || share(g) >= options.fraction) core.expand(g.piece.box);
  const openvdb::CoordBBox reach = grown(core);
  openvdb::CoordBBox kept = core;
  for (const Group& g : found) {
    if (core.isInside(g.piece.box)) continue;
    if (reach.isInside(g.piece.box)) {
      kept.expand(g.piece.box);
    } else {
      m.outliers.push_back(g.piece);
      m.outlierVoxels += g.piece.voxels;
    }
  }
  if (options.policy != OutlierOptions::Policy::Keep) m.box = kept;
  return m;
}

MediumBox findMediumBox(const openvdb::GridBase& grid, const OutlierOptions& options) {
  return chooseMediumBox(activePieces(grid), options);
}

}  // namespace plume::scene::vdb_detail
