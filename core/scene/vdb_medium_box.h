#pragma once
/// Private to core/scene (includes OpenVDB): the box of a grid that loading densifies — where its
/// medium is, with outliers (OutlierOptions) left out.
///
/// A grid's active voxels are taken as pieces (each leaf's active box and voxel count, each active
/// tile), grouped into neighbourhoods (pieces whose 8³ nodes lie within one node of each other),
/// and the groups holding a large enough share of the voxels make the core box — of the voxels in
/// leaves when there are leaves, since a tile made active by one flipped bit holds 128³ or more
/// voxels. Smaller groups inside the core box grown by a quarter of its size on each side are
/// kept; the others are the outliers. When a grid without tiles has nodes filling at least an
/// eighth of its whole active box nothing is grouped: no outlier can then cost more than eight
/// times the medium's own memory.
#include <cstdint>
#include <vector>

#include <openvdb/openvdb.h>

#include "scene/volume.h"

namespace plume::scene::vdb_detail {

/// Active voxels of one leaf (its active box) or one active tile.
struct VoxelPiece {
  openvdb::CoordBBox box;
  std::int64_t voxels = 0;
  bool tile = false;
};

struct MediumBox {
  openvdb::CoordBBox box;               ///< what to densify (empty for a grid without active voxels)
  std::int64_t activeVoxels = 0;        ///< of the whole grid
  std::int64_t outlierVoxels = 0;       ///< left out of `box`
  std::vector<VoxelPiece> outliers;     ///< one per group left out (its box and voxels), largest first
};

/// The pieces of a grid's active voxels (float, double, vec3s or vec3d grids).
std::vector<VoxelPiece> activePieces(const openvdb::GridBase& grid);

/// Groups pieces and chooses the box (the policy decides whether outliers are left out; the caller
/// warns or refuses).
MediumBox chooseMediumBox(const std::vector<VoxelPiece>& pieces, const OutlierOptions& options);

/// activePieces then chooseMediumBox.
MediumBox findMediumBox(const openvdb::GridBase& grid, const OutlierOptions& options);

}  // namespace plume::scene::vdb_detail
