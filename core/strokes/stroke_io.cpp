#include "strokes/stroke_io.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <string>

#include <fmt/format.h>

#include "util/error.h"
#include "util/fs.h"

namespace plume::strokes {

static_assert(std::endian::native == std::endian::little, "stroke files are little-endian");

namespace {

constexpr char kStateMagic[8] = {'P', 'L', 'U', 'M', 'E', 'A', 'N', 'C'};
constexpr char kStrokeMagic[8] = {'P', 'L', 'U', 'M', 'E', 'S', 'T', 'K'};
constexpr std::uint32_t kStateVersion = 1;
/// Stroke files: version 2 adds the optional corner colours (a flag byte per stroke, then 4 × RGB
/// floats for each stroke that has them); version 1 files still load.
constexpr std::uint32_t kStrokeVersion = 2;

class Writer {
 public:
  template <typename T>
  void put(const T& v) {
    raw(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void raw(const char* p, std::size_t n) {
    const std::size_t at = bytes_.size();
    bytes_.resize(at + n);
    std::memcpy(bytes_.data() + at, p, n);
  }
  void save(const std::filesystem::path& path) const {
    fs::writeAtomically(path, [&](const std::filesystem::path& tmp) {
      std::ofstream f(tmp, std::ios::binary);
      f.write(bytes_.data(), std::streamsize(bytes_.size()));
      if (!f) throw InputError("cannot write stroke file", {.file = path.string()});
    });
  }

 private:
  std::vector<char> bytes_;
};

class Reader {
 public:
  Reader(const std::filesystem::path& path, const char* magic, const char* what, std::uint32_t newest)
      : path_(path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) fail(fmt::format("cannot open {}", what));
    bytes_.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    if (bytes_.size() < 12 || std::memcmp(bytes_.data(), magic, 8) != 0) fail(fmt::format("is not a {}", what));
    pos_ = 8;
    version_ = get<std::uint32_t>();
    if (version_ < 1 || version_ > newest)
      fail(fmt::format("{} version {} is not supported (1 to {})", what, version_, newest));
  }
  std::uint32_t version() const { return version_; }
  template <typename T>
  T get() {
    if (bytes_.size() - pos_ < sizeof(T)) fail("is truncated");
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  /// Fails unless `count` items of `size` bytes remain.
  void need(std::uint64_t count, std::size_t size) {
    if (count > (bytes_.size() - pos_) / size) fail("is truncated (declares more data than it holds)");
  }
  void end() {
    if (pos_ != bytes_.size()) fail("has trailing bytes");
  }
  [[noreturn]] void fail(const std::string& what) const { throw InputError(what, {.file = path_.string()}); }

 private:
  std::filesystem::path path_;
  std::vector<char> bytes_;
  std::size_t pos_ = 0;
  std::uint32_t version_ = 0;
};

float finite(Reader& r, float v, const char* what) {
  if (!std::isfinite(v)) r.fail(fmt::format("holds a non-finite {}", what));
  return v;
}

}  // namespace

void saveStrokeState(const std::filesystem::path& path, const StrokeState& state) {
  Writer w;
  w.raw(kStateMagic, 8);
  w.put(kStateVersion);
  w.put(std::int32_t(state.frame));
  w.put(std::uint64_t(state.nextId));
  w.put(std::uint64_t(state.anchors.size()));
  for (const Anchor& a : state.anchors) {
    w.put(std::uint64_t(a.id));
    w.put(std::int32_t(a.bornFrame));
    w.put(a.position.x);
    w.put(a.position.y);
    for (float r : a.random) w.put(r);
  }
  w.save(path);
}

StrokeState loadStrokeState(const std::filesystem::path& path) {
  Reader r(path, kStateMagic, "stroke anchor state file", kStateVersion);
  StrokeState s;
  s.frame = r.get<std::int32_t>();
  s.nextId = r.get<std::uint64_t>();
  const auto n = r.get<std::uint64_t>();
  r.need(n, 44);
  s.anchors.resize(n);
  for (Anchor& a : s.anchors) {
    a.id = r.get<std::uint64_t>();
    a.bornFrame = r.get<std::int32_t>();
    a.position.x = finite(r, r.get<float>(), "anchor position");
    a.position.y = finite(r, r.get<float>(), "anchor position");
    for (float& v : a.random) {
      v = r.get<float>();
      if (!(v >= 0.0f && v < 1.0f)) r.fail("holds an anchor random value outside [0, 1)");
    }
    if (a.id >= s.nextId) r.fail(fmt::format("holds anchor id {} ≥ its next id {}", a.id, s.nextId));
  }
  r.end();
  return s;
}

void saveFrameStrokes(const std::filesystem::path& path, const FrameStrokes& fs) {
  Writer w;
  w.raw(kStrokeMagic, 8);
  w.put(kStrokeVersion);
  w.put(std::int32_t(fs.frame));
  w.put(std::int32_t(fs.canvas.width));
  w.put(std::int32_t(fs.canvas.height));
  std::uint64_t points = 0;
  for (const Stroke& s : fs.strokes) points += s.points.size();
  w.put(std::uint64_t(fs.strokes.size()));
  w.put(points);
  for (const Stroke& s : fs.strokes) w.put(std::uint64_t(s.anchorId));
  std::uint64_t offset = 0;
  w.put(offset);
  for (const Stroke& s : fs.strokes) w.put(offset += s.points.size());
  for (const Stroke& s : fs.strokes) w.put(s.width);
  for (const Stroke& s : fs.strokes) w.put(s.length);
  for (const Stroke& s : fs.strokes)
    for (int c = 0; c < 4; ++c) w.put(s.color[c]);
  for (const Stroke& s : fs.strokes) w.put(std::uint8_t(s.corners.has_value()));
  for (const Stroke& s : fs.strokes)
    if (s.corners)
      for (const glm::vec3& c : *s.corners)
        for (int i = 0; i < 3; ++i) w.put(c[i]);
  for (const Stroke& s : fs.strokes) w.put(std::int32_t(s.texId));
  for (const Stroke& s : fs.strokes) w.put(std::int32_t(s.mipLevel));
  for (const Stroke& s : fs.strokes) w.put(s.texStart);
  for (const Stroke& s : fs.strokes) w.put(s.texEnd);
  for (const Stroke& s : fs.strokes)
    for (const glm::vec2& p : s.points) {
      w.put(p.x);
      w.put(p.y);
    }
  w.save(path);
}

FrameStrokes loadFrameStrokes(const std::filesystem::path& path) {
  Reader r(path, kStrokeMagic, "stroke data file", kStrokeVersion);
  FrameStrokes fs;
  fs.frame = r.get<std::int32_t>();
  fs.canvas.width = r.get<std::int32_t>();
  fs.canvas.height = r.get<std::int32_t>();
  if (fs.canvas.width < 1 || fs.canvas.height < 1) r.fail("has an empty canvas");
  const auto n = r.get<std::uint64_t>();
  const auto points = r.get<std::uint64_t>();
  r.need(n, 8 + 8 + 4 * 10);
  r.need(points, 0 + 8);
  fs.strokes.resize(n);
  for (Stroke& s : fs.strokes) s.anchorId = r.get<std::uint64_t>();
  std::vector<std::uint64_t> offsets(n + 1);
  for (auto& o : offsets) o = r.get<std::uint64_t>();
  if (offsets[0] != 0 || offsets[n] != points) r.fail("has point offsets that do not span its points");
  for (std::size_t i = 0; i < n; ++i)
    if (offsets[i + 1] < offsets[i] + 2) r.fail(fmt::format("has stroke {} with fewer than two points", i));
  for (Stroke& s : fs.strokes) s.width = finite(r, r.get<float>(), "width");
  for (Stroke& s : fs.strokes) s.length = finite(r, r.get<float>(), "length");
  for (Stroke& s : fs.strokes)
    for (int c = 0; c < 4; ++c) s.color[c] = finite(r, r.get<float>(), "colour");
  if (r.version() >= 2) {
    std::vector<std::uint8_t> graded(n);
    for (auto& g : graded) {
      g = r.get<std::uint8_t>();
      if (g > 1) r.fail("has a corner-colour flag other than 0 or 1");
    }
    for (std::size_t i = 0; i < n; ++i)
      if (graded[i]) {
        CornerColors corners;
        for (glm::vec3& c : corners)
          for (int k = 0; k < 3; ++k) c[k] = finite(r, r.get<float>(), "corner colour");
        fs.strokes[i].corners = corners;
      }
  }
  for (Stroke& s : fs.strokes) s.texId = r.get<std::int32_t>();
  for (Stroke& s : fs.strokes) s.mipLevel = r.get<std::int32_t>();
  for (Stroke& s : fs.strokes) s.texStart = finite(r, r.get<float>(), "texture start");
  for (Stroke& s : fs.strokes) s.texEnd = finite(r, r.get<float>(), "texture end");
  for (std::size_t i = 0; i < n; ++i) {
    Stroke& s = fs.strokes[i];
    s.points.resize(offsets[i + 1] - offsets[i]);
    for (glm::vec2& p : s.points) {
      p.x = finite(r, r.get<float>(), "point");
      p.y = finite(r, r.get<float>(), "point");
    }
  }
  r.end();
  return fs;
}

}  // namespace plume::strokes
