#pragma once
/// Binary frame files of the smoke solver's disk cache (fs::cacheDir()/sim/<key>/frame_NNNN.bin).
///
/// Layout (little-endian, as written by x86-64/arm64 Linux):
///   char[8]  magic "PLUMESIM"
///   u32      format version (kFrameFormatVersion)
///   i32      frame number
///   i32[3]   dims (cells per axis)
///   f64[16]  indexToWorld, column-major (glm order)
///   u32      channel count
///   per channel: u32 name length, name bytes, u32 components (1 scalar, 3 vector),
///                f32 background, components × dims.x·dims.y·dims.z f32 values
///                (x fastest; vectors stored as x array, then y, then z)
///   u64      FNV-1a hash of every preceding byte
/// Files are written through fs::writeAtomically, so readers never see a partial file.
#include <filesystem>
#include <optional>

#include "scene/volume.h"

namespace plume::scene::builtin {

inline constexpr std::uint32_t kFrameFormatVersion = 1;

/// Writes one frame atomically.
void writeFrameFile(const std::filesystem::path& path, const VolumeFrame& frame);

/// Reads one frame; nullopt when the file does not exist. Throws InputError naming the file
/// when it exists but is truncated, corrupt or of another format version.
std::optional<VolumeFrame> readFrameFile(const std::filesystem::path& path);

}  // namespace plume::scene::builtin
