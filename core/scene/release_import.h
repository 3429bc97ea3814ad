#pragma once
/// Interoperability with the official release (spec/formats.md): per-frame camera_NNN.json and
/// light_NNN.json files, and its HDF5 volume layout (bb_min, cell_size, resolution, Fortran-order
/// float32 data, OpenGL y-up axes).
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "scene/camera.h"
#include "scene/light.h"
#include "scene/volume.h"

namespace plume::scene {

/// Axis convention of files: the release's volume/camera `world` use OpenGL axes (y up); Plume's
/// world is Blender's (z up). (x, y, z)_GL = (x, z, −y)_Blender.
glm::dmat4 blenderFromGl();

/// Reads one release camera_NNN.json (2025 format) into a Plume camera in Blender world axes.
/// `width`/`height` set the image size (the files carry no pixel size).
Camera readReleaseCamera(const std::filesystem::path& file, int width, int height);

/// Reads one release light_NNN.json: positions (Blender axes) and power per light, combined with
/// base colours (from scene_setting.xml, given by the caller) into point lights.
std::vector<Light> readReleaseLights(const std::filesystem::path& file, const std::vector<glm::dvec3>& baseColors);

/// A 3-D HDF5 volume as the release writes it; throws InputError naming the file and dataset.
DenseGrid readReleaseVolume(const std::filesystem::path& file);
/// Writes a grid in the release's HDF5 layout (used for round-trip tests and export).
void writeReleaseVolume(const std::filesystem::path& file, const DenseGrid& grid);

struct ReleaseVolumeOptions {
  std::string densityPattern;      ///< e.g. ".../density_%03d.h5"
  std::string temperaturePattern;  ///< optional
  std::string velocityPattern[3];  ///< optional vx, vy, vz
  int fileFrameOffset = 0;
  VolumeUnits units;
};
/// The release's HDF5 volume sequence as a VolumeSource (converted to Blender axes).
std::shared_ptr<const VolumeSource> makeReleaseVolumeSequence(ReleaseVolumeOptions options);

}  // namespace plume::scene
