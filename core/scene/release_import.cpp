#include "scene/release_import.h"

#include <hdf5.h>

#include <array>
#include <cctype>
#include <cmath>
#include <numbers>
#include <optional>

#include "util/error.h"
#include "util/memory_budget.h"
#include "util/fs.h"
#include "util/json_reader.h"

namespace plume::scene {

glm::dmat4 blenderFromGl() {
  // Columns: images of the GL axes in Blender axes. GL x → B x, GL y (up) → B z, GL z → B −y.
  glm::dmat4 m(0.0);
  m[0] = glm::dvec4(1.0, 0.0, 0.0, 0.0);
  m[1] = glm::dvec4(0.0, 0.0, 1.0, 0.0);
  m[2] = glm::dvec4(0.0, -1.0, 0.0, 0.0);
  m[3] = glm::dvec4(0.0, 0.0, 0.0, 1.0);
  return m;
}

// ------------------------------------------------------------------------------------------------
// camera_NNN.json and light_NNN.json

Camera readReleaseCamera(const std::filesystem::path& file, int width, int height) {
  const json::Json doc = json::parseFile(file, json::kReleaseCameraFile);
  const json::Reader root(doc, file.string());
  const json::Reader cam = root.at("camera");
  root.finish();

  const glm::dvec3 location = cam.at("location").vec3();
  const json::Reader viewReader = cam.at("view_vector");
  const glm::dvec3 view = viewReader.vec3();
  const double filmX = cam.at("film_x").number();
  const double filmY = cam.at("film_y").number();
  if (!(filmX > 0.0) || !(filmY > 0.0)) cam.fail(fmt::format("film size {} x {} mm is not positive", filmX, filmY));
  // The release's camera uses angle_x when the film is at least as wide as tall, else angle_y;
  // the other half-extent follows the film aspect (square pixels).
  const bool horizontal = filmX >= filmY;
  const json::Reader angleReader = cam.at(horizontal ? "angle_x" : "angle_y");
  const double angle = angleReader.number();
  if (!(angle > 0.0) || !(angle < std::numbers::pi))
    angleReader.fail(fmt::format("field of view {} rad is outside (0, pi)", angle));
  std::optional<glm::dmat4> worldGl;
  if (auto w = cam.find("world")) worldGl = w->mat4RowMajor();
  const double clipNear = cam.number("near", 0.001);
  const double clipFar = cam.number("far", 100.0);
  // Documented members the camera model does not need.
  for (const char* key : {"angle_x", "angle_y", "flocal_length", "project_mat"}) cam.ignore(key);
  cam.finish();

  const double viewLength = glm::length(view);
  if (!std::isfinite(viewLength) || !(viewLength > 0.0)) viewReader.fail("view_vector is zero");
  // Camera frame as the release builds it: z = −view, y = world up (Blender +z) orthonormalised.
  const glm::dvec3 back = -view / viewLength;
  const glm::dvec3 worldUp(0.0, 0.0, 1.0);
  glm::dvec3 up = worldUp - glm::dot(back, worldUp) * back;
  glm::dvec3 right;
  Camera out;
  if (glm::length(up) > 1e-9) {
    up = glm::normalize(up);
    right = glm::cross(up, back);
  } else if (worldGl) {
    // Looking straight up or down: the release has no frame here; take roll from `world`.
    const glm::dmat4 world = blenderFromGl() * *worldGl;
    up = glm::dvec3(world[1]);
    up = glm::normalize(up - glm::dot(up, back) * back);
    right = glm::cross(up, back);
  } else {
    viewReader.fail("view_vector is parallel to the up axis and no 'world' matrix gives the roll");
  }
  out.cameraToWorld[0] = glm::dvec4(right, 0.0);
  out.cameraToWorld[1] = glm::dvec4(up, 0.0);
  out.cameraToWorld[2] = glm::dvec4(back, 0.0);
  out.cameraToWorld[3] = glm::dvec4(location, 1.0);
  out.fovDeg = angle * 180.0 / std::numbers::pi;
  out.fit = horizontal ? SensorFit::Horizontal : SensorFit::Vertical;
  out.width = width;
  out.height = height;
  out.clipNear = clipNear;
  out.clipFar = clipFar;
  try {
    out.validate("/camera");
  } catch (const InputError& e) {
    throw InputError(e.message(), {.file = file.string(), .key = "/camera"});
  }
  return out;
}

std::vector<Light> readReleaseLights(const std::filesystem::path& file, const std::vector<glm::dvec3>& baseColors) {
  const json::Json doc = json::parseFile(file, json::kReleaseCameraFile);
  const json::Reader root(doc, file.string());
  const json::Reader list = root.at("lights");
  root.finish();
  const std::size_t n = list.size();
  if (!baseColors.empty() && baseColors.size() != n)
    list.fail(fmt::format("file lists {} lights but the scene settings define {} light colours", n, baseColors.size()));
  std::vector<Light> lights;
  for (std::size_t i = 0; i < n; ++i) {
    const json::Reader entry = list[i];
    Light light;
    light.name = fmt::format("light_{}", i);
    light.type = LightType::Point;
    light.position = entry.at("location").vec3();
    light.intensity = entry.at("power").number();
    entry.finish();
    if (!std::isfinite(light.intensity) || light.intensity < 0.0)
      entry.fail(fmt::format("light power {} is not a non-negative number", light.intensity));
    light.color = baseColors.empty() ? glm::dvec3(1.0) : baseColors[i];
    light.inverseSquare = false;
    lights.push_back(std::move(light));
  }
  return lights;
}

// ------------------------------------------------------------------------------------------------
// HDF5 volumes

namespace {

/// Silences HDF5's automatic error stack printing while alive (errors become InputErrors).
class Hdf5Quiet {
 public:
  Hdf5Quiet() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~Hdf5Quiet() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  Hdf5Quiet(const Hdf5Quiet&) = delete;
  Hdf5Quiet& operator=(const Hdf5Quiet&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

/// Owns one HDF5 identifier and closes it with the matching function.
class Hid {
 public:
  using Closer = herr_t (*)(hid_t);
  Hid(hid_t id, Closer close) : id_(id), close_(close) {}
  ~Hid() {
    if (id_ >= 0) close_(id_);
  }
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_;
  Closer close_;
};

struct ReadContext {
  std::string file;
  std::optional<int> frame;
  [[noreturn]] void fail(const std::string& message) const {
    throw InputError(message, {.file = file, .frame = frame});
  }
};

/// Reads a whole dataset converted to `memType`; checks its element count.
template <typename T>
std::vector<T> readDataset(hid_t fileId, const char* name, hid_t memType, const ReadContext& ctx,
                           std::optional<hsize_t> expected, hsize_t atLeast = 1) {
  if (H5Lexists(fileId, name, H5P_DEFAULT) <= 0) ctx.fail(fmt::format("dataset '{}' is missing", name));
  Hid ds(H5Dopen2(fileId, name, H5P_DEFAULT), H5Dclose);
  if (!ds.valid()) ctx.fail(fmt::format("'{}' is not a readable dataset", name));
  Hid space(H5Dget_space(ds.get()), H5Sclose);
  const hssize_t points = space.valid() ? H5Sget_simple_extent_npoints(space.get()) : -1;
  if (points < 0) ctx.fail(fmt::format("dataset '{}' has an unreadable shape", name));
  const auto count = hsize_t(points);
  if (expected && count != *expected)
    ctx.fail(fmt::format("dataset '{}' has {} values, expected {}", name, count, *expected));
  if (count < atLeast) ctx.fail(fmt::format("dataset '{}' has {} values, expected at least {}", name, count, atLeast));
  Hid fileType(H5Dget_type(ds.get()), H5Tclose);
  const H5T_class_t cls = fileType.valid() ? H5Tget_class(fileType.get()) : H5T_NO_CLASS;
  if (cls != H5T_INTEGER && cls != H5T_FLOAT) ctx.fail(fmt::format("dataset '{}' is not numeric", name));
  // Sized by the file: checked (with the grid it becomes) before it is allocated.
  memory::require(std::uint64_t(std::min(double(count) * sizeof(T) * 2.0, 1.8e19)),
                  fmt::format("reading dataset '{}' of {} values", name, count), {.file = ctx.file, .frame = ctx.frame});
  std::vector<T> out(count);
  if (count > 0 && H5Dread(ds.get(), memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    ctx.fail(fmt::format("dataset '{}' could not be read (corrupt or truncated file)", name));
  return out;
}

DenseGrid readVolume(const std::filesystem::path& file, std::optional<int> frame) {
  const ReadContext ctx{file.string(), frame};
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) ctx.fail("HDF5 volume file does not exist");
  Hdf5Quiet quiet;
  if (H5Fis_hdf5(file.c_str()) <= 0) ctx.fail("not an HDF5 file (or a corrupt one)");
  Hid fileId(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!fileId.valid()) ctx.fail("cannot open HDF5 file");

  const auto res = readDataset<int>(fileId.get(), "resolution", H5T_NATIVE_INT, ctx, 3);
  if (res[0] <= 0 || res[1] <= 0 || res[2] <= 0)
    ctx.fail(fmt::format("dataset 'resolution' is {} x {} x {}, not positive", res[0], res[1], res[2]));
  const auto bbMin = readDataset<double>(fileId.get(), "bb_min", H5T_NATIVE_DOUBLE, ctx, 3);
  const auto cell = readDataset<double>(fileId.get(), "cell_size", H5T_NATIVE_DOUBLE, ctx, {});
  if (!std::isfinite(bbMin[0]) || !std::isfinite(bbMin[1]) || !std::isfinite(bbMin[2]))
    ctx.fail("dataset 'bb_min' is not finite");
  // The release uses only the first component (cubic cells).
  if (!std::isfinite(cell[0]) || !(cell[0] > 0.0))
    ctx.fail(fmt::format("dataset 'cell_size' is {}, not a positive size", cell[0]));
  const glm::ivec3 dims(res[0], res[1], res[2]);
  const auto voxels = hsize_t(dims.x) * hsize_t(dims.y) * hsize_t(dims.z);
  auto data = readDataset<float>(fileId.get(), "data", H5T_NATIVE_FLOAT, ctx, voxels);

  std::int64_t nonFinite = 0;
  std::size_t first = 0;
  for (std::size_t i = 0; i < data.size(); ++i)
    if (!std::isfinite(data[i]) && nonFinite++ == 0) first = i;
  if (nonFinite > 0) {
    const int i = int(first % dims.x), j = int(first / dims.x % dims.y),
              k = int(first / (std::size_t(dims.x) * dims.y));
    ctx.fail(fmt::format("dataset 'data' has {} NaN/Inf values, the first at cell ({}, {}, {})", nonFinite, i, j, k));
  }

  // Index (i,j,k) → GL world bb_min + (i,j,k)·cell → Blender world.
  glm::dmat4 glFromIndex(cell[0]);
  glFromIndex[3] = glm::dvec4(bbMin[0], bbMin[1], bbMin[2], 1.0);
  DenseGrid grid(dims, blenderFromGl() * glFromIndex);
  // File order is Fortran (x fastest), the same as DenseGrid's linear index.
  grid.data() = std::move(data);
  return grid;
}

void writeDataset(hid_t fileId, const char* name, hid_t fileType, hid_t memType, const void* values,
                  std::vector<hsize_t> shape, bool compress, const std::string& file) {
  Hid space(shape.empty() ? H5Screate(H5S_SCALAR) : H5Screate_simple(int(shape.size()), shape.data(), nullptr),
            H5Sclose);
  Hid props(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (compress && !shape.empty() && shape[0] > 0) {
    const hsize_t chunk = std::min<hsize_t>(shape[0], hsize_t(1) << 18);
    H5Pset_chunk(props.get(), 1, &chunk);
    H5Pset_deflate(props.get(), 4);
  }
  Hid ds(H5Dcreate2(fileId, name, fileType, space.get(), H5P_DEFAULT, props.get(), H5P_DEFAULT), H5Dclose);
  if (!ds.valid() || H5Dwrite(ds.get(), memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, values) < 0)
    throw InputError(fmt::format("cannot write dataset '{}'", name), {.file = file, .grid = name});
}

/// Expands `%0Nd`/`%d` or a run of `#` in a frame pattern.
std::filesystem::path expandPattern(const std::string& pattern, int frame) {
  const auto percent = pattern.find('%');
  if (percent != std::string::npos) {
    std::size_t i = percent + 1;
    bool zero = false;
    if (i < pattern.size() && pattern[i] == '0') {
      zero = true;
      ++i;
    }
    int width = 0;
    while (i < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[i])))
      width = width * 10 + (pattern[i++] - '0');
    if (i < pattern.size() && pattern[i] == 'd') {
      const std::string number = zero ? fmt::format("{:0{}d}", frame, width) : fmt::format("{:{}d}", frame, width);
      return pattern.substr(0, percent) + number + pattern.substr(i + 1);
    }
  }
  const auto hash = pattern.find('#');
  if (hash != std::string::npos) {
    std::size_t end = hash;
    while (end < pattern.size() && pattern[end] == '#') ++end;
    return pattern.substr(0, hash) + fmt::format("{:0{}d}", frame, int(end - hash)) + pattern.substr(end);
  }
  return pattern;
}

GridInfo describeGrid(const std::string& name, const std::string& channelName, const DenseGrid& g) {
  return describeDenseGrid(name, channelName, g, "fog volume", "float32, HDF5");
}

class ReleaseVolumeSequence final : public VolumeSource {
 public:
  explicit ReleaseVolumeSequence(ReleaseVolumeOptions options) : opt_(std::move(options)) {
    if (opt_.densityPattern.empty()) throw InputError("HDF5 volume sequence needs a density file pattern");
    const int velocityGiven = int(!opt_.velocityPattern[0].empty()) + int(!opt_.velocityPattern[1].empty()) +
                              int(!opt_.velocityPattern[2].empty());
    if (velocityGiven != 0 && velocityGiven != 3)
      throw InputError("HDF5 volume sequence: give all three velocity patterns (vx, vy, vz) or none");
    hasVelocity_ = velocityGiven == 3;
  }

  std::string describe() const override { return fmt::format("HDF5 volume sequence {}", opt_.densityPattern); }

  VolumeFrame load(int frame, const RunContext& ctx) const override {
    ctx.cancel.check();
    const int fileFrame = frame + opt_.fileFrameOffset;
    VolumeFrame out;
    out.frame = frame;
    out.scalars[channel::kDensity] = readVolume(expandPattern(opt_.densityPattern, fileFrame), frame);
    if (!opt_.temperaturePattern.empty()) {
      DenseGrid t = readVolume(expandPattern(opt_.temperaturePattern, fileFrame), frame);
      for (float& v : t.data()) v = float(opt_.units.temperatureOffset + opt_.units.temperatureScale * double(v));
      out.scalars[channel::kTemperature] = std::move(t);
    }
    if (hasVelocity_) {
      std::array<DenseGrid, 3> gl;
      std::array<std::filesystem::path, 3> files;
      for (int c = 0; c < 3; ++c) {
        ctx.cancel.check();
        files[c] = expandPattern(opt_.velocityPattern[c], fileFrame);
        gl[c] = readVolume(files[c], frame);
      }
      for (int c = 1; c < 3; ++c)
        if (gl[c].dims() != gl[0].dims() || gl[c].indexToWorld() != gl[0].indexToWorld())
          throw InputError(fmt::format("velocity component lattice differs from '{}'", files[0].string()),
                           {.file = files[c].string(), .frame = frame});
      // Components in Blender axes: (vx, −vz, vy) of the GL components, scaled to world units/s.
      const double s = opt_.units.velocityScale;
      auto scaled = [&](DenseGrid g, double factor) {
        for (float& v : g.data()) v = float(factor * double(v));
        return g;
      };
      VectorGrid vel;
      vel.x = scaled(std::move(gl[0]), s);
      vel.y = scaled(std::move(gl[2]), -s);
      vel.z = scaled(std::move(gl[1]), s);
      out.velocity = std::move(vel);
    }
    return out;
  }

  std::vector<GridInfo> inspect(int frame, const RunContext& ctx) const override {
    ctx.cancel.check();
    const int fileFrame = frame + opt_.fileFrameOffset;
    std::vector<GridInfo> out;
    out.push_back(
        describeGrid("density", channel::kDensity, readVolume(expandPattern(opt_.densityPattern, fileFrame), frame)));
    if (!opt_.temperaturePattern.empty())
      out.push_back(describeGrid("temperature", channel::kTemperature,
                                 readVolume(expandPattern(opt_.temperaturePattern, fileFrame), frame)));
    if (hasVelocity_) {
      static constexpr const char* kNames[3] = {"vx", "vy", "vz"};
      for (int c = 0; c < 3; ++c)
        out.push_back(describeGrid(kNames[c], channel::kVelocity,
                                   readVolume(expandPattern(opt_.velocityPattern[c], fileFrame), frame)));
    }
    return out;
  }

  std::vector<std::string> channels() const override {
    std::vector<std::string> out{channel::kDensity};
    if (!opt_.temperaturePattern.empty()) out.push_back(channel::kTemperature);
    if (hasVelocity_) out.push_back(channel::kVelocity);
    return out;
  }

 private:
  ReleaseVolumeOptions opt_;
  bool hasVelocity_ = false;
};

}  // namespace

DenseGrid readReleaseVolume(const std::filesystem::path& file) {
  return readVolume(file, {});
}

void writeReleaseVolume(const std::filesystem::path& file, const DenseGrid& grid) {
  const std::string name = file.string();
  if (grid.empty()) throw InputError("cannot write an empty grid as an HDF5 volume", {.file = name});
  // The layout stores an axis-aligned lattice with cubic cells in GL axes.
  const glm::dmat4 glFromIndex = glm::inverse(blenderFromGl()) * grid.indexToWorld();
  const double cell = glFromIndex[0][0];
  bool representable = cell > 0.0;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 4; ++r) {
      const double expected = (r == c) ? cell : 0.0;
      if (std::abs(glFromIndex[c][r] - expected) > 1e-6 * cell) representable = false;
    }
  if (!representable)
    throw InputError(
        "grid is not an axis-aligned lattice with cubic cells in GL axes; the release's HDF5 "
        "volume layout cannot represent it",
        {.file = name});
  const std::array<float, 3> bbMin = {float(glFromIndex[3][0]), float(glFromIndex[3][1]), float(glFromIndex[3][2])};
  const float cellSize = float(cell);
  const std::array<int, 3> res = {grid.dims().x, grid.dims().y, grid.dims().z};

  fs::writeAtomically(file, [&](const std::filesystem::path& tmp) {
    Hdf5Quiet quiet;
    Hid fileId(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (!fileId.valid()) throw InputError("cannot create HDF5 file", {.file = name});
    writeDataset(fileId.get(), "bb_min", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, bbMin.data(), {3}, false, name);
    writeDataset(fileId.get(), "cell_size", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, &cellSize, {}, false, name);
    writeDataset(fileId.get(), "resolution", H5T_STD_I32LE, H5T_NATIVE_INT, res.data(), {3}, false, name);
    writeDataset(fileId.get(), "data", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, grid.data().data(),
                 {hsize_t(grid.data().size())}, true, name);
    if (H5Fflush(fileId.get(), H5F_SCOPE_LOCAL) < 0) throw InputError("cannot flush HDF5 file", {.file = name});
  });
}

std::shared_ptr<const VolumeSource> makeReleaseVolumeSequence(ReleaseVolumeOptions options) {
  return std::make_shared<ReleaseVolumeSequence>(std::move(options));
}

}  // namespace plume::scene
