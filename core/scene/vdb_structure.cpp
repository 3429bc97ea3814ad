/// Structural pre-check of OpenVDB files (see vdb_structure.h).
///
/// The layout, as OpenVDB 10 writes and reads it (io/Archive.cc, io/GridDescriptor.cc,
/// MetaMap.cc, math/Maps.h, tree/RootNode.h, InternalNode.h, LeafNode.h, io/Compression.h).
/// Little-endian throughout; a "string" is a uint32 length and that many bytes.
///
///   header      int64 magic 0x56444220, uint32 file version (222 to 224), uint32 library major
///               and minor version, uint8 has-grid-offsets, the UUID as 36 characters
///   metadata    uint32 count; per entry: string name, string type name, uint32 size, the value
///   grid count  int32
///   per grid (the first right after the grid count, each next one at the previous end offset):
///     descriptor  string unique name, string grid type ("Tree_float_5_4_3", with "_HalfFloat"
///                 appended when saved as half), string instance parent, int64 grid, block and
///                 end offsets
///     grid        at the grid offset: uint32 compression flags, metadata, transform (string map
///                 type, then the map), the tree's topology up to the block offset, its leaf
///                 buffers up to the end offset; an instance has neither (it shares a tree)
///   nothing after the last grid.
/// A tree (tree/*Node.h): int32 buffer count (1); the root: background value, uint32 tile and
/// child counts, the tiles, the children; an internal node (32³ slots, its children 16³): child
/// mask, value mask, its tile values, its children; a leaf (8³ voxels): its value mask. Then the
/// leaf buffers, leaf by leaf in the same order: value mask, per-node metadata byte, inactive
/// values, selection mask, the values (raw, or one ZIP or BLOSC chunk led by an int64 size).
/// In a streamed file (has-grid-offsets 0) the offsets are placeholders and each grid follows
/// its descriptor and the previous grid directly; where a grid ends is found by walking it.
#include "scene/vdb_structure.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <blosc.h>
#include <fmt/format.h>
#include <zlib.h>

namespace plume::scene {

namespace {

static_assert(std::endian::native == std::endian::little, "the VDB check reads little-endian fields in place");

constexpr std::int64_t kMagic = 0x56444220;
constexpr std::uint32_t kFirstVersion = 222;  // OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION
constexpr std::uint32_t kLastVersion = 224;   // OPENVDB_FILE_VERSION_MULTIPASS_IO, OpenVDB 10's
constexpr std::string_view kHalfSuffix = "_HalfFloat";
// io::COMPRESS_* flags, stored per grid.
constexpr std::uint32_t kZip = 0x1, kActiveMask = 0x2, kBlosc = 0x4;
// A blosc chunk's header size, and a bound on what blosc adds to incompressible data
// (BLOSC_MAX_OVERHEAD: 16 in blosc 1, 32 in blosc 2).
constexpr std::uint64_t kBloscHeader = 16, kBloscOverhead = 64;
constexpr std::uint64_t kBloscPadBytes = 128;  // compression::BLOSC_PAD_BYTES
// Registered trees are 5-4-3: log2 of the side of the root's children, their children, leaves.
constexpr std::array<int, 3> kLog2Dim = {5, 4, 3};
constexpr int kLeafLevel = 2;
constexpr std::int32_t kRootChildSide = 1 << (5 + 4 + 3);  // root tiles and children lie on this grid

/// A structural problem: what is wrong, at which byte, in which grid (when known).
struct Damage {
  std::string what;
  std::uint64_t at = 0;
  std::string grid;
  bool notVdb = false;  // not a damaged VDB file but no VDB file at all: `what` is the message
};

// ---------------------------------------------------------------------------------------------
// Bounded reading

/// The cursors that are open at the same time, each with its own window into the file.
enum class Slot { Descriptors, Grid, Topology, Buffers };
constexpr std::size_t kWindow = 16 * 1024;  // bytes read at once; every single read is smaller

/// The file, opened unbuffered (the cursors' windows buffer it) and sized once, and the
/// windows, allocated once for the whole check.
struct VdbFile {
  std::ifstream in;
  std::uint64_t size = 0;
  std::array<std::unique_ptr<char[]>, 4> windows;
  VdbFile() {
    for (auto& w : windows) w.reset(new char[kWindow]);
  }
};

/// Little-endian reads from [pos, limit) of the file through the window of its slot. Every read
/// and skip checks the bytes left before the limit first, so no file-given length sizes a read,
/// a skip or an allocation before it is known to fit. `limitName` names the limit in messages.
class Cursor {
 public:
  Cursor(VdbFile& file, Slot slot, std::uint64_t pos, std::uint64_t limit, std::string_view limitName)
      : file_(file),
        window_(file.windows[std::size_t(slot)].get()),
        pos_(pos),
        limit_(std::min(limit, file.size)),
        limitName_(limitName) {}

  std::uint64_t pos() const { return pos_; }
  std::uint64_t left() const { return limit_ > pos_ ? limit_ - pos_ : 0; }
  std::uint64_t limit() const { return limit_; }
  std::uint64_t fileSize() const { return file_.size; }
  std::string_view limitName() const { return limitName_; }
  void seek(std::uint64_t pos) { pos_ = pos; }
  void setLimit(std::uint64_t limit, std::string_view name) {
    limit_ = std::min(limit, file_.size);
    limitName_ = name;
  }

  /// Throws unless `n` more bytes lie before the limit; `what` names them in the message.
  void need(std::uint64_t n, std::string_view what) const {
    if (n > left())
      throw Damage{fmt::format("{} needs {} bytes, but only {} are left before {}", what, n, left(), limitName_), pos_};
  }
  void read(void* out, std::size_t n, std::string_view what) {
    need(n, what);
    std::memcpy(out, window(n), n);
    pos_ += n;
  }
  template <typename T>
  T num(std::string_view what) {
    T v{};
    read(&v, sizeof v, what);
    return v;
  }
  void skip(std::uint64_t n, std::string_view what) {
    need(n, what);
    pos_ += n;
  }
  /// A string: uint32 length, then the bytes, of which the first `keep` are returned.
  std::string text(std::string_view what, std::size_t keep = 256) {
    const std::uint64_t at = pos_;
    const std::uint32_t n = num<std::uint32_t>(what);
    if (n > left())
      throw Damage{fmt::format("{} claims {} bytes, but only {} are left before {}", what, n, left(), limitName_), at};
    std::string s(std::min<std::size_t>(n, keep), '\0');
    read(s.data(), s.size(), what);
    pos_ += n - s.size();
    return s;
  }

 private:
  /// The next n bytes (n ≤ kWindow, known to lie in the file), reading a new window when needed.
  const char* window(std::size_t n) {
    if (pos_ < start_ || pos_ + n > start_ + filled_) {
      const std::uint64_t want = std::min<std::uint64_t>(kWindow, file_.size - pos_);
      file_.in.clear();
      file_.in.seekg(std::streamoff(pos_));
      file_.in.read(window_, std::streamsize(want));
      start_ = pos_;
      filled_ = std::uint64_t(std::max<std::streamsize>(file_.in.gcount(), 0));
      if (filled_ < n) throw Damage{"the file got shorter while it was being read", pos_};
    }
    return window_ + (pos_ - start_);
  }

  VdbFile& file_;
  char* window_;
  std::uint64_t pos_, limit_;
  std::string_view limitName_;
  std::uint64_t start_ = 0, filled_ = 0;  // the stretch of the file in the window
};

// ---------------------------------------------------------------------------------------------
// Chunks of values (io::readData and the blosc and zlib framing, checked; the topology's small
// chunks also decoded, the leaf buffers' never)

/// Decodes a chunk's `n` compressed bytes (the cursor at their start) into `expected` bytes, as
/// OpenVDB will: a chunk that does not decode to exactly that is damage. Only for the topology's
/// chunks (an internal node's values, at most 32³ values): OpenVDB's readTopology throws on such
/// a chunk after allocating the node it reads, which it then leaks (found by fuzz_vdb, issue 18).
void decodeChunk(Cursor& c, std::uint64_t n, std::uint64_t expected, bool blosc, std::string_view owner,
                 std::uint64_t at) {
  std::vector<char> in(n), out(std::max<std::uint64_t>(expected, 1));
  for (std::uint64_t done = 0; done < n;) {  // a read is at most one window
    const std::size_t piece = std::size_t(std::min<std::uint64_t>(n - done, kWindow));
    c.read(in.data() + done, piece, "a compressed chunk");
    done += piece;
  }
  bool ok = false;
  if (blosc) {
    const int got = blosc_decompress_ctx(in.data(), out.data(), out.size(), 1);
    ok = got >= 0 && std::uint64_t(got) == expected;
  } else {
    uLongf size = uLongf(out.size());
    ok = uncompress(reinterpret_cast<Bytef*>(out.data()), &size, reinterpret_cast<const Bytef*>(in.data()),
                    uLong(in.size())) == Z_OK &&
         std::uint64_t(size) == expected;
  }
  if (!ok)
    throw Damage{fmt::format("{}'s {} chunk does not decode to its {} bytes of values", owner, blosc ? "blosc" : "zlib",
                             expected),
                 at};
}

/// Throws unless a chunk of n compressed bytes (its size read at byte `at`) fits before the limit.
void compressedFits(const Cursor& c, std::uint64_t n, std::string_view owner, std::uint64_t at) {
  if (n > c.left())
    throw Damage{fmt::format("{}'s chunk claims {} compressed bytes, but only {} are left before {}", owner, n,
                             c.left(), c.limitName()),
                 at};
}

/// A blosc chunk of n bytes (n read at byte `at`) that must hold `expected` bytes: its 16-byte
/// header gives the uncompressed size (uint32 at byte 4) and the chunk's own size (at byte 12).
void bloscChunk(Cursor& c, std::uint64_t n, std::uint64_t expected, std::string_view owner, std::uint64_t at,
                bool decode = false) {
  compressedFits(c, n, owner, at);
  if (n < kBloscHeader || n > expected + kBloscOverhead)
    throw Damage{fmt::format("{}'s chunk claims {} compressed bytes for {} bytes of values", owner, n, expected), at};
  std::array<std::uint32_t, 4> header{};
  c.read(header.data(), kBloscHeader, "a blosc header");
  if (header[1] != expected || header[3] != n)
    throw Damage{fmt::format("{}'s blosc chunk says it holds {} bytes in {}, where {} in {} are expected", owner,
                             header[1], header[3], expected, n),
                 at};
  if (decode) {
    c.seek(c.pos() - kBloscHeader);
    return decodeChunk(c, n, expected, true, owner, at);
  }
  c.skip(n - kBloscHeader, "a blosc chunk");
}

/// A zlib stream of n bytes for `expected` bytes: within zlib's compressBound, and starting
/// with a zlib header (deflate method, header check bits).
void zipChunk(Cursor& c, std::uint64_t n, std::uint64_t expected, std::string_view owner, std::uint64_t at,
              bool decode) {
  compressedFits(c, n, owner, at);
  const std::uint64_t bound = expected + (expected >> 12) + (expected >> 14) + (expected >> 25) + 13;
  if (n < 2 || n > bound)
    throw Damage{fmt::format("{}'s chunk claims {} compressed bytes for {} bytes of values", owner, n, expected), at};
  std::array<std::uint8_t, 2> header{};
  c.read(header.data(), header.size(), "a zlib header");
  if ((header[0] & 0x0f) != 8 || ((header[0] << 8) | header[1]) % 31 != 0)
    throw Damage{fmt::format("{}'s chunk does not start with a zlib header", owner), at + 8};
  if (decode) {
    c.seek(c.pos() - header.size());
    return decodeChunk(c, n, expected, false, owner, at);
  }
  c.skip(n - header.size(), "a zlib chunk");
}

/// io::readData's framing of `expected` bytes of values. Without ZIP or BLOSC: the raw bytes.
/// With either: int64 n, then n compressed bytes (n > 0), or −n raw bytes (n ≤ 0), which
/// OpenVDB reads into a buffer of `expected` bytes, so −n must be exactly that. With `decode`,
/// a compressed chunk is also decoded (decodeChunk).
void valueChunk(Cursor& c, std::uint32_t compression, std::uint64_t expected, std::string_view owner,
                bool decode = false) {
  if (!(compression & (kBlosc | kZip))) return c.skip(expected, "uncompressed values");
  const std::uint64_t at = c.pos();
  const std::int64_t n = c.num<std::int64_t>("a chunk size");
  if (n <= 0) {
    const std::uint64_t raw = 0 - std::uint64_t(n);
    if (raw != expected)
      throw Damage{fmt::format("{}'s chunk claims {} bytes where {} are expected", owner, raw, expected), at};
    return c.skip(raw, "an uncompressed chunk");
  }
  if (compression & kBlosc) return bloscChunk(c, std::uint64_t(n), expected, owner, at, decode);
  zipChunk(c, std::uint64_t(n), expected, owner, at, decode);
}

// ---------------------------------------------------------------------------------------------
// Metadata

/// What the later steps need from a MetaMap.
struct MetaSummary {
  std::optional<bool> savedAsHalf;                 // "is_saved_as_half_float"
  std::optional<std::uint64_t> delayedLoadLeaves;  // "file_delayed_load": how many leaves it lists
};

/// Value sizes of the registered fixed-size metadata types. TypedMetadata<T>::readValue reads
/// sizeof(T) whatever size the file gives, so another size would throw OpenVDB off the layout.
/// (Unregistered types are read as raw bytes of the given size, as OpenVDB does.)
std::optional<std::uint32_t> fixedMetaSize(std::string_view type) {
  static constexpr std::pair<std::string_view, std::uint32_t> kSizes[] = {
      {"bool", 1},   {"int32", 4},  {"int64", 8},  {"float", 4},   {"double", 8},  {"vec2i", 8},
      {"vec2s", 8},  {"vec2d", 16}, {"vec3i", 12}, {"vec3s", 12},  {"vec3d", 24},  {"vec4i", 16},
      {"vec4s", 16}, {"vec4d", 32}, {"mat4s", 64}, {"mat4d", 128}, {"ptidx32", 4}, {"ptdataidx32", 4}};
  for (const auto& [name, size] : kSizes)
    if (name == type) return size;
  return std::nullopt;
}

/// One array of a DelayedLoadMetadata: uint32 n, then a blosc chunk of n bytes (n > 0), the raw
/// `count` elements (n = 0) or, where `optional`, nothing (n = 0xffffffff).
void delayedLoadArray(Cursor& c, std::uint64_t count, std::uint32_t elementSize, bool optional, std::string_view what) {
  const std::uint64_t at = c.pos();
  const std::uint32_t n = c.num<std::uint32_t>(what);
  if (optional && n == 0xffffffffu) return;
  if (n == 0) return c.skip(count * elementSize, what);
  // compression::bloscCompress pads arrays of under kBloscPadBytes with zeros to that size.
  bloscChunk(c, n, std::max(count * elementSize, kBloscPadBytes), what, at);
}

/// io::DelayedLoadMetadata ("__delayedload", `size` bytes; empty when 0): uint32 leaf count,
/// the leaves' one-byte masks, their int64 compressed sizes (or none), then padding. OpenVDB
/// sizes both arrays by the count before reading them, so the count is bounded here by the
/// leaves the file could hold (each takes a 64-byte mask in the topology); the grid's tree
/// must then have exactly that many.
std::optional<std::uint64_t> delayedLoad(Cursor& c, std::uint32_t size) {
  if (size == 0) return std::nullopt;
  const std::uint64_t end = c.pos() + size, outerLimit = c.limit();
  const std::string_view outerName = c.limitName();
  c.setLimit(end, "the end of the delayed-load metadata");
  const std::uint64_t at = c.pos();
  const std::uint32_t count = c.num<std::uint32_t>("the delayed-load leaf count");
  if (count > c.fileSize() / 64)
    throw Damage{fmt::format("the delayed-load metadata lists {} leaves, more than a {}-byte file can hold", count,
                             c.fileSize()),
                 at};
  delayedLoadArray(c, count, 1, false, "the delayed-load mask array");
  delayedLoadArray(c, count, 8, true, "the delayed-load size array");
  c.setLimit(outerLimit, outerName);
  c.skip(end - c.pos(), "the delayed-load padding");
  return count;
}

/// One MetaMap entry: string name, string type name, uint32 value size, then the value.
void metaEntry(Cursor& c, std::string_view owner, std::uint32_t index, MetaSummary& out) {
  const std::string name = c.text(fmt::format("the name of entry {} of {}", index, owner), 64);
  const std::string shown = tidyMessage(name, 60);
  const std::string type = c.text(fmt::format("the type name of metadata '{}'", shown), 64);
  const std::uint64_t at = c.pos();
  const std::uint32_t size = c.num<std::uint32_t>("a metadata value size");
  if (size > c.left())
    throw Damage{fmt::format("metadata '{}' claims a {}-byte value, but only {} bytes are left before {}", shown, size,
                             c.left(), c.limitName()),
                 at};
  if (const auto fixed = fixedMetaSize(type); fixed && *fixed != size)
    throw Damage{fmt::format("metadata '{}' has a {}-byte value where type {} takes {}", shown, size, type, *fixed),
                 at};
  if (type == "__delayedload") {
    out.delayedLoadLeaves = delayedLoad(c, size);
  } else if (name == "is_saved_as_half_float") {
    if (type != "bool")
      throw Damage{fmt::format("metadata 'is_saved_as_half_float' has type '{}', not bool", tidyMessage(type, 60)), at};
    out.savedAsHalf = c.num<std::uint8_t>("the half-float flag") != 0;
  } else {
    c.skip(size, "a metadata value");
  }
}

/// MetaMap::readMeta: uint32 entry count, then the entries (metaEntry).
MetaSummary metadata(Cursor& c, std::string_view owner) {
  constexpr std::uint64_t kMinEntry = 12;  // two string lengths and a value size
  const std::uint64_t at = c.pos();
  const std::uint32_t count = c.num<std::uint32_t>(fmt::format("the entry count of {}", owner));
  if (count > c.left() / kMinEntry)
    throw Damage{fmt::format("{} claims {} entries; the {} bytes left before {} hold at most {}", owner, count,
                             c.left(), c.limitName(), c.left() / kMinEntry),
                 at};
  MetaSummary out;
  for (std::uint32_t i = 0; i < count; ++i) metaEntry(c, owner, i, out);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Transform

/// Bytes each registered linear map's read() takes (math/Maps.h; a Mat4d is 128 bytes, a Vec3d
/// 24): the affine and unitary maps a matrix; the scale maps their scale, voxel size, inverse
/// scale, inverse squared scale and inverse twice scale; the scale-translate maps a translation
/// and those five.
std::optional<std::uint64_t> linearMapSize(std::string_view type) {
  static constexpr std::pair<std::string_view, std::uint64_t> kSizes[] = {{"AffineMap", 128},
                                                                          {"UnitaryMap", 128},
                                                                          {"ScaleMap", 120},
                                                                          {"UniformScaleMap", 120},
                                                                          {"TranslationMap", 24},
                                                                          {"ScaleTranslateMap", 144},
                                                                          {"UniformScaleTranslateMap", 144}};
  for (const auto& [name, size] : kSizes)
    if (name == type) return size;
  return std::nullopt;
}

/// Transform::read: string map type, then the map. A NonlinearFrustumMap holds its bounding box
/// (two Vec3d), taper and depth (doubles), then its linear second map, type name first.
void transform(Cursor& c, bool inFrustum = false) {
  const std::uint64_t at = c.pos();
  const std::string type = c.text("the transform's map type", 64);
  if (type == "NonlinearFrustumMap") {
    if (inFrustum) throw Damage{"a frustum map's second map is a frustum map too", at};
    c.skip(48 + 8 + 8, "a frustum map");
    return transform(c, true);
  }
  const auto size = linearMapSize(type);
  if (!size) throw Damage{fmt::format("unknown transform map type '{}'", tidyMessage(type, 60)), at};
  c.skip(*size, "the transform's map");
}

// ---------------------------------------------------------------------------------------------
// Tree topology and leaf buffers

/// What a leaf's buffer holds after its value mask.
enum class LeafKind {
  Values,  // LeafNode<T>: the 512 values (nodeValues)
  Bool,    // LeafNode<bool>: its origin (three int32), then the values as a 512-bit mask
  Mask,    // LeafNode<ValueMask>: its origin (the value mask is its values)
};

/// How a tree stores its values.
struct ValueFormat {
  std::uint32_t size = 0;      // one value at full precision: background, tiles, inactive values
  std::uint32_t halfSize = 0;  // one value saved as half; 0 for types never halved
  LeafKind leaves = LeafKind::Values;
};

/// The registered grid types "Tree_<value>_5_4_3". The trees of point grids are not walked (only
/// their metadata and transform; Plume loads no point grid): point data grids hold attribute
/// streams read in several passes, and OpenVDB 10 cannot read the point index grids it writes
/// (PointIndexLeafNode::readBuffers misses the 8 bytes its writeBuffers adds to each leaf).
struct GridType {
  std::string_view value;
  bool walked;
  ValueFormat format;
};
constexpr GridType kGridTypes[] = {
    {"float", true, {4, 2}},
    {"double", true, {8, 2}},
    {"vec3s", true, {12, 6}},
    {"vec3d", true, {24, 6}},
    {"int32", true, {4, 0}},
    {"int64", true, {8, 0}},
    {"vec3i", true, {12, 0}},
    {"bool", true, {1, 0, LeafKind::Bool}},
    {"mask", true, {1, 0, LeafKind::Mask}},  // its internal nodes and root hold bools
    {"ptidx32", false, {}},
    {"ptdataidx32", false, {}},
};

const GridType* gridType(std::string_view type) {
  constexpr std::string_view kPrefix = "Tree_", kSuffix = "_5_4_3";
  if (type.size() <= kPrefix.size() + kSuffix.size() || !type.starts_with(kPrefix) || !type.ends_with(kSuffix))
    return nullptr;
  const std::string_view value = type.substr(kPrefix.size(), type.size() - kPrefix.size() - kSuffix.size());
  for (const GridType& t : kGridTypes)
    if (t.value == value) return &t;
  return nullptr;
}

/// What the topology and buffer walks need to know of one grid.
struct TreeFormat {
  ValueFormat value;
  bool half = false;  // saved as half: the value arrays of real types hold halves
  std::uint32_t compression = 0;
  bool halved() const { return half && value.halfSize != 0; }
  std::uint32_t storedSize() const { return halved() ? value.halfSize : value.size; }
};

/// io::readCompressedValues' per-node metadata byte: how the inactive values are stored.
enum NodeMeta : std::uint8_t {
  kNoMaskOrInactiveVals = 0,  // all the background
  kNoMaskAndMinusBg,          // all minus the background
  kNoMaskAndOneInactiveVal,   // all one stored value
  kMaskAndNoInactiveVals,     // background or minus background, by a selection mask
  kMaskAndOneInactiveVal,     // background or one stored value, by a selection mask
  kMaskAndTwoInactiveVals,    // one of two stored values, by a selection mask
  kNoMaskAndAllVals,          // not mask-compressed: every value is in the chunk
};

/// io::readCompressedValues for a node of `count` values, `active` of them active: uint8 node
/// metadata (0 to 6), the inactive values it names (at full precision), the selection mask
/// (count bits) when it names one, then one chunk of values: the active ones when the grid
/// masks inactive values (COMPRESS_ACTIVE_MASK) and the metadata is not 6, else all of them.
void nodeValues(Cursor& c, const TreeFormat& f, std::uint32_t count, std::uint32_t active, std::string_view owner,
                bool decode = false) {
  const std::uint64_t at = c.pos();
  const std::uint8_t meta = c.num<std::uint8_t>("a node's value metadata");
  if (meta > kNoMaskAndAllVals)
    throw Damage{fmt::format("{}'s value metadata is {} (0 to 6 are defined)", owner, meta), at};
  const int inactive = meta == kNoMaskAndOneInactiveVal || meta == kMaskAndOneInactiveVal ? 1
                       : meta == kMaskAndTwoInactiveVals                                  ? 2
                                                                                          : 0;
  c.skip(std::uint64_t(inactive) * f.value.size, "inactive values");
  if (meta >= kMaskAndNoInactiveVals && meta <= kMaskAndTwoInactiveVals) c.skip(count / 8, "a selection mask");
  const std::uint32_t stored = (f.compression & kActiveMask) && meta != kNoMaskAndAllVals ? active : count;
  if (f.halved() && stored == 0) return;  // io::HalfReader reads nothing at all for no values
  valueChunk(c, f.compression, std::uint64_t(stored) * f.storedSize(), owner, decode);
}

constexpr std::uint32_t nodeSlots(int level) {
  return 1u << (3 * kLog2Dim[level]);
}
constexpr std::size_t maskWords(int level) {
  return nodeSlots(level) / 64;
}

using LeafMask = std::array<std::uint64_t, maskWords(kLeafLevel)>;  // a leaf's 512-bit value mask

std::uint32_t countOn(const std::uint64_t* words, std::size_t n) {
  std::uint32_t on = 0;
  for (std::size_t i = 0; i < n; ++i) on += std::uint32_t(std::popcount(words[i]));
  return on;
}

/// Tree::readTopology, calling onLeaf(value mask) for each leaf in file order, which is the
/// order of the leaf buffers: int32 buffer count (1), then the root (root()).
template <typename OnLeaf>
class TopologyWalk {
 public:
  TopologyWalk(Cursor& c, const TreeFormat& f, OnLeaf onLeaf) : c_(c), f_(f), onLeaf_(std::move(onLeaf)) {}

  void run() {
    const std::uint64_t at = c_.pos();
    if (c_.num<std::int32_t>("the tree's buffer count") != 1) throw Damage{"the tree's buffer count is not 1", at};
    root();
  }

 private:
  using Origin = std::array<std::int32_t, 3>;

  /// RootNode::readTopology: background value, uint32 tile count, uint32 child count, the tiles
  /// (origin, value, uint8 active), then the children (origin, then the child's topology).
  void root() {
    c_.skip(f_.value.size, "the background value");
    const std::uint64_t at = c_.pos();
    const std::uint32_t tiles = c_.num<std::uint32_t>("the root's tile count");
    const std::uint32_t children = c_.num<std::uint32_t>("the root's child count");
    const std::uint64_t tileBytes = 12 + f_.value.size + 1, minChildBytes = 12 + 2 * maskWords(0) * 8 + 1;
    if (tiles * tileBytes + children * minChildBytes > c_.left())
      throw Damage{fmt::format("the root claims {} tiles and {} children, more than the {} bytes left before {} "
                               "can hold",
                               tiles, children, c_.left(), c_.limitName()),
                   at};
    std::optional<Origin> previous;
    for (std::uint32_t i = 0; i < tiles; ++i) {
      origin(previous, "tile");
      c_.skip(f_.value.size, "a root tile's value");
      const std::uint64_t activeAt = c_.pos();
      if (c_.num<std::uint8_t>("a root tile's active flag") > 1)
        throw Damage{"a root tile's active flag is neither 0 nor 1", activeAt};
    }
    previous.reset();
    for (std::uint32_t i = 0; i < children; ++i) {
      origin(previous, "child");
      internal(0);
    }
  }

  /// An int32 x, y, z origin of a root tile or child: on the grid of the root's children, and
  /// after the previous one of its kind (x, then y, then z: the order of the root's table, in
  /// which OpenVDB reads the children's buffers).
  void origin(std::optional<Origin>& previous, std::string_view kind) {
    const std::uint64_t at = c_.pos();
    Origin o{};
    c_.read(o.data(), sizeof o, "a root tile or child origin");
    for (const std::int32_t v : o)
      if (v % kRootChildSide != 0)
        throw Damage{fmt::format("a root {} lies at ({}, {}, {}), off the {}-voxel grid of the root's children", kind,
                                 o[0], o[1], o[2], kRootChildSide),
                     at};
    if (previous && !(*previous < o))
      throw Damage{fmt::format("a root {} at ({}, {}, {}) comes after one at ({}, {}, {})", kind, o[0], o[1], o[2],
                               (*previous)[0], (*previous)[1], (*previous)[2]),
                   at};
    previous = o;
  }

  /// InternalNode::readTopology: child mask and value mask (one bit per slot; a slot holds a
  /// child or a tile, never both), the node's tile values (nodeValues), then the children in
  /// child mask order.
  void internal(int level) {
    std::array<std::uint64_t, maskWords(0)> childMask{}, valueMask{};
    const std::size_t words = maskWords(level);
    const std::uint64_t at = c_.pos();
    c_.read(childMask.data(), words * 8, "an internal node's child mask");
    c_.read(valueMask.data(), words * 8, "an internal node's value mask");
    for (std::size_t i = 0; i < words; ++i)
      if (childMask[i] & valueMask[i]) throw Damage{"an internal node's slot is both a child and an active tile", at};
    nodeValues(c_, f_, nodeSlots(level), countOn(valueMask.data(), words), "an internal node", true);
    const std::uint32_t children = countOn(childMask.data(), words);
    for (std::uint32_t i = 0; i < children; ++i) level + 1 == kLeafLevel ? leaf() : internal(level + 1);
  }

  /// LeafNode::readTopology: the value mask.
  void leaf() {
    LeafMask mask{};
    c_.read(mask.data(), sizeof mask, "a leaf's value mask");
    onLeaf_(mask);
  }

  Cursor& c_;
  const TreeFormat& f_;
  OnLeaf onLeaf_;
};

/// LeafNode::readBuffers: the value mask again (equal to the topology's, by which OpenVDB counts
/// the active values), then what the leaf kind holds (LeafKind).
void leafBuffer(Cursor& c, const TreeFormat& f, const LeafMask& topologyMask) {
  const std::uint64_t at = c.pos();
  LeafMask mask{};
  c.read(mask.data(), sizeof mask, "a leaf buffer's value mask");
  if (mask != topologyMask) throw Damage{"a leaf buffer's value mask differs from the leaf's mask in the topology", at};
  switch (f.value.leaves) {
    case LeafKind::Bool: return c.skip(12 + sizeof mask, "a bool leaf's origin and values");
    case LeafKind::Mask: return c.skip(12, "a mask leaf's origin");
    case LeafKind::Values:
      return nodeValues(c, f, nodeSlots(kLeafLevel), countOn(mask.data(), mask.size()), "a leaf buffer");
  }
}

// ---------------------------------------------------------------------------------------------
// The file

/// One grid's descriptor (io::GridDescriptor).
struct Descriptor {
  std::string name;  // for messages: the unique name up to the "\x1e" of a repeated name's suffix
  std::string type;  // the grid type without "_HalfFloat"
  bool halfSuffix = false;
  bool instance = false;
  std::uint64_t gridPos = 0, blockPos = 0, endPos = 0;  // absolute; placeholders in a streamed file
};

bool isUuid(const std::array<char, 36>& s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const bool hyphen = i == 8 || i == 13 || i == 18 || i == 23;
    if (hyphen ? s[i] != '-' : !std::isxdigit(static_cast<unsigned char>(s[i]))) return false;
  }
  return true;
}

/// Walks a VDB file in named steps: header, file metadata, grid count, then per grid its
/// descriptor and body (compression flags, metadata, transform, tree: topology, leaf buffers).
class StructureReader {
 public:
  explicit StructureReader(VdbFile& file)
      : file_(file), c_(file, Slot::Descriptors, 0, file.size, "the end of the file") {}

  void run() {
    header();
    metadata(c_, "the file metadata");
    const std::int32_t grids = gridCount();
    std::uint64_t next = c_.pos();
    for (std::int32_t i = 0; i < grids; ++i) next = grid(next, i);
    if (next != file_.size) throw Damage{fmt::format("{} bytes follow the last grid", file_.size - next), next};
  }

 private:
  /// Archive::readHeader: int64 magic, uint32 file version, uint32 library major and minor
  /// version, uint8 has-grid-offsets, then the UUID as 36 characters: hex digits, with hyphens
  /// at 8, 13, 18 and 23.
  void header() {
    if (file_.size < sizeof kMagic)
      throw Damage{
          file_.size == 0 ? "not a VDB file (the file is empty)" : "not a VDB file (it is too short)", 0, {}, true};
    if (c_.num<std::int64_t>("the magic number") != kMagic)
      throw Damage{"not a VDB file (it does not start with the OpenVDB magic number)", 0, {}, true};
    const std::uint32_t version = c_.num<std::uint32_t>("the file format version");
    if (version < kFirstVersion || version > kLastVersion)
      throw Damage{fmt::format("file format version {} is not one this reader handles ({} to {})", version,
                               kFirstVersion, kLastVersion),
                   8};
    c_.skip(8, "the library version");
    const std::uint64_t flagAt = c_.pos();
    const std::uint8_t hasOffsets = c_.num<std::uint8_t>("the grid offsets flag");
    if (hasOffsets > 1) throw Damage{fmt::format("the grid offsets flag is {}, not 0 or 1", hasOffsets), flagAt};
    offsets_ = hasOffsets == 1;
    std::array<char, 36> uuid{};
    c_.read(uuid.data(), uuid.size(), "the UUID");
    if (!isUuid(uuid)) throw Damage{"the UUID is not 36 characters of hex digits and hyphens", flagAt + 1};
  }

  /// int32 grid count; each grid takes at least a descriptor's three string lengths and offsets.
  std::int32_t gridCount() {
    constexpr std::uint64_t kMinDescriptor = 3 * 4 + 3 * 8;
    const std::uint64_t at = c_.pos();
    const std::int32_t n = c_.num<std::int32_t>("the grid count");
    if (n < 0 || std::uint64_t(n) > c_.left() / kMinDescriptor)
      throw Damage{fmt::format("the file claims {} grids; the {} bytes left hold at most {}", n, c_.left(),
                               c_.left() / kMinDescriptor),
                   at};
    return n;
  }

  /// Grid `index`, its descriptor at byte `at`; returns where the next descriptor starts.
  std::uint64_t grid(std::uint64_t at, std::int32_t index) {
    c_.seek(at);
    const Descriptor d = descriptor(index);
    try {
      return body(d);
    } catch (Damage& e) {
      e.grid = d.name;
      throw;
    }
  }

  /// GridDescriptor::read: string unique name, string grid type, string instance parent, int64
  /// grid, block and end offsets (checkOffsets).
  Descriptor descriptor(std::int32_t index) {
    Descriptor d;
    const std::string unique = c_.text(fmt::format("the name of grid {}", index));
    d.name = tidyMessage(std::string_view(unique).substr(0, unique.find('\x1e')), 80);
    try {
      const std::uint64_t typeAt = c_.pos();
      const std::string type = c_.text("the grid type", 64);
      d.halfSuffix = type.ends_with(kHalfSuffix);
      d.type = d.halfSuffix ? type.substr(0, type.size() - kHalfSuffix.size()) : type;
      if (!gridType(d.type)) throw Damage{fmt::format("unknown grid type '{}'", tidyMessage(type, 60)), typeAt};
      d.instance = !c_.text("the instance parent's name", 1).empty();
      checkOffsets(d);
    } catch (Damage& e) {
      e.grid = d.name;
      throw;
    }
    return d;
  }

  /// The grid offsets: in a file with offsets the grid starts right after its descriptor, and its
  /// block and end offsets follow in order within the file (an instance's block offset is unset).
  void checkOffsets(Descriptor& d) {
    const std::uint64_t at = c_.pos();
    const std::int64_t grid = c_.num<std::int64_t>("the grid offset");
    const std::int64_t block = c_.num<std::int64_t>("the block offset");
    const std::int64_t end = c_.num<std::int64_t>("the end offset");
    d.gridPos = c_.pos();
    if (!offsets_) return;
    if (std::uint64_t(grid) != d.gridPos)
      throw Damage{fmt::format("the descriptor puts the grid at byte {}, but it follows the descriptor at byte {}",
                               grid, d.gridPos),
                   at};
    if (d.instance ? end < grid : (block < grid || end < block))
      throw Damage{fmt::format("the grid's offsets are out of order (grid {}, block {}, end {})", grid, block, end),
                   at};
    if (std::uint64_t(end) > file_.size)
      throw Damage{fmt::format("the grid ends at byte {}, past the end of the {}-byte file", end, file_.size), at + 16};
    d.blockPos = std::uint64_t(block);
    d.endPos = std::uint64_t(end);
  }

  /// The grid at its grid offset: uint32 compression flags, metadata, transform, then (unless an
  /// instance, which shares its parent's tree) the tree. Returns where the grid ends.
  std::uint64_t body(const Descriptor& d) {
    const std::uint64_t limit = !offsets_ ? file_.size : d.instance ? d.endPos : d.blockPos;
    Cursor c(file_, Slot::Grid, d.gridPos, limit,
             !offsets_    ? "the end of the file"
             : d.instance ? "the grid's end offset"
                          : "the grid's block offset");
    const std::uint64_t at = c.pos();
    const std::uint32_t compression = c.num<std::uint32_t>("the grid's compression flags");
    if (compression & ~(kZip | kActiveMask | kBlosc))
      throw Damage{fmt::format("the grid's compression flags {:#x} include unknown ones", compression), at};
    const MetaSummary meta = metadata(c, "the grid metadata");
    transform(c);
    if (d.instance) return endOfInstance(d, c.pos());
    const GridType& type = *gridType(d.type);
    if (!type.walked) {
      if (offsets_) return d.endPos;
      throw Damage{fmt::format("a {} grid in a streamed file, whose end only its tree would tell", type.value), at};
    }
    const bool half = savedAsHalf(d, meta, at);
    return tree(d, c.pos(), TreeFormat{type.format, half, compression}, meta);
  }

  /// Whether the real values of the tree are saved as half: OpenVDB goes by the grid metadata
  /// "is_saved_as_half_float" (absent: no); in any file it wrote the "_HalfFloat" type suffix
  /// says the same, so a difference means that one of them is damaged.
  static bool savedAsHalf(const Descriptor& d, const MetaSummary& meta, std::uint64_t at) {
    const bool half = meta.savedAsHalf.value_or(false);
    if (half == d.halfSuffix) return half;
    const std::string says = meta.savedAsHalf ? fmt::format("says {} floats", half ? "half" : "full")
                                              : std::string("has no 'is_saved_as_half_float'");
    throw Damage{fmt::format("the grid type says {} floats but its metadata {}", d.halfSuffix ? "half" : "full", says),
                 at};
  }

  /// An instance grid ends with its transform.
  std::uint64_t endOfInstance(const Descriptor& d, std::uint64_t pos) const {
    if (offsets_ && pos != d.endPos)
      throw Damage{fmt::format("the instance grid ends at byte {}, not at its end offset {}", pos, d.endPos), pos};
    return pos;
  }

  /// The tree, its topology walked twice: alone first (topologyPass), so that damage in it is
  /// reported as such; then again beside the leaf buffers (bufferPass).
  std::uint64_t tree(const Descriptor& d, std::uint64_t topologyAt, const TreeFormat& f, const MetaSummary& meta) {
    const std::uint64_t blockPos = topologyPass(d, topologyAt, f, meta);
    return bufferPass(d, topologyAt, blockPos, f);
  }

  /// Walks the topology and counts its leaves; it must end at the block offset and have as many
  /// leaves as the delayed-load metadata lists. Returns where it ends.
  std::uint64_t topologyPass(const Descriptor& d, std::uint64_t topologyAt, const TreeFormat& f,
                             const MetaSummary& meta) {
    Cursor topology(file_, Slot::Topology, topologyAt, offsets_ ? d.blockPos : file_.size,
                    offsets_ ? "the grid's block offset" : "the end of the file");
    std::uint64_t leaves = 0;
    TopologyWalk(topology, f, [&](const LeafMask&) { ++leaves; }).run();
    if (offsets_ && topology.pos() != d.blockPos)
      throw Damage{fmt::format("the topology ends at byte {}, not at the block offset {}", topology.pos(), d.blockPos),
                   topology.pos()};
    if (meta.delayedLoadLeaves && *meta.delayedLoadLeaves != leaves)
      throw Damage{fmt::format("the delayed-load metadata lists {} leaves where the topology has {}",
                               *meta.delayedLoadLeaves, leaves),
                   d.gridPos};
    return topology.pos();
  }

  /// Walks the topology again, each leaf's buffer checked against it (leafBuffer); the buffers
  /// must end at the end offset (in a streamed file, where they end is where the grid ends).
  std::uint64_t bufferPass(const Descriptor& d, std::uint64_t topologyAt, std::uint64_t blockPos, const TreeFormat& f) {
    Cursor topology(file_, Slot::Topology, topologyAt, blockPos, "the grid's block offset");
    Cursor buffers(file_, Slot::Buffers, blockPos, offsets_ ? d.endPos : file_.size,
                   offsets_ ? "the grid's end offset" : "the end of the file");
    TopologyWalk(topology, f, [&](const LeafMask& mask) { leafBuffer(buffers, f, mask); }).run();
    if (offsets_ && buffers.pos() != d.endPos)
      throw Damage{fmt::format("the leaf buffers end at byte {}, not at the end offset {}", buffers.pos(), d.endPos),
                   buffers.pos()};
    return buffers.pos();
  }

  VdbFile& file_;
  Cursor c_;  // the header, the file metadata and the descriptors
  bool offsets_ = true;
};

}  // namespace

void checkVdbStructure(const std::filesystem::path& path, const ErrorContext& where) {
  ErrorContext ctx = where;
  if (ctx.file.empty()) ctx.file = path.string();
  VdbFile file;
  file.in.rdbuf()->pubsetbuf(nullptr, 0);
  file.in.open(path, std::ios::binary);
  std::error_code ec;
  file.size = std::filesystem::file_size(path, ec);
  if (!file.in || ec) throw InputError("cannot open the VDB file for reading", ctx);
  try {
    StructureReader(file).run();
  } catch (const Damage& d) {
    if (!d.grid.empty()) ctx.grid = d.grid;
    throw InputError(
        d.notVdb ? d.what : fmt::format("the VDB file is truncated or corrupt: {} (at byte {})", d.what, d.at), ctx);
  }
}

}  // namespace plume::scene
