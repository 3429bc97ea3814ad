/// OpenVDB sequences as a VolumeSource, and VDB export (see vdb_source.h).
///
/// Conventions:
/// - A grid is densified over its active voxel bounding box; the dense cell (0,0,0) is VDB voxel
///   bbox.min, so index→world = worldFromFile · (VDB linear map) · translate(bbox.min). Inside
///   the box every voxel takes the tree's value there (active or not, tiles included).
/// - Staggered (MAC) vec3 grids: component a at voxel (i,j,k) sits on the face at index − ½
///   along axis a; the cell-centred value averages the faces at voxel i and i+1 of that axis.
/// - Units: temperature → Kelvin (offset + scale × value), velocity × velocityScale and rotated
///   by the linear part of worldFromFile; density and colour are left as stored.
/// - Non-finite values are checked over the densified box (inspect() counts active values).
#include "scene/vdb_source.h"

#include <fstream>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>
#include <regex>
#include <set>

#include <openvdb/io/File.h>
#include <openvdb/tree/LeafManager.h>
#include <glm/gtc/matrix_transform.hpp>

#include "scene/vdb_common.h"
#include "scene/vdb_medium_box.h"
#include "scene/vdb_raw_io.h"
#include "scene/vdb_structure.h"
#include "util/error.h"
#include "util/memory_budget.h"
#include "util/fs.h"
#include "util/log.h"
#include "util/parallel.h"

namespace plume::scene {

namespace {

/// Pseudo-channel of a vec3 colour grid; loads as color_r/g/b.
constexpr const char* kColorVector = "color";

std::string toLower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// ---------------------------------------------------------------------------------------------
// Frame patterns

/// A frame field in a pattern: a run of '#' or a printf integer conversion (%d, %4d, %04d).
struct FrameField {
  std::size_t pos = 0;
  std::size_t len = 0;
  int width = 0;
  bool zeroPad = true;
};

std::vector<FrameField> findFrameFields(const std::string& s) {
  std::vector<FrameField> out;
  for (std::size_t i = 0; i < s.size();) {
    if (s[i] == '#') {
      std::size_t j = i;
      while (j < s.size() && s[j] == '#') ++j;
      out.push_back({i, j - i, int(j - i), true});
      i = j;
    } else if (s[i] == '%') {
      std::size_t j = i + 1;
      if (j < s.size() && s[j] == '%') {
        i = j + 1;
        continue;
      }
      bool zero = false;
      if (j < s.size() && s[j] == '0') {
        zero = true;
        ++j;
      }
      int width = 0;
      while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) width = width * 10 + (s[j++] - '0');
      if (j < s.size() && s[j] == 'd') {
        out.push_back({i, j + 1 - i, width, zero});
        i = j + 1;
      } else {
        ++i;
      }
    } else {
      ++i;
    }
  }
  return out;
}

std::string formatFrame(int frame, const FrameField& f) {
  return f.zeroPad ? fmt::format("{:0{}d}", frame, f.width) : fmt::format("{:{}d}", frame, f.width);
}

/// Regex matching file names produced by a pattern's file-name part; group 1 is the number.
std::regex patternRegex(const std::string& name) {
  const auto fields = findFrameFields(name);
  std::string re;
  std::size_t at = 0;
  bool first = true;
  auto literal = [&](std::size_t from, std::size_t to) {
    for (std::size_t i = from; i < to; ++i) {
      const char c = name[i];
      if (std::string_view("\\^$.|?*+()[]{}").find(c) != std::string_view::npos) re += '\\';
      if (c == '%' && i + 1 < to && name[i + 1] == '%') ++i;
      re += c;
    }
  };
  for (const FrameField& f : fields) {
    literal(at, f.pos);
    re += first ? "\\s*(-?\\d+)" : "\\s*-?\\d+";
    first = false;
    at = f.pos + f.len;
  }
  literal(at, name.size());
  return std::regex(re);
}

// ---------------------------------------------------------------------------------------------
// Grids in a file and their channels

struct FileGrid {
  std::string name;
  std::string type;  ///< "float", "double", "vec3", "vec3d" or OpenVDB's value type name
  std::string gridClass;
};

std::string typeName(const openvdb::GridBase& g) {
  if (g.isType<openvdb::FloatGrid>()) return "float";
  if (g.isType<openvdb::DoubleGrid>()) return "double";
  if (g.isType<openvdb::Vec3SGrid>()) return "vec3";
  if (g.isType<openvdb::Vec3DGrid>()) return "vec3d";
  return g.valueType();
}
bool isScalarType(const std::string& t) {
  return t == "float" || t == "double";
}
bool isVectorType(const std::string& t) {
  return t == "vec3" || t == "vec3d";
}

/// Where one canonical channel comes from.
struct ChannelSource {
  std::string grid;
  bool vector = false;  ///< the channel reads a vec3 grid
  int component = -1;   ///< for a vec3 grid split into scalars (colour): 0, 1, 2
};

std::string listGrids(const std::vector<FileGrid>& grids) {
  std::string s;
  for (const FileGrid& g : grids) s += fmt::format("{}{} ({})", s.empty() ? "" : ", ", g.name, g.type);
  return s.empty() ? "none" : s;
}

const FileGrid* findGrid(const std::vector<FileGrid>& grids, const std::string& name) {
  for (const FileGrid& g : grids)
    if (g.name == name) return &g;
  return nullptr;
}

bool isVectorChannel(const std::string& channel) {
  return channel == channel::kVelocity || channel == kColorVector;
}

/// Adds the channels a grid provides under `channel` (colour vec3 → three components).
void addChannel(std::map<std::string, ChannelSource>& out, const std::string& channel, const std::string& grid) {
  if (channel == kColorVector) {
    const char* parts[3] = {channel::kColorR, channel::kColorG, channel::kColorB};
    for (int c = 0; c < 3; ++c)
      if (!out.count(parts[c])) out[parts[c]] = {grid, true, c};
  } else if (!out.count(channel)) {
    out[channel] = {grid, isVectorChannel(channel), -1};
  }
}

/// Why a VDB file cannot be opened, for a message: a file that starts with OpenVDB's magic number
/// is a VDB that is truncated or corrupt, anything else is not a VDB file. OpenVDB's own text
/// comes tidied (it can carry kilobytes of padding).
std::string unreadableVdb(const std::filesystem::path& path, std::string_view library) {
  std::ifstream in(path, std::ios::binary);
  std::int64_t magic = 0;
  in.read(reinterpret_cast<char*>(&magic), sizeof magic);
  const bool vdb = in.gcount() == std::streamsize(sizeof magic) && magic == openvdb::OPENVDB_MAGIC;
  return fmt::format("{} (OpenVDB: {})", vdb ? "the VDB file is truncated or corrupt" : "not a VDB file",
                     tidyMessage(library, 200));
}

/// The index-to-file matrix of a grid's linear transform. Throws InputError naming `where` when it
/// is not usable: OpenVDB throws ArithmeticError building the affine map of a (nearly) singular
/// one, and a damaged file can also hold non-finite entries. Found by fuzz_vdb (issue 18).
glm::dmat4 affineMatrix(const openvdb::math::Transform& t, const ErrorContext& where) {
  glm::dmat4 m;
  try {
    m = vdb_detail::toGlm(t.baseMap()->getAffineMap()->getMat4());
  } catch (const openvdb::Exception& e) {
    throw InputError(fmt::format("the grid's transform is unusable (OpenVDB: {})", tidyMessage(e.what(), 200)), where);
  }
  const glm::dmat3 linear(m);
  const double det = glm::determinant(linear);
  bool finite = std::isfinite(det);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) finite = finite && std::isfinite(m[c][r]);
  if (!finite || det == 0.0)
    throw InputError(fmt::format("the grid's transform is {} (its voxels would have no size)",
                                 finite ? "singular" : "not finite"),
                     where);
  return m;
}

/// Resolves canonical channels → grids: explicit mapping first, then aliases (grids named
/// exactly like a channel before other aliases), then the channel filter. With `strict`,
/// missing explicitly mapped or requested grids and type mismatches throw InputError.
std::map<std::string, ChannelSource> resolveChannels(const std::vector<FileGrid>& grids, const VdbSequenceOptions& opt,
                                                     const ErrorContext& where, bool strict) {
  std::map<std::string, ChannelSource> out;
  std::set<std::string> used;
  for (const auto& [channel, gridName] : opt.gridMapping) {
    if (!findGrid(grids, gridName)) {
      if (!strict) continue;
      ErrorContext ctx = where;
      ctx.grid = gridName;
      throw InputError(fmt::format("grid '{}' mapped to channel '{}' is not in the file; grids present: {}", gridName,
                                   channel, listGrids(grids)),
                       ctx);
    }
    addChannel(out, channel, gridName);
    used.insert(gridName);
  }
  std::vector<const FileGrid*> order;
  for (const FileGrid& g : grids)
    if (canonicalChannelForGridName(g.name) == g.name) order.push_back(&g);
  for (const FileGrid& g : grids)
    if (canonicalChannelForGridName(g.name) != g.name) order.push_back(&g);
  for (const FileGrid* g : order) {
    if (used.count(g->name)) continue;
    const std::string channel = canonicalChannelForGridName(g->name);
    if (channel.empty()) continue;
    addChannel(out, channel, g->name);
  }
  if (!opt.channels.empty()) {
    std::set<std::string> wanted;
    for (const std::string& c : opt.channels) {
      if (c == kColorVector) {
        wanted.insert({channel::kColorR, channel::kColorG, channel::kColorB});
      } else {
        wanted.insert(c);
      }
    }
    for (const std::string& c : wanted)
      if (!out.count(c) && strict)
        throw InputError(fmt::format("requested channel '{}' has no grid (no mapping or alias matches); "
                                     "grids present: {}",
                                     c, listGrids(grids)),
                         where);
    for (auto it = out.begin(); it != out.end();) it = wanted.count(it->first) ? std::next(it) : out.erase(it);
  }
  for (auto it = out.begin(); it != out.end();) {
    const FileGrid& g = *findGrid(grids, it->second.grid);
    const bool ok = it->second.vector ? isVectorType(g.type) : isScalarType(g.type);
    if (ok) {
      ++it;
      continue;
    }
    if (!strict) {
      it = out.erase(it);
      continue;
    }
    ErrorContext ctx = where;
    ctx.grid = g.name;
    throw InputError(fmt::format("grid '{}' has type {} but channel '{}' needs a {} grid", g.name, g.type, it->first,
                                 it->second.vector ? "vec3" : "float"),
                     ctx);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Densification

/// Values of a grid over an index box, one float array per component.
struct DenseBlock {
  openvdb::Coord origin;
  glm::ivec3 dims{0};
  int components = 1;
  std::array<DenseGrid, 3> grids;  ///< one per component, identity transform until placed
  std::array<float, 3> background{0.0f, 0.0f, 0.0f};

  std::vector<float>& data(int c) { return grids[std::size_t(c)].data(); }
  const std::vector<float>& data(int c) const { return grids[std::size_t(c)].data(); }

  std::size_t index(int x, int y, int z) const {
    return (std::size_t(z - origin.z()) * dims.y + (y - origin.y())) * dims.x + (x - origin.x());
  }
  std::size_t size() const { return std::size_t(dims.x) * dims.y * dims.z; }
};

template <typename T>
float component(const T& v, int c) {
  if constexpr (openvdb::VecTraits<T>::IsVec) {
    return float(v[c]);
  } else {
    (void)c;
    return float(v);
  }
}

template <typename GridT>
DenseBlock densify(const GridT& grid, const openvdb::CoordBBox& box, const RunContext& ctx) {
  using TreeT = typename GridT::TreeType;
  using ValueT = typename GridT::ValueType;
  constexpr int N = openvdb::VecTraits<ValueT>::Size;
  DenseBlock b;
  b.components = N;
  b.origin = box.min();
  b.dims = glm::ivec3(box.dim().x(), box.dim().y(), box.dim().z());
  const ValueT bg = grid.background();
  for (int c = 0; c < N; ++c) {
    b.background[c] = component(bg, c);
    b.grids[std::size_t(c)] = DenseGrid(b.dims, glm::dmat4(1.0), b.background[c]);
  }
  auto fill = [&](const openvdb::CoordBBox& region, const ValueT& v) {
    for (int z = region.min().z(); z <= region.max().z(); ++z)
      for (int y = region.min().y(); y <= region.max().y(); ++y) {
        const std::size_t row = b.index(region.min().x(), y, z);
        const int n = region.max().x() - region.min().x() + 1;
        for (int c = 0; c < N; ++c) std::fill_n(b.data(c).begin() + std::ptrdiff_t(row), n, component(v, c));
      }
  };
  typename TreeT::ValueAllCIter tiles = grid.tree().cbeginValueAll();
  tiles.setMaxDepth(TreeT::ValueAllCIter::LEAF_DEPTH - 1);
  for (; tiles; ++tiles) {
    if (*tiles == bg) continue;
    openvdb::CoordBBox tb;
    tiles.getBoundingBox(tb);
    if (!tb.hasOverlap(box)) continue;
    tb.intersect(box);
    fill(tb, *tiles);
  }
  openvdb::tree::LeafManager<const TreeT> leaves(grid.tree());
  parallelFor(
      ctx, 0, std::int64_t(leaves.leafCount()),
      [&](std::int64_t n) {
        const auto& leaf = leaves.leaf(std::size_t(n));
        openvdb::CoordBBox lb = leaf.getNodeBoundingBox();
        if (!lb.hasOverlap(box)) return;
        lb.intersect(box);
        for (int z = lb.min().z(); z <= lb.max().z(); ++z)
          for (int y = lb.min().y(); y <= lb.max().y(); ++y) {
            std::size_t idx = b.index(lb.min().x(), y, z);
            for (int x = lb.min().x(); x <= lb.max().x(); ++x, ++idx) {
              const ValueT& v = leaf.getValue(openvdb::Coord(x, y, z));
              for (int c = 0; c < N; ++c) b.data(c)[idx] = component(v, c);
            }
          }
      },
      8);
  return b;
}

std::string indexBox(const openvdb::CoordBBox& b) {
  return fmt::format("index ({}, {}, {}) to ({}, {}, {})", b.min().x(), b.min().y(), b.min().z(), b.max().x(),
                     b.max().y(), b.max().z());
}

/// What a grid's outliers are, for a warning or an error.
std::string describeOutliers(const vdb_detail::MediumBox& m) {
  const vdb_detail::VoxelPiece& first = m.outliers.front();
  std::string s = fmt::format("{} of its {} active voxels lie far from the medium, in {} group{} ({} voxel{} at {}", m.outlierVoxels,
                              m.activeVoxels, m.outliers.size(), m.outliers.size() == 1 ? "" : "s", first.voxels,
                              first.voxels == 1 ? "" : "s", indexBox(first.box));
  if (m.outliers.size() > 1) s += fmt::format(", and {} more", m.outliers.size() - 1);
  return s + ")";
}

/// The box loading densifies for a grid (vdb_medium_box.h): outliers left out with a warning,
/// kept, or refused, as the scene's "outliers" setting says.
openvdb::CoordBBox mediumBoxOf(const openvdb::GridBase& grid, const OutlierOptions& options, const ErrorContext& where) {
  const vdb_detail::MediumBox m = vdb_detail::findMediumBox(grid, options);
  if (m.outliers.empty() || options.policy == OutlierOptions::Policy::Keep) return m.box;
  if (options.policy == OutlierOptions::Policy::Error)
    throw InputError(describeOutliers(m) + " — refused, as the scene's volume says \"outliers\": \"error\" (\"clip\" "
                                           "leaves them out, \"keep\" loads them)",
                     where);
  log::warn("{}", formatWithContext(describeOutliers(m) + fmt::format("; left out: loading {} only (set \"outliers\": "
                                                                      "\"keep\" in the scene's volume to load them)",
                                                                      indexBox(m.box)),
                                    where));
  return m.box;
}

/// Finds NaN/Inf voxels in a block and applies the policy (throws for Error).
void handleNonFinite(DenseBlock& b, NonFinitePolicy policy, const glm::dmat4& vdbIndexToWorld,
                     const ErrorContext& where, const RunContext& ctx) {
  const int nz = b.dims.z;
  if (nz == 0) return;
  std::vector<std::int64_t> counts(std::size_t(nz), 0);
  std::vector<std::size_t> firsts(std::size_t(nz), std::numeric_limits<std::size_t>::max());
  const std::size_t slice = std::size_t(b.dims.x) * b.dims.y;
  parallelFor(ctx, 0, nz, [&](std::int64_t z) {
    std::int64_t count = 0;
    std::size_t first = std::numeric_limits<std::size_t>::max();
    for (std::size_t i = std::size_t(z) * slice, e = i + slice; i < e; ++i) {
      bool bad = false;
      for (int c = 0; c < b.components; ++c) bad |= !std::isfinite(b.data(c)[i]);
      if (bad) {
        ++count;
        first = std::min(first, i);
      }
    }
    counts[std::size_t(z)] = count;
    firsts[std::size_t(z)] = first;
  });
  std::int64_t total = 0;
  std::size_t first = std::numeric_limits<std::size_t>::max();
  for (int z = 0; z < nz; ++z) {
    total += counts[std::size_t(z)];
    first = std::min(first, firsts[std::size_t(z)]);
  }
  if (total == 0) return;
  const openvdb::Coord at(b.origin.x() + int(first % std::size_t(b.dims.x)),
                          b.origin.y() + int((first / std::size_t(b.dims.x)) % std::size_t(b.dims.y)),
                          b.origin.z() + int(first / slice));
  const glm::dvec3 world(vdbIndexToWorld * glm::dvec4(at.x(), at.y(), at.z(), 1.0));
  const std::string location = fmt::format("first at voxel ({}, {}, {}), world position ({:.6g}, {:.6g}, {:.6g})",
                                           at.x(), at.y(), at.z(), world.x, world.y, world.z);
  if (policy == NonFinitePolicy::Error)
    throw InputError(fmt::format("{} non-finite value(s) (NaN/Inf); {}", total, location), where);
  for (int c = 0; c < b.components; ++c) {
    std::vector<float>& d = b.data(c);
    float lo = std::numeric_limits<float>::infinity(), hi = -std::numeric_limits<float>::infinity();
    for (float v : d)
      if (std::isfinite(v)) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    if (lo > hi) lo = hi = 0.0f;
    for (float& v : d) {
      if (std::isfinite(v)) continue;
      if (policy == NonFinitePolicy::Zero) {
        v = 0.0f;
      } else {
        v = std::isnan(v) ? std::clamp(0.0f, lo, hi) : (v > 0.0f ? hi : lo);
      }
    }
  }
  log::warn("{}", formatWithContext(
                      fmt::format("{} non-finite value(s) replaced by {} ({})", total,
                                  policy == NonFinitePolicy::Zero ? "zero" : "the nearest finite bound", location),
                      where));
}

/// Warns about values far beyond the rest of a grid: with half its nonzero magnitudes under 2^e,
/// values of 2^(e + 40) (10¹²×) and more are what a flipped high exponent bit, or a flipped bit
/// in compressed data garbling a leaf, makes of voxels (the VDB format has no checksum to tell
/// otherwise); a real medium spans far less above its median. Found from a histogram of the
/// floats' binary exponents, one pass.
void warnFarBeyondTheRest(const DenseBlock& b, const ErrorContext& where, const RunContext& ctx) {
  constexpr int kGap = 40;
  const int nz = b.dims.z;
  if (nz == 0) return;
  const std::size_t slice = std::size_t(b.dims.x) * b.dims.y;
  std::vector<std::array<std::int64_t, 256>> histograms(static_cast<std::size_t>(nz));
  parallelFor(ctx, 0, nz, [&](std::int64_t z) {
    std::array<std::int64_t, 256>& h = histograms[std::size_t(z)];
    h.fill(0);
    for (int c = 0; c < b.components; ++c)
      for (std::size_t i = std::size_t(z) * slice, e = i + slice; i < e; ++i) {
        const float v = b.data(c)[i];
        if (v != 0.0f && std::isfinite(v)) ++h[(std::bit_cast<std::uint32_t>(v) >> 23) & 0xFF];
      }
  });
  std::array<std::int64_t, 256> all{};
  for (const auto& h : histograms)
    for (int e = 0; e < 256; ++e) all[std::size_t(e)] += h[std::size_t(e)];
  std::int64_t total = 0;
  for (std::int64_t n : all) total += n;
  if (total == 0) return;
  int bulk = 0;  // the exponent under which half the values lie
  for (std::int64_t seen = 0; bulk < 256 && double(seen += all[std::size_t(bulk)]) < 0.5 * double(total);) ++bulk;
  std::int64_t far = 0;
  int top = 0;
  for (int e = bulk + kGap; e < 256; ++e)
    if (all[std::size_t(e)] > 0) {
      far += all[std::size_t(e)];
      top = e;
    }
  if (far == 0) return;
  log::warn("{}", formatWithContext(fmt::format("{} value(s) lie 10¹² times or more beyond the rest (up to about "
                                                "{:.3g}, where half the values are under {:.3g}): is the file "
                                                "damaged?",
                                                far, std::ldexp(1.0, top - 126), std::ldexp(1.0, bulk - 126)),
                                    where));
}

DenseGrid toDenseGrid(DenseBlock& b, int c, const glm::dmat4& indexToWorld) {
  DenseGrid g = std::move(b.grids[std::size_t(c)]);
  g.setIndexToWorld(indexToWorld);
  return g;
}

glm::dmat4 translation(const openvdb::Coord& c) {
  return glm::translate(glm::dmat4(1.0), glm::dvec3(c.x(), c.y(), c.z()));
}

// ---------------------------------------------------------------------------------------------
// Statistics for inspect()

struct Stats {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  glm::dvec3 clo{std::numeric_limits<double>::infinity()};
  glm::dvec3 chi{-std::numeric_limits<double>::infinity()};
  std::int64_t nonFinite = 0;

  template <typename T>
  void add(const T& v, std::int64_t count) {
    if constexpr (openvdb::VecTraits<T>::IsVec) {
      const glm::dvec3 d{double(v[0]), double(v[1]), double(v[2])};
      if (!std::isfinite(d.x) || !std::isfinite(d.y) || !std::isfinite(d.z)) {
        nonFinite += count;
        return;
      }
      clo = glm::min(clo, d);
      chi = glm::max(chi, d);
      const double len = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
      lo = std::min(lo, len);
      hi = std::max(hi, len);
    } else {
      const double d = double(v);
      if (!std::isfinite(d)) {
        nonFinite += count;
        return;
      }
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
  }
  void join(const Stats& o) {
    lo = std::min(lo, o.lo);
    hi = std::max(hi, o.hi);
    clo = glm::min(clo, o.clo);
    chi = glm::max(chi, o.chi);
    nonFinite += o.nonFinite;
  }
};

template <typename GridT>
void fillStats(const GridT& grid, GridInfo& info, const RunContext& ctx) {
  using TreeT = typename GridT::TreeType;
  openvdb::tree::LeafManager<const TreeT> leaves(grid.tree());
  std::vector<Stats> parts(leaves.leafCount());
  parallelFor(
      ctx, 0, std::int64_t(leaves.leafCount()),
      [&](std::int64_t n) {
        Stats& s = parts[std::size_t(n)];
        for (auto it = leaves.leaf(std::size_t(n)).cbeginValueOn(); it; ++it) s.add(*it, 1);
      },
      8);
  Stats total;
  typename TreeT::ValueOnCIter tiles = grid.tree().cbeginValueOn();
  tiles.setMaxDepth(TreeT::ValueOnCIter::LEAF_DEPTH - 1);
  for (; tiles; ++tiles) total.add(*tiles, std::int64_t(tiles.getVoxelCount()));
  for (const Stats& s : parts) total.join(s);
  info.nonFinite = total.nonFinite;
  if (total.lo <= total.hi) {
    info.min = total.lo;
    info.max = total.hi;
  }
  if constexpr (openvdb::VecTraits<typename GridT::ValueType>::IsVec) {
    if (total.lo <= total.hi) {
      info.minVec = total.clo;
      info.maxVec = total.chi;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The source

class VdbSequence final : public VolumeSource {
 public:
  explicit VdbSequence(VdbSequenceOptions options) : opt_(std::move(options)) {
    if (opt_.pattern.empty()) throw InputError("VDB sequence without a file pattern", {.key = "pattern"});
    if (opt_.velocityLayout != "auto" && opt_.velocityLayout != "staggered" && opt_.velocityLayout != "centred")
      throw InputError(fmt::format("velocity layout '{}' is not one of auto, staggered, centred", opt_.velocityLayout),
                       {.file = opt_.pattern, .key = "velocityLayout"});
  }

  std::string describe() const override { return fmt::format("VDB sequence {}", opt_.pattern); }

  VolumeFrame load(int frame, const RunContext& ctx) const override;
  std::vector<GridInfo> inspect(int frame, const RunContext& ctx) const override;
  std::vector<std::string> channels() const override;

 private:
  struct Opened {
    std::filesystem::path path;
    std::unique_ptr<openvdb::io::File> file;
    std::vector<FileGrid> grids;
  };
  struct TransformRef {
    int frame = 0;
    glm::dmat3 linear{1.0};
  };

  std::filesystem::path fileFor(int frame) const {
    return expandFramePattern(opt_.pattern, frame + opt_.fileFrameOffset);
  }
  Opened open(const std::filesystem::path& path, std::optional<int> frame) const;
  openvdb::GridBase::Ptr readGrid(Opened& f, const std::string& name, const ErrorContext& where) const;
  glm::dmat4 linearTransform(const openvdb::GridBase& g, const ErrorContext& where) const;
  void checkConsistent(const std::string& grid, int frame, const glm::dmat4& m, const ErrorContext& where) const;

  VdbSequenceOptions opt_;
  mutable std::mutex mutex_;
  mutable std::map<std::string, TransformRef> firstTransforms_;
};

VdbSequence::Opened VdbSequence::open(const std::filesystem::path& path, std::optional<int> frame) const {
  vdb_detail::ensureOpenVdbInitialized();
  const ErrorContext where{.file = path.string(), .frame = frame};
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw InputError(fmt::format("VDB file does not exist (pattern '{}')", opt_.pattern), where);
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError("VDB path is not a regular file", where);
  checkVdbStructure(path, where);  // before OpenVDB trusts the file's counts and sizes
  Opened f;
  f.path = path;
  f.file = std::make_unique<openvdb::io::File>(path.string());
  try {
    f.file->open(false);
    const std::uint32_t version = f.file->fileVersion();
    if (version < openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION || version > openvdb::OPENVDB_FILE_VERSION)
      throw InputError(
          fmt::format("corrupt or unsupported VDB header (file format version {}; this reader "
                      "handles {} to {})",
                      version, openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION, openvdb::OPENVDB_FILE_VERSION),
          where);
    openvdb::GridPtrVecPtr meta = f.file->readAllGridMetadata();
    for (const auto& g : *meta)
      f.grids.push_back({g->getName(), typeName(*g), openvdb::GridBase::gridClassToString(g->getGridClass())});
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(unreadableVdb(path, e.what()), where);
  }
  return f;
}

openvdb::GridBase::Ptr VdbSequence::readGrid(Opened& f, const std::string& name, const ErrorContext& where) const {
  try {
    return f.file->readGrid(name);
  } catch (const std::exception& e) {
    throw InputError(fmt::format("cannot read the grid: the file is truncated or corrupt (OpenVDB: {})",
                                 tidyMessage(e.what(), 200)),
                     where);
  }
}

glm::dmat4 VdbSequence::linearTransform(const openvdb::GridBase& g, const ErrorContext& where) const {
  const openvdb::math::Transform& t = g.constTransform();
  if (!t.isLinear())
    throw InputError(
        fmt::format("grid has a non-linear transform ({}); only linear (affine) transforms are supported", t.mapType()),
        where);
  return affineMatrix(t, where);
}

void VdbSequence::checkConsistent(const std::string& grid, int frame, const glm::dmat4& m,
                                  const ErrorContext& where) const {
  const glm::dmat3 lin(m);
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = firstTransforms_.find(grid);
  if (it == firstTransforms_.end()) {
    firstTransforms_[grid] = {frame, lin};
    return;
  }
  const TransformRef& ref = it->second;
  if (ref.frame == frame) return;
  const glm::dvec3 size(glm::length(lin[0]), glm::length(lin[1]), glm::length(lin[2]));
  const glm::dvec3 refSize(glm::length(ref.linear[0]), glm::length(ref.linear[1]), glm::length(ref.linear[2]));
  const double tol = 1e-6 * std::max({refSize.x, refSize.y, refSize.z});
  const glm::dvec3 diff = glm::abs(size - refSize);
  if (diff.x > tol || diff.y > tol || diff.z > tol)
    throw InputError(fmt::format("voxel size ({:.6g}, {:.6g}, {:.6g}) in frame {} differs from ({:.6g}, {:.6g}, "
                                 "{:.6g}) in frame {}, the first frame loaded; every frame needs the same lattice",
                                 size.x, size.y, size.z, frame, refSize.x, refSize.y, refSize.z, ref.frame),
                     where);
  for (int a = 0; a < 3; ++a) {
    const double cosine = glm::dot(lin[a], ref.linear[a]) / (size[a] * refSize[a]);
    if (cosine < 1.0 - 1e-9)
      throw InputError(fmt::format("grid rotation in frame {} differs from frame {}, the first frame loaded "
                                   "(index axis {} turned by {:.4g} degrees)",
                                   frame, ref.frame, "xyz"[a], glm::degrees(std::acos(std::clamp(cosine, -1.0, 1.0)))),
                       where);
  }
}

VolumeFrame VdbSequence::load(int frame, const RunContext& ctx) const {
  const std::filesystem::path path = fileFor(frame);
  Opened f = open(path, frame);
  const ErrorContext fileWhere{.file = path.string(), .frame = frame};
  if (f.grids.empty()) throw InputError("VDB file contains no grids (empty or truncated file)", fileWhere);
  const auto sources = resolveChannels(f.grids, opt_, fileWhere, true);
  // A frame of the whole medium without its density would compute as empty: refuse it, unless the
  // caller asked for other channels only.
  const bool wantsDensity =
      opt_.channels.empty() || std::find(opt_.channels.begin(), opt_.channels.end(), channel::kDensity) != opt_.channels.end();
  if (wantsDensity && !sources.count(channel::kDensity))
    throw InputError(fmt::format("no density grid: no grid is named density or one of its aliases, and none is mapped "
                                 "to it (a scene's \"grids\": {{\"density\": \"NAME\"}}); grids present: {}",
                                 listGrids(f.grids)),
                     fileWhere);
  std::map<std::string, std::vector<std::pair<std::string, ChannelSource>>> byGrid;
  for (const auto& [channel, src] : sources) byGrid[src.grid].emplace_back(channel, src);

  VolumeFrame out;
  out.frame = frame;
  const glm::dmat3 worldLinear(opt_.worldFromFile);
  const bool rotateVectors = worldLinear != glm::dmat3(1.0);
  std::size_t done = 0;
  double frameBytes = 0.0;  // what the frame's dense grids take so far
  for (const auto& [gridName, uses] : byGrid) {
    ctx.cancel.check();
    ctx.report(double(done++) / double(byGrid.size()), "loading VDB grids");
    ErrorContext where = fileWhere;
    where.grid = gridName;
    openvdb::GridBase::Ptr grid = readGrid(f, gridName, where);
    const glm::dmat4 fileMatrix = linearTransform(*grid, where);
    checkConsistent(gridName, frame, fileMatrix, where);
    const openvdb::CoordBBox active = mediumBoxOf(*grid, opt_.outliers, where);
    const bool empty = active.empty();
    const bool staggered = opt_.velocityLayout == "staggered" ||
                           (opt_.velocityLayout == "auto" && grid->getGridClass() == openvdb::GRID_STAGGERED);
    bool needsCentredVelocity = false;
    for (const auto& use : uses) needsCentredVelocity |= use.first == channel::kVelocity;

    std::string channelNames;
    for (const auto& use : uses) channelNames += (channelNames.empty() ? "" : ", ") + use.first;
    if (empty)
      log::warn("{}",
                formatWithContext(fmt::format("grid has no active voxels; channel {} is empty", channelNames), where));

    const openvdb::CoordBBox box = empty ? openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(-1)) : active;
    openvdb::CoordBBox readBox = box;
    if (needsCentredVelocity && staggered && !empty) readBox.max() += openvdb::Coord(1);
    if (!empty) {
      // The dense block and the grids made from it, per component, before any is allocated: a
      // stray voxel far from the rest (one flipped bit) must not make a box of many gigabytes.
      const openvdb::Coord d = readBox.dim();
      const double voxels = double(d.x()) * double(d.y()) * double(d.z());
      const int components = isVectorType(findGrid(f.grids, gridName)->type) ? 3 : 1;
      frameBytes += voxels * 4.0 * components * 2.0;
      memory::require(std::uint64_t(std::min(frameBytes, 1.8e19)),
                      fmt::format("densifying its active box {}×{}×{} ({})", d.x(), d.y(), d.z(), indexBox(readBox)),
                      where);
    }
    DenseBlock block;
    vdb_detail::dispatch(*grid, [&](const auto& typed) { block = densify(typed, readBox, ctx); });
    if (empty) block.dims = glm::ivec3(0);
    handleNonFinite(block, opt_.nonFinite, opt_.worldFromFile * fileMatrix, where, ctx);
    warnFarBeyondTheRest(block, where, ctx);
    const glm::dmat4 indexToWorld = opt_.worldFromFile * fileMatrix * translation(box.min());

    for (const auto& [channel, src] : uses) {
      if (channel == channel::kVelocity) {
        const glm::ivec3 dims = empty ? glm::ivec3(0) : glm::ivec3(box.dim().x(), box.dim().y(), box.dim().z());
        const double scale = opt_.units.velocityScale;
        glm::dvec3 bg(block.background[0], block.background[1], block.background[2]);
        bg = scale * (worldLinear * bg);
        if (!staggered) {
          VectorGrid v{toDenseGrid(block, 0, indexToWorld), toDenseGrid(block, 1, indexToWorld),
                       toDenseGrid(block, 2, indexToWorld)};
          v.x.setBackground(float(bg.x));
          v.y.setBackground(float(bg.y));
          v.z.setBackground(float(bg.z));
          if (rotateVectors || scale != 1.0) {
            parallelFor(
                ctx, 0, v.x.voxelCount(),
                [&](std::int64_t n) {
                  const std::size_t o = std::size_t(n);
                  glm::dvec3 c(v.x.data()[o], v.y.data()[o], v.z.data()[o]);
                  c = scale * (worldLinear * c);
                  v.x.data()[o] = float(c.x);
                  v.y.data()[o] = float(c.y);
                  v.z.data()[o] = float(c.z);
                },
                4096);
          }
          out.velocity = std::move(v);
          continue;
        }
        VectorGrid v{DenseGrid(dims, indexToWorld, float(bg.x)), DenseGrid(dims, indexToWorld, float(bg.y)),
                     DenseGrid(dims, indexToWorld, float(bg.z))};
        const std::size_t rawX = std::size_t(block.dims.x), rawXY = rawX * std::size_t(block.dims.y);
        const std::size_t step[3] = {1, rawX, rawXY};
        parallelFor(ctx, 0, dims.z, [&](std::int64_t z) {
          for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x) {
              const std::size_t r = std::size_t(z) * rawXY + std::size_t(y) * rawX + std::size_t(x);
              glm::dvec3 c;
              for (int a = 0; a < 3; ++a) {
                const std::vector<float>& d = block.data(a);
                c[a] = 0.5 * (double(d[r]) + double(d[r + step[a]]));
              }
              if (rotateVectors) c = worldLinear * c;
              c *= scale;
              const std::size_t o = v.x.linearIndex(x, y, int(z));
              v.x.data()[o] = float(c.x);
              v.y.data()[o] = float(c.y);
              v.z.data()[o] = float(c.z);
            }
        });
        out.velocity = std::move(v);
        continue;
      }
      const int c = src.component < 0 ? 0 : src.component;
      DenseBlock copy;
      DenseBlock& use = uses.size() > 1 ? (copy = block) : block;
      DenseGrid g = toDenseGrid(use, c, indexToWorld);
      if (channel == channel::kTemperature &&
          (opt_.units.temperatureScale != 1.0 || opt_.units.temperatureOffset != 0.0)) {
        const double s = opt_.units.temperatureScale, o = opt_.units.temperatureOffset;
        g.setBackground(float(o + s * g.background()));
        std::vector<float>& d = g.data();
        parallelFor(
            ctx, 0, std::int64_t(d.size()),
            [&](std::int64_t i) { d[std::size_t(i)] = float(o + s * d[std::size_t(i)]); }, 4096);
      }
      out.scalars[channel] = std::move(g);
    }
  }
  ctx.report(1.0, "loading VDB grids");
  return out;
}

std::vector<GridInfo> VdbSequence::inspect(int frame, const RunContext& ctx) const {
  const std::filesystem::path path = fileFor(frame);
  Opened f = open(path, frame);
  const ErrorContext fileWhere{.file = path.string(), .frame = frame};
  const auto sources = resolveChannels(f.grids, opt_, fileWhere, false);
  const auto compression = readVdbGridCompression(path);
  std::vector<GridInfo> out;
  for (const FileGrid& fg : f.grids) {
    ErrorContext where = fileWhere;
    where.grid = fg.name;
    openvdb::GridBase::Ptr grid = readGrid(f, fg.name, where);
    GridInfo info;
    info.name = fg.name;
    for (const auto& [channel, src] : sources)
      if (src.grid == fg.name) {
        info.channel = src.component >= 0 ? kColorVector : channel;
        break;
      }
    info.type = fg.type;
    info.gridClass = fg.gridClass;
    const bool floating = isScalarType(fg.type) || isVectorType(fg.type);
    info.storage = floating ? (grid->saveFloatAsHalf() ? "half" : "full") : "";
    if (auto it = compression.find(fg.name); it != compression.end())
      info.storage += (info.storage.empty() ? "" : ", ") + it->second;
    info.activeVoxels = std::int64_t(grid->activeVoxelCount());
    const openvdb::math::Transform& t = grid->constTransform();
    if (t.isLinear()) {
      const glm::dmat4 m = opt_.worldFromFile * affineMatrix(t, where);
      info.voxelSize = {glm::length(glm::dvec3(m[0])), glm::length(glm::dvec3(m[1])), glm::length(glm::dvec3(m[2]))};
    } else {
      try {
        const openvdb::Vec3d vs = t.voxelSize();
        info.voxelSize = {vs.x(), vs.y(), vs.z()};
      } catch (const openvdb::Exception& e) {
        throw InputError(fmt::format("the grid's transform is unusable (OpenVDB: {})", tidyMessage(e.what(), 200)),
                         where);
      }
    }
    const vdb_detail::MediumBox medium = vdb_detail::findMediumBox(*grid, opt_.outliers);
    info.outlierVoxels = medium.outlierVoxels;
    info.outlierGroups = int(medium.outliers.size());
    const openvdb::CoordBBox box = medium.box;
    if (info.activeVoxels > 0 && !box.empty()) {
      info.indexMin = {box.min().x(), box.min().y(), box.min().z()};
      info.indexMax = {box.max().x(), box.max().y(), box.max().z()};
      for (int c = 0; c < 8; ++c) {
        const openvdb::Vec3d p((c & 1) ? box.max().x() + 0.5 : box.min().x() - 0.5,
                               (c & 2) ? box.max().y() + 0.5 : box.min().y() - 0.5,
                               (c & 4) ? box.max().z() + 0.5 : box.min().z() - 0.5);
        const openvdb::Vec3d w = t.indexToWorld(p);
        info.worldBounds.extend(glm::dvec3(opt_.worldFromFile * glm::dvec4(w.x(), w.y(), w.z(), 1.0)));
      }
      vdb_detail::dispatch(*grid, [&](const auto& typed) { fillStats(typed, info, ctx); });
    }
    out.push_back(std::move(info));
  }
  return out;
}

std::vector<std::string> VdbSequence::channels() const {
  std::vector<std::string> out;
  if (!opt_.channels.empty()) {
    for (const std::string& c : opt_.channels) {
      if (c == kColorVector) {
        out.insert(out.end(), {channel::kColorR, channel::kColorG, channel::kColorB});
      } else {
        out.push_back(c);
      }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }
  std::filesystem::path file = opt_.pattern;
  std::optional<int> frame;
  const std::filesystem::path pattern(opt_.pattern);
  if (!findFrameFields(pattern.filename().string()).empty()) {
    const std::regex re = patternRegex(pattern.filename().string());
    const std::filesystem::path dir = pattern.has_parent_path() ? pattern.parent_path() : ".";
    std::optional<long long> best;
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
      std::smatch m;
      const std::string name = entry.path().filename().string();
      if (!std::regex_match(name, m, re)) continue;
      const long long n = std::stoll(m[1].str());
      if (!best || n < *best) {
        best = n;
        file = entry.path();
      }
    }
    if (!best) throw InputError("no file matches the VDB pattern", {.file = opt_.pattern});
    frame = int(*best) - opt_.fileFrameOffset;
  }
  Opened f = open(file, frame);
  for (const auto& [channel, src] : resolveChannels(f.grids, opt_, {.file = file.string(), .frame = frame}, true))
    out.push_back(channel);
  return out;
}

}  // namespace

std::filesystem::path expandFramePattern(const std::string& pattern, int fileFrame) {
  const auto fields = findFrameFields(pattern);
  std::string out;
  std::size_t at = 0;
  for (const FrameField& f : fields) {
    out += pattern.substr(at, f.pos - at);
    out += formatFrame(fileFrame, f);
    at = f.pos + f.len;
  }
  out += pattern.substr(at);
  if (fields.empty()) return pattern;
  std::string unescaped;
  for (std::size_t i = 0; i < out.size(); ++i) {
    unescaped += out[i];
    if (out[i] == '%' && i + 1 < out.size() && out[i + 1] == '%') ++i;
  }
  return unescaped;
}

std::string canonicalChannelForGridName(const std::string& gridName) {
  static const std::map<std::string, std::string> kAliases = [] {
    std::map<std::string, std::string> m = {
        {"density", channel::kDensity},
        {"dens", channel::kDensity},
        {"smoke", channel::kDensity},
        {"temperature", channel::kTemperature},
        {"heat", channel::kTemperature},
        {"temp", channel::kTemperature},
        {"flame", channel::kFlame},
        {"flames", channel::kFlame},
        {"fuel", channel::kFuel},
        {"vel", channel::kVelocity},
        {"velocity", channel::kVelocity},
        {"v", channel::kVelocity},
        {"color", kColorVector},
        {"colour", kColorVector},
        {"cd", kColorVector},
    };
    const char* parts[3] = {channel::kColorR, channel::kColorG, channel::kColorB};
    for (const char* prefix : {"color", "colour", "cd"})
      for (const char* sep : {"_", "."})
        for (int c = 0; c < 3; ++c) {
          m[fmt::format("{}{}{}", prefix, sep, "rgb"[c])] = parts[c];
          m[fmt::format("{}{}{}", prefix, sep, "xyz"[c])] = parts[c];
        }
    return m;
  }();
  auto it = kAliases.find(toLower(gridName));
  return it == kAliases.end() ? std::string() : it->second;
}

std::shared_ptr<const VolumeSource> makeVdbSequence(VdbSequenceOptions options) {
  vdb_detail::ensureOpenVdbInitialized();
  return std::make_shared<VdbSequence>(std::move(options));
}

void writeVdbFrame(const std::filesystem::path& path, const VolumeFrame& frame, bool half) {
  std::vector<VdbRawGrid> grids;
  for (const auto& [name, g] : frame.scalars) {
    VdbRawGrid r;
    r.name = name;
    r.dims = g.dims();
    r.values = g.data();
    r.background = g.background();
    r.activateBackground = false;
    r.indexToWorld = g.indexToWorld();
    r.half = half;
    grids.push_back(std::move(r));
  }
  if (frame.velocity) {
    const VectorGrid& v = *frame.velocity;
    if (v.y.dims() != v.x.dims() || v.z.dims() != v.x.dims())
      throw InputError("velocity components have different lattices; cannot write one vec3 grid",
                       {.file = path.string(), .frame = frame.frame, .grid = channel::kVelocity});
    VdbRawGrid r;
    r.name = channel::kVelocity;
    r.components = 3;
    r.gridClass = "unknown";
    r.dims = v.dims();
    r.values.resize(std::size_t(v.x.voxelCount()) * 3);
    for (std::size_t i = 0, n = std::size_t(v.x.voxelCount()); i < n; ++i) {
      r.values[3 * i] = v.x.data()[i];
      r.values[3 * i + 1] = v.y.data()[i];
      r.values[3 * i + 2] = v.z.data()[i];
    }
    r.background = v.x.background();
    r.activateBackground = false;
    r.indexToWorld = v.x.indexToWorld();
    r.half = half;
    grids.push_back(std::move(r));
  }
  fs::writeAtomically(path, [&](const std::filesystem::path& tmp) { writeVdbRaw(tmp, grids, VdbCompression::Blosc); });
}

}  // namespace plume::scene
