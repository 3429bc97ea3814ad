/// Raw VDB writing and per-grid compression probing (see vdb_raw_io.h).
#include "scene/vdb_raw_io.h"

#include <fstream>
#include <memory>

#include <openvdb/io/Archive.h>
#include <openvdb/io/File.h>
#include <openvdb/io/GridDescriptor.h>

#include "scene/vdb_common.h"
#include "util/error.h"
#include "util/log.h"

namespace plume::scene {

namespace {

openvdb::math::Transform::Ptr makeTransform(const VdbRawGrid& g, const std::filesystem::path& path) {
  if (g.frustum) {
    const openvdb::BBoxd box(openvdb::Vec3d(0.0),
                             openvdb::Vec3d(std::max(g.dims.x, 1), std::max(g.dims.y, 1), std::max(g.dims.z, 1)));
    return openvdb::math::Transform::createFrustumTransform(box, 0.5, 2.0, 1.0);
  }
  try {
    return openvdb::math::Transform::createLinearTransform(vdb_detail::toVdb(g.indexToWorld));
  } catch (const openvdb::Exception& e) {
    throw InputError(fmt::format("index-to-world matrix is not an invertible affine map ({})", e.what()),
                     {.file = path.string(), .grid = g.name});
  }
}

template <typename GridT, typename MakeValue>
typename GridT::Ptr buildGrid(const VdbRawGrid& g, typename GridT::ValueType background, MakeValue&& makeValue) {
  auto grid = GridT::create(background);
  auto acc = grid->getAccessor();
  std::size_t n = 0;
  for (int k = 0; k < g.dims.z; ++k)
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i, ++n) {
        const typename GridT::ValueType v = makeValue(n);
        const openvdb::Coord xyz(g.origin.x + i, g.origin.y + j, g.origin.z + k);
        if (g.activateBackground || !(v == background)) acc.setValue(xyz, v);
      }
  return grid;
}

/// Reads the header and grid descriptors of a VDB file with Archive's own stream tagging, then
/// the compression word at the start of each grid.
class CompressionProbe : public openvdb::io::Archive {
 public:
  std::map<std::string, std::string> run(const std::filesystem::path& path) {
    std::ifstream is(path, std::ios::binary);
    if (!is) throw InputError("cannot open the file for reading", {.file = path.string()});
    auto streamMeta = std::make_shared<openvdb::io::StreamMetadata>();
    streamMeta->setSeekable(true);
    std::map<std::string, std::string> out;
    try {
      readHeader(is);
      openvdb::io::setStreamMetadataPtr(is, streamMeta, /*transfer=*/false);
      setFormatVersion(is);
      setLibraryVersion(is);
      setDataCompression(is);
      openvdb::MetaMap fileMeta;
      fileMeta.readMeta(is);
      if (!inputHasGridOffsets()) return out;
      std::vector<std::pair<std::string, std::int64_t>> positions;
      const std::int32_t count = readGridCount(is);
      for (std::int32_t i = 0; i < count; ++i) {
        openvdb::io::GridDescriptor gd;
        gd.read(is);
        positions.emplace_back(gd.gridName(), gd.getGridPos());
        gd.seekToEnd(is);
      }
      for (const auto& [name, pos] : positions) {
        is.seekg(pos, std::ios_base::beg);
        readGridCompression(is);
        const std::uint32_t flags = openvdb::io::getDataCompression(is);
        out[name] = (flags & openvdb::io::COMPRESS_BLOSC)         ? "blosc"
                    : (flags & openvdb::io::COMPRESS_ZIP)         ? "zip"
                    : (flags & openvdb::io::COMPRESS_ACTIVE_MASK) ? "active-mask"
                                                                  : "none";
      }
    } catch (const openvdb::Exception& e) {
      throw InputError(fmt::format("not a readable VDB file ({})", e.what()), {.file = path.string()});
    }
    return out;
  }
};

}  // namespace

void writeVdbRaw(const std::filesystem::path& path, const std::vector<VdbRawGrid>& grids, VdbCompression compression) {
  vdb_detail::ensureOpenVdbInitialized();
  openvdb::GridPtrVec out;
  for (const VdbRawGrid& g : grids) {
    if (g.components != 1 && g.components != 3)
      throw InputError(fmt::format("{} components per value; a VDB grid here has 1 or 3", g.components),
                       {.file = path.string(), .grid = g.name});
    const glm::ivec3 d = glm::max(g.dims, glm::ivec3(0));
    const std::size_t expected = std::size_t(d.x) * d.y * d.z * std::size_t(g.components);
    if (g.values.size() != expected)
      throw InputError(fmt::format("{} values given for a {}x{}x{} box of {} component(s); expected {}",
                                   g.values.size(), d.x, d.y, d.z, g.components, expected),
                       {.file = path.string(), .grid = g.name});
    VdbRawGrid box = g;
    box.dims = d;
    openvdb::GridBase::Ptr grid;
    if (g.components == 1) {
      auto floats = buildGrid<openvdb::FloatGrid>(box, g.background, [&](std::size_t n) { return g.values[n]; });
      for (const VdbRawGrid::Tile& t : g.tiles)
        floats->tree().addTile(unsigned(t.level), openvdb::Coord(t.origin.x, t.origin.y, t.origin.z), t.value, true);
      for (const auto& [at, value] : g.voxels) floats->tree().setValue(openvdb::Coord(at.x, at.y, at.z), value);
      grid = floats;
    } else {
      grid = buildGrid<openvdb::Vec3SGrid>(box, openvdb::Vec3s(g.background), [&](std::size_t n) {
        return openvdb::Vec3s(g.values[3 * n], g.values[3 * n + 1], g.values[3 * n + 2]);
      });
    }
    grid->setName(g.name);
    grid->setGridClass(openvdb::GridBase::stringToGridClass(g.gridClass));
    grid->setTransform(makeTransform(g, path));
    grid->setSaveFloatAsHalf(g.half);
    for (const auto& [key, value] : g.metadata) grid->insertMeta(key, openvdb::StringMetadata(value));
    out.push_back(grid);
  }
  std::uint32_t flags = openvdb::io::COMPRESS_ACTIVE_MASK;
  if (compression == VdbCompression::Blosc) {
    if (openvdb::io::Archive::hasBloscCompression()) {
      flags |= openvdb::io::COMPRESS_BLOSC;
    } else {
      log::warn("OpenVDB was built without BLOSC; writing {} with ZIP compression", path.string());
      flags |= openvdb::io::COMPRESS_ZIP;
    }
  } else if (compression == VdbCompression::Zip) {
    flags |= openvdb::io::COMPRESS_ZIP;
  }
  try {
    openvdb::io::File file(path.string());
    file.setCompression(flags);
    file.write(out);
    file.close();
  } catch (const openvdb::Exception& e) {
    throw InputError(fmt::format("cannot write the VDB file ({})", e.what()), {.file = path.string()});
  }
}

std::map<std::string, std::string> readVdbGridCompression(const std::filesystem::path& path) {
  vdb_detail::ensureOpenVdbInitialized();
  CompressionProbe probe;
  return probe.run(path);
}

}  // namespace plume::scene
