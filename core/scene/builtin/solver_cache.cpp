#include "scene/builtin/solver_cache.h"

#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "util/error.h"
#include "util/fs.h"
#include "util/hash.h"

namespace plume::scene::builtin {
namespace {

constexpr char kMagic[8] = {'P', 'L', 'U', 'M', 'E', 'S', 'I', 'M'};

class Writer {
 public:
  template <typename T>
  void put(const T& value) {
    putBytes(&value, sizeof(T));
  }
  void putBytes(const void* data, std::size_t size) {
    if (size == 0) return;
    const std::size_t at = bytes.size();
    bytes.resize(at + size);
    std::memcpy(bytes.data() + at, data, size);
  }
  std::vector<char> bytes;
};

class Reader {
 public:
  Reader(const std::vector<char>& bytes, std::size_t end, const std::filesystem::path& path)
      : bytes_(bytes), end_(end), path_(path) {}
  template <typename T>
  T get() {
    T value;
    getBytes(&value, sizeof(T));
    return value;
  }
  void getBytes(void* out, std::size_t size) {
    if (size > end_ - pos_) throw InputError("smoke cache file is truncated", {.file = path_.string()});
    std::memcpy(out, bytes_.data() + pos_, size);
    pos_ += size;
  }
  std::size_t remaining() const { return end_ - pos_; }

 private:
  const std::vector<char>& bytes_;
  std::size_t end_;
  std::size_t pos_ = 0;
  const std::filesystem::path& path_;
};

void putGrid(Writer& w, const DenseGrid& g) {
  w.putBytes(g.data().data(), g.data().size() * sizeof(float));
}

}  // namespace

void writeFrameFile(const std::filesystem::path& path, const VolumeFrame& frame) {
  const DenseGrid* first =
      frame.scalars.empty() ? (frame.velocity ? &frame.velocity->x : nullptr) : &frame.scalars.begin()->second;
  if (!first) throw InternalError("smoke cache: frame without grids");
  const glm::ivec3 dims = first->dims();
  Writer w;
  w.putBytes(kMagic, sizeof(kMagic));
  w.put(kFrameFormatVersion);
  w.put(std::int32_t(frame.frame));
  for (int a = 0; a < 3; ++a) w.put(std::int32_t(dims[a]));
  const glm::dmat4& m = first->indexToWorld();
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) w.put(double(m[c][r]));
  w.put(std::uint32_t(frame.scalars.size() + (frame.velocity ? 1 : 0)));
  auto header = [&](const std::string& name, std::uint32_t components, float background) {
    w.put(std::uint32_t(name.size()));
    w.putBytes(name.data(), name.size());
    w.put(components);
    w.put(background);
  };
  for (const auto& [name, grid] : frame.scalars) {
    PLUME_CHECK(grid.dims() == dims);
    header(name, 1, grid.background());
    putGrid(w, grid);
  }
  if (frame.velocity) {
    PLUME_CHECK(frame.velocity->dims() == dims);
    header(channel::kVelocity, 3, 0.0f);
    putGrid(w, frame.velocity->x);
    putGrid(w, frame.velocity->y);
    putGrid(w, frame.velocity->z);
  }
  w.put(hashBytes(w.bytes.data(), w.bytes.size()));
  fs::writeAtomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out.write(w.bytes.data(), std::streamsize(w.bytes.size()));
    out.close();
    if (!out) throw InputError("cannot write smoke cache file", {.file = path.string()});
  });
}

std::optional<VolumeFrame> readFrameFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string file = path.string();
  if (bytes.size() < sizeof(kMagic) + sizeof(std::uint64_t) || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0)
    throw InputError("not a Plume smoke cache file", {.file = file});
  const std::size_t body = bytes.size() - sizeof(std::uint64_t);
  std::uint64_t stored;
  std::memcpy(&stored, bytes.data() + body, sizeof(stored));
  if (stored != hashBytes(bytes.data(), body))
    throw InputError("smoke cache file is corrupt (checksum mismatch)", {.file = file});
  Reader r(bytes, body, path);
  char magic[8];
  r.getBytes(magic, sizeof(magic));
  const auto version = r.get<std::uint32_t>();
  if (version != kFrameFormatVersion)
    throw InputError(fmt::format("smoke cache file has format version {}, expected {}", version, kFrameFormatVersion),
                     {.file = file});
  VolumeFrame frame;
  frame.frame = r.get<std::int32_t>();
  glm::ivec3 dims;
  for (int a = 0; a < 3; ++a) dims[a] = r.get<std::int32_t>();
  if (dims.x <= 0 || dims.y <= 0 || dims.z <= 0 || dims.x > 4096 || dims.y > 4096 || dims.z > 4096)
    throw InputError("smoke cache file has invalid dimensions", {.file = file});
  glm::dmat4 m;
  for (int c = 0; c < 4; ++c)
    for (int row = 0; row < 4; ++row) m[c][row] = r.get<double>();
  const std::size_t count = std::size_t(dims.x) * dims.y * dims.z;
  const auto channels = r.get<std::uint32_t>();
  for (std::uint32_t ch = 0; ch < channels; ++ch) {
    const auto nameLength = r.get<std::uint32_t>();
    if (nameLength > 256) throw InputError("smoke cache file has an invalid channel name", {.file = file});
    std::string name(nameLength, '\0');
    r.getBytes(name.data(), nameLength);
    const auto components = r.get<std::uint32_t>();
    const auto background = r.get<float>();
    if (components != 1 && components != 3)
      throw InputError(fmt::format("smoke cache channel '{}' has {} components", name, components), {.file = file});
    auto readGrid = [&](float bg) {
      DenseGrid g(dims, m, bg);
      if (count * sizeof(float) > r.remaining()) throw InputError("smoke cache file is truncated", {.file = file});
      r.getBytes(g.data().data(), count * sizeof(float));
      return g;
    };
    if (components == 1) {
      frame.scalars.emplace(name, readGrid(background));
    } else {
      VectorGrid v;
      v.x = readGrid(background);
      v.y = readGrid(background);
      v.z = readGrid(background);
      frame.velocity = std::move(v);
    }
  }
  if (r.remaining() != 0) throw InputError("smoke cache file has trailing bytes", {.file = file});
  return frame;
}

}  // namespace plume::scene::builtin
