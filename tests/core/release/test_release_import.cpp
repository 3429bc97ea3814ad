#include <doctest/doctest.h>

#if __has_include(<hdf5.h>)
#include <hdf5.h>
#else
#include <hdf5/serial/hdf5.h>
#endif

#include <cmath>
#include <map>
#include <numbers>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/release_import.h"
#include "scene/scene.h"
#include "support/test_support.h"
#include "util/error.h"
#include "util/memory_budget.h"

using plume::InputError;
using plume::scene::blenderFromGl;
using plume::scene::Camera;
using plume::scene::DenseGrid;
using plume::scene::SensorFit;
using plume::test::TempDir;
using Json = nlohmann::json;

namespace {

void checkVec(const glm::dvec3& a, const glm::dvec3& b, double eps) {
  CHECK(a.x == doctest::Approx(b.x).epsilon(eps));
  CHECK(a.y == doctest::Approx(b.y).epsilon(eps));
  CHECK(a.z == doctest::Approx(b.z).epsilon(eps));
}

glm::dvec3 glFromBlender(const glm::dvec3& b) {
  return {b.x, b.z, -b.y};
}

Json rowMajor(const glm::dmat4& m) {
  Json rows = Json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({m[0][r], m[1][r], m[2][r], m[3][r]});
  return rows;
}

/// A camera_NNN.json as the release writes it (formats.md §4), for a camera at `location`
/// looking along `view` (Blender axes).
Json releaseCamera(const glm::dvec3& location, const glm::dvec3& view, double filmX, double filmY) {
  const double focal = 130.0;
  const double angleX = 2.0 * std::atan(filmX / (2.0 * focal));
  const double angleY = 2.0 * std::atan(24.0 / (2.0 * focal));  // the release's inconsistent angle_y
  // Camera frame in GL axes: z = −direction, y = orthonormalised (0,1,0), x = y × z.
  const glm::dvec3 z = -glm::normalize(glFromBlender(view));
  const glm::dvec3 y = glm::normalize(glm::dvec3(0, 1, 0) - z.y * z);
  const glm::dvec3 x = glm::cross(y, z);
  glm::dmat4 world(1.0);
  world[0] = glm::dvec4(x, 0);
  world[1] = glm::dvec4(y, 0);
  world[2] = glm::dvec4(z, 0);
  world[3] = glm::dvec4(glFromBlender(location), 1);
  const double f = 1.0 / std::tan(angleX / 2.0), aspect = filmX / filmY, n = 0.001, fa = 100.0;
  Json proj = {
      {f, 0, 0, 0}, {0, f * aspect, 0, 0}, {0, 0, -(fa + n) / (fa - n), -2 * fa * n / (fa - n)}, {0, 0, -1, 0}};
  return {{"camera",
           {{"location", {location.x, location.y, location.z}},
            {"view_vector", {view.x, view.y, view.z}},
            {"world", rowMajor(world)},
            {"flocal_length", focal},
            {"film_x", filmX},
            {"film_y", filmY},
            {"angle_x", angleX},
            {"angle_y", angleY},
            {"near", n},
            {"far", fa},
            {"project_mat", proj}}}};
}

/// Writes an HDF5 file with the given datasets (float32 or int32, 1-D or scalar) by hand.
struct Dataset {
  std::vector<double> values;
  bool integer = false;
  bool scalar = false;
};
void writeHdf5(const std::filesystem::path& file, const std::map<std::string, Dataset>& sets) {
  hid_t f = H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  REQUIRE(f >= 0);
  for (const auto& [name, ds] : sets) {
    const hsize_t n = ds.values.size();
    hid_t space = ds.scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr);
    hid_t props = H5Pcreate(H5P_DATASET_CREATE);
    if (!ds.scalar && n > 4) {
      H5Pset_chunk(props, 1, &n);
      H5Pset_deflate(props, 6);
    }
    hid_t d = H5Dcreate2(f, name.c_str(), ds.integer ? H5T_STD_I32LE : H5T_IEEE_F32LE, space, H5P_DEFAULT, props,
                         H5P_DEFAULT);
    REQUIRE(d >= 0);
    if (ds.integer) {
      std::vector<int> v(ds.values.begin(), ds.values.end());
      REQUIRE(H5Dwrite(d, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) >= 0);
    } else {
      std::vector<float> v(ds.values.begin(), ds.values.end());
      REQUIRE(H5Dwrite(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) >= 0);
    }
    H5Dclose(d);
    H5Pclose(props);
    H5Sclose(space);
  }
  H5Fclose(f);
}

/// Value stored at GL cell (i, j, k) in the hand-written volumes.
double cellValue(int i, int j, int k) {
  return 100.0 * i + 10.0 * j + k + 0.5;
}

std::map<std::string, Dataset> volumeDatasets(int nx, int ny, int nz, glm::dvec3 bbMin, double cell,
                                              double scale = 1.0) {
  std::vector<double> data;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) data.push_back(scale * cellValue(i, j, k));  // x fastest
  return {{"bb_min", {{bbMin.x, bbMin.y, bbMin.z}}},
          {"cell_size", {{cell, cell, cell}}},
          {"resolution", {{double(nx), double(ny), double(nz)}, true}},
          {"data", {data}}};
}

}  // namespace

TEST_CASE("blenderFromGl maps GL (x, y, z) to Blender (x, -z, y)") {
  const glm::dvec3 b = glm::dvec3(blenderFromGl() * glm::dvec4(1.0, 2.0, 3.0, 1.0));
  CHECK(b == glm::dvec3(1.0, -3.0, 2.0));
  CHECK(glFromBlender(b) == glm::dvec3(1.0, 2.0, 3.0));
  CHECK(glm::determinant(blenderFromGl()) == doctest::Approx(1.0));
}

TEST_CASE("release camera json becomes a Blender-axes Plume camera") {
  TempDir tmp;
  const glm::dvec3 location(-47.5, -30.4, 13.5);
  const glm::dvec3 view = glm::normalize(glm::dvec3(0.876, 0.470, -0.105));
  plume::test::writeFile(tmp / "camera_001.json", releaseCamera(location, view, 36.0, 36.0).dump(1));
  const Camera cam = plume::scene::readReleaseCamera(tmp / "camera_001.json", 512, 512);
  checkVec(cam.position(), location, 1e-12);
  checkVec(cam.forward(), view, 1e-12);
  checkVec(cam.ray(256.0, 256.0).dir, view, 1e-12);
  CHECK(cam.fit == SensorFit::Horizontal);
  CHECK(cam.fovDeg == doctest::Approx(2.0 * std::atan(18.0 / 130.0) * 180.0 / std::numbers::pi));
  CHECK(cam.tanHalfExtent().x == doctest::Approx(0.138462).epsilon(1e-5));
  CHECK(cam.tanHalfExtent().y == doctest::Approx(0.138462).epsilon(1e-5));
  CHECK(cam.width == 512);
  CHECK(cam.clipNear == doctest::Approx(0.001));
  CHECK(cam.clipFar == doctest::Approx(100.0));
  // Up is world +z orthonormalised, as the release's camera frame.
  CHECK(std::abs(glm::dot(cam.right(), glm::dvec3(0, 0, 1))) < 1e-12);
  CHECK(cam.up().z > 0.9);
  // Plume's frame converted to GL equals the file's `world` matrix.
  const glm::dmat4 worldGl = glm::inverse(blenderFromGl()) * cam.cameraToWorld;
  const Json file = releaseCamera(location, view, 36.0, 36.0);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      CHECK(worldGl[c][r] == doctest::Approx(file["camera"]["world"][r][c].get<double>()).epsilon(1e-12));
}

TEST_CASE("release camera: a tall film uses angle_y, the other half-extent from the aspect") {
  TempDir tmp;
  Json j = releaseCamera({0, -10, 1}, {0, 1, 0}, 24.0, 36.0);
  j["camera"]["angle_y"] = 0.5;
  plume::test::writeFile(tmp / "camera_002.json", j.dump());
  const Camera cam = plume::scene::readReleaseCamera(tmp / "camera_002.json", 200, 300);
  CHECK(cam.fit == SensorFit::Vertical);
  CHECK(cam.fovDeg == doctest::Approx(0.5 * 180.0 / std::numbers::pi));
  CHECK(cam.tanHalfExtent().y == doctest::Approx(std::tan(0.25)));
  CHECK(cam.tanHalfExtent().x == doctest::Approx(std::tan(0.25) * 24.0 / 36.0));
}

TEST_CASE("release camera: missing keys, unknown keys and degenerate views are refused") {
  TempDir tmp;
  const auto path = tmp / "camera_003.json";
  Json j = releaseCamera({0, -10, 1}, {0, 1, 0}, 36.0, 36.0);
  j["camera"].erase("location");
  plume::test::writeFile(path, j.dump());
  CHECK_THROWS_WITH_AS(plume::scene::readReleaseCamera(path, 64, 64),
                       doctest::Contains("missing required key 'location'"), InputError);
  CHECK_THROWS_WITH_AS(plume::scene::readReleaseCamera(path, 64, 64), doctest::Contains("camera_003.json"), InputError);

  j = releaseCamera({0, -10, 1}, {0, 1, 0}, 36.0, 36.0);
  j["camera"]["lens_typo"] = 1;
  plume::test::writeFile(path, j.dump());
  CHECK_THROWS_WITH_AS(plume::scene::readReleaseCamera(path, 64, 64), doctest::Contains("/camera/lens_typo"),
                       InputError);

  j = releaseCamera({0, -10, 1}, {0, 1, 0}, 36.0, 36.0);
  j["camera"]["angle_x"] = 0.0;
  plume::test::writeFile(path, j.dump());
  CHECK_THROWS_WITH_AS(plume::scene::readReleaseCamera(path, 64, 64), doctest::Contains("/camera/angle_x"), InputError);

  j = releaseCamera({0, -10, 1}, {0, 1, 0}, 36.0, 36.0);
  j["camera"]["view_vector"] = {0.0, 0.0, 0.0};
  plume::test::writeFile(path, j.dump());
  CHECK_THROWS_WITH_AS(plume::scene::readReleaseCamera(path, 64, 64), doctest::Contains("/camera/view_vector"),
                       InputError);

  // Straight down: the roll comes from the `world` matrix.
  j = releaseCamera({0, 0, 10}, {0, 0, -1}, 36.0, 36.0);
  glm::dmat4 world(1.0);  // GL: camera looks along GL −y (Blender −z), its up is GL −z (Blender +y)
  world[0] = {1, 0, 0, 0};
  world[1] = {0, 0, -1, 0};
  world[2] = {0, 1, 0, 0};
  world[3] = {0, 10, 0, 1};
  j["camera"]["world"] = rowMajor(world);
  plume::test::writeFile(path, j.dump());
  const Camera down = plume::scene::readReleaseCamera(path, 64, 64);
  checkVec(down.forward(), {0, 0, -1}, 1e-12);
  checkVec(down.up(), {0, 1, 0}, 1e-12);
  j["camera"].erase("world");
  plume::test::writeFile(path, j.dump());
  CHECK_THROWS_WITH_AS(plume::scene::readReleaseCamera(path, 64, 64), doctest::Contains("parallel"), InputError);

  CHECK_THROWS_WITH_AS(plume::scene::readReleaseCamera(tmp / "nope.json", 64, 64), doctest::Contains("nope.json"),
                       InputError);
}

TEST_CASE("release lights: positions and powers with base colours by list position") {
  TempDir tmp;
  const auto path = tmp / "light_001.json";
  plume::test::writeFile(path, R"({"lights": [{"location": [-500, -500, -600], "power": 1.9},
                                              {"location": [297, 335, 302], "power": 1.58}]})");
  const auto lights = plume::scene::readReleaseLights(path, {{1.0, 0.9, 0.8}, {0.2, 0.3, 0.4}});
  REQUIRE(lights.size() == 2);
  CHECK(lights[0].type == plume::scene::LightType::Point);
  CHECK(lights[0].position == glm::dvec3(-500, -500, -600));
  CHECK(lights[0].intensity == doctest::Approx(1.9));
  CHECK(lights[1].color == glm::dvec3(0.2, 0.3, 0.4));
  checkVec(lights[1].radiance(), glm::dvec3(0.2, 0.3, 0.4) * 1.58, 1e-12);
  CHECK_THROWS_WITH_AS(plume::scene::readReleaseLights(path, {{1, 1, 1}}), doctest::Contains("2 lights"), InputError);
  plume::test::writeFile(path, R"({"lights": [{"location": [1, 2, 3]}]})");
  CHECK_THROWS_WITH_AS(plume::scene::readReleaseLights(path, {}), doctest::Contains("missing required key 'power'"),
                       InputError);
}

TEST_CASE("release HDF5 volume: Fortran order and GL → Blender axes") {
  TempDir tmp;
  const int nx = 3, ny = 4, nz = 5;
  const glm::dvec3 bbMin(1.5, -2.0, 0.25);
  const double cell = 0.5;
  writeHdf5(tmp / "density_001.h5", volumeDatasets(nx, ny, nz, bbMin, cell));
  const DenseGrid grid = plume::scene::readReleaseVolume(tmp / "density_001.h5");
  REQUIRE(grid.dims() == glm::ivec3(nx, ny, nz));
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        CHECK(grid.at(i, j, k) == doctest::Approx(cellValue(i, j, k)));
        // The centre of GL cell (i,j,k) is bb_min + (i,j,k)·cell; in Blender axes (x, −z, y).
        const glm::dvec3 gl = bbMin + cell * glm::dvec3(i, j, k);
        const glm::dvec3 world = glm::dvec3(grid.indexToWorld() * glm::dvec4(i, j, k, 1.0));
        checkVec(world, {gl.x, -gl.z, gl.y}, 1e-12);
      }

  // Round trip through Plume's writer keeps values, lattice and layout.
  plume::scene::writeReleaseVolume(tmp / "copy.h5", grid);
  const DenseGrid back = plume::scene::readReleaseVolume(tmp / "copy.h5");
  REQUIRE(back.dims() == grid.dims());
  CHECK(back.data() == grid.data());
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) CHECK(back.indexToWorld()[c][r] == doctest::Approx(grid.indexToWorld()[c][r]));

  // A grid that is not axis-aligned in GL axes cannot be written in this layout.
  DenseGrid rotated = grid;
  glm::dmat4 m = grid.indexToWorld();
  std::swap(m[0], m[1]);
  rotated.setIndexToWorld(m);
  CHECK_THROWS_AS(plume::scene::writeReleaseVolume(tmp / "rot.h5", rotated), InputError);
  CHECK_FALSE(std::filesystem::exists(tmp / "rot.h5"));
}

TEST_CASE("release HDF5 volume: missing, mis-sized and corrupt data name file and dataset") {
  TempDir tmp;
  auto sets = volumeDatasets(2, 3, 4, {0, 0, 0}, 1.0);
  auto missing = sets;
  missing.erase("bb_min");
  writeHdf5(tmp / "no_bbmin.h5", missing);
  CHECK_THROWS_WITH_AS(plume::scene::readReleaseVolume(tmp / "no_bbmin.h5"),
                       doctest::Contains("dataset 'bb_min' is missing"), InputError);
  CHECK_THROWS_WITH_AS(plume::scene::readReleaseVolume(tmp / "no_bbmin.h5"), doctest::Contains("no_bbmin.h5"),
                       InputError);

  auto noData = sets;
  noData.erase("data");
  writeHdf5(tmp / "no_data.h5", noData);
  CHECK_THROWS_WITH_AS(plume::scene::readReleaseVolume(tmp / "no_data.h5"),
                       doctest::Contains("dataset 'data' is missing"), InputError);

  auto shortData = sets;
  shortData["data"].values.pop_back();
  writeHdf5(tmp / "short.h5", shortData);
  CHECK_THROWS_WITH_AS(plume::scene::readReleaseVolume(tmp / "short.h5"),
                       doctest::Contains("dataset 'data' has 23 values, expected 24"), InputError);

  auto badRes = sets;
  badRes["resolution"].values = {2, 3};
  writeHdf5(tmp / "res.h5", badRes);
  CHECK_THROWS_WITH_AS(plume::scene::readReleaseVolume(tmp / "res.h5"), doctest::Contains("dataset 'resolution'"),
                       InputError);

  auto nan = sets;
  nan["data"].values[7] = std::nan("");
  writeHdf5(tmp / "nan.h5", nan);
  CHECK_THROWS_WITH_AS(plume::scene::readReleaseVolume(tmp / "nan.h5"), doctest::Contains("NaN/Inf"), InputError);

  auto scalarCell = sets;
  scalarCell["cell_size"] = {{0.25}, false, true};
  writeHdf5(tmp / "scalar_cell.h5", scalarCell);
  CHECK(plume::scene::readReleaseVolume(tmp / "scalar_cell.h5").voxelSize().x == doctest::Approx(0.25));

  plume::test::writeFile(tmp / "garbage.h5", "this is not an HDF5 file\n");
  CHECK_THROWS_WITH_AS(plume::scene::readReleaseVolume(tmp / "garbage.h5"), doctest::Contains("garbage.h5"),
                       InputError);
  // A truncated real file: the header survives, the data does not.
  writeHdf5(tmp / "full.h5", volumeDatasets(16, 16, 16, {0, 0, 0}, 1.0));
  const auto size = std::filesystem::file_size(tmp / "full.h5");
  std::filesystem::copy_file(tmp / "full.h5", tmp / "cut.h5");
  std::filesystem::resize_file(tmp / "cut.h5", size / 2);
  CHECK_THROWS_WITH_AS(plume::scene::readReleaseVolume(tmp / "cut.h5"), doctest::Contains("cut.h5"), InputError);
  CHECK_THROWS_WITH_AS(plume::scene::readReleaseVolume(tmp / "absent.h5"), doctest::Contains("does not exist"),
                       InputError);

  // A dataset sized by the file is checked against the memory budget before it is allocated.
  writeHdf5(tmp / "budget.h5", volumeDatasets(16, 16, 16, {0, 0, 0}, 1.0));
  plume::memory::setBudget(16 << 10);
  CHECK_THROWS_WITH_AS(plume::scene::readReleaseVolume(tmp / "budget.h5"),
                       doctest::Contains("reading dataset 'data' of 4096 values needs 32 KiB"), InputError);
  plume::memory::setBudget(0);
}

TEST_CASE("release volume sequence: density, temperature units and velocity axes") {
  TempDir tmp;
  const int nx = 2, ny = 3, nz = 2;
  for (int frame : {4, 5}) {
    writeHdf5(tmp / fmt::format("density_{:03d}.h5", frame), volumeDatasets(nx, ny, nz, {0, 0, 0}, 0.1, frame));
    writeHdf5(tmp / fmt::format("temp_{:03d}.h5", frame), volumeDatasets(nx, ny, nz, {0, 0, 0}, 0.1));
    const char* names[3] = {"vx", "vy", "vz"};
    for (int c = 0; c < 3; ++c) {
      auto sets = volumeDatasets(nx, ny, nz, {0, 0, 0}, 0.1);
      for (double& v : sets["data"].values) v = c + 1.0;  // GL velocity (1, 2, 3)
      writeHdf5(tmp / fmt::format("{}_{:03d}.h5", names[c], frame), sets);
    }
  }
  plume::scene::ReleaseVolumeOptions opt;
  opt.densityPattern = (tmp / "density_%03d.h5").string();
  opt.temperaturePattern = (tmp / "temp_%03d.h5").string();
  opt.velocityPattern[0] = (tmp / "vx_%03d.h5").string();
  opt.velocityPattern[1] = (tmp / "vy_%03d.h5").string();
  opt.velocityPattern[2] = (tmp / "vz_%03d.h5").string();
  opt.fileFrameOffset = 1;
  opt.units.temperatureScale = 1000.0;
  opt.units.temperatureOffset = 300.0;
  opt.units.velocityScale = 2.0;
  const auto source = plume::scene::makeReleaseVolumeSequence(opt);
  CHECK(source->channels() == std::vector<std::string>{"density", "temperature", "velocity"});
  const plume::RunContext ctx;
  const auto frame = source->load(3, ctx);  // file 004
  const auto* density = frame.find(plume::scene::channel::kDensity);
  REQUIRE(density);
  CHECK(density->at(1, 2, 1) == doctest::Approx(4.0 * cellValue(1, 2, 1)));
  const auto* temperature = frame.find(plume::scene::channel::kTemperature);
  REQUIRE(temperature);
  CHECK(temperature->at(1, 0, 1) == doctest::Approx(300.0 + 1000.0 * cellValue(1, 0, 1)));
  REQUIRE(frame.velocity.has_value());
  // GL (1, 2, 3) → Blender (1, −3, 2), times the velocity scale.
  checkVec(frame.velocity->at(1, 1, 1), {2.0, -6.0, 4.0}, 1e-6);
  CHECK(frame.velocity->x.indexToWorld() == density->indexToWorld());
  CHECK(source->inspect(4, ctx).size() == 5);
  CHECK_THROWS_WITH_AS(source->load(10, ctx), doctest::Contains("density_011.h5"), InputError);
  CHECK_THROWS_WITH_AS(source->load(10, ctx), doctest::Contains("frame 10"), InputError);

  plume::scene::ReleaseVolumeOptions partial;
  partial.densityPattern = opt.densityPattern;
  partial.velocityPattern[0] = opt.velocityPattern[0];
  CHECK_THROWS_AS(plume::scene::makeReleaseVolumeSequence(partial), InputError);
}

TEST_CASE("a scene file reads the release layout: camera and light sequences and HDF5 volumes") {
  TempDir tmp;
  // Two frames of a 4×3×2 density in GL axes, cell size 0.5, the camera orbiting a little.
  glm::dmat4 indexToWorld = blenderFromGl();
  indexToWorld = glm::scale(indexToWorld, glm::dvec3(0.5));
  for (int f = 1; f <= 2; ++f) {
    DenseGrid g({4, 3, 2}, indexToWorld, 0.0f);
    for (float& v : g.data()) v = 0.25f * float(f);
    plume::scene::writeReleaseVolume(tmp / fmt::format("volume/density_{:03d}.h5", f), g);
    plume::test::writeFile(tmp / fmt::format("camera/camera_{:03d}.json", f),
                           releaseCamera({10.0 + f, -50.0, 5.0}, {-0.2, 1.0, -0.1}, 36.0, 36.0).dump());
    plume::test::writeFile(tmp / fmt::format("light/light_{:03d}.json", f),
                           fmt::format(R"({{"lights": [{{"location": [-500, -500, {}], "power": 1.9}}]}})", 600 + f));
  }
  plume::test::writeFile(tmp / "scene.json", R"({
    "plume_scene": 1, "frames": {"start": 1, "end": 2, "fps": 24},
    "volume": {"type": "release_hdf5", "density": "volume/density_%03d.h5"},
    "medium": {"extinction_scale": 0.3, "albedo": 0.9},
    "camera": {"width": 512, "height": 512, "release_files": "camera/camera_%03d.json",
               "first_frame": 1, "last_frame": 2},
    "release_lights": {"files": "light/light_%03d.json", "colors": [[1.5, 1.04, 0.34]]}
  })");
  plume::scene::Scene s = plume::scene::openScene((tmp / "scene.json").string(), {});
  CHECK(s.frameCount() == 2);
  checkVec(s.camera.at(2).position(), {12.0, -50.0, 5.0}, 1e-9);
  checkVec(s.camera.at(1).forward(), glm::normalize(glm::dvec3(-0.2, 1.0, -0.1)), 1e-9);
  REQUIRE(s.lights.size() == 1);
  CHECK(s.lights[0].animated());
  checkVec(s.lights[0].at(2).position, {-500, -500, 602}, 1e-12);
  checkVec(s.lights[0].at(1).radiance(), glm::dvec3(1.5, 1.04, 0.34) * 1.9, 1e-12);
  plume::scene::VolumeFrame v = s.volume->load(2, {});
  REQUIRE(v.find("density"));
  CHECK(v.find("density")->range().max == doctest::Approx(0.5));
}
