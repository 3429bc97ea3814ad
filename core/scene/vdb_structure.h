#pragma once
/// Structural pre-check of an OpenVDB file, run before OpenVDB reads it.
///
/// OpenVDB 10 trusts the counts and lengths in a file: a damaged metadata count or string length
/// makes it allocate gigabytes and run for minutes, and a damaged chunk size in a leaf buffer
/// makes it write past a buffer. This check walks the whole layout (header, file metadata, grid
/// descriptors, each grid's compression flags, metadata, transform, tree topology and leaf
/// buffers) with bounded reads, so that such a file gives a clean InputError in a fraction of a
/// second instead. The topology's compressed chunks (internal nodes' values) are decoded too —
/// OpenVDB leaks the node it reads when one fails — the leaf buffers' are not (sizes only).
///
/// Handles file format versions 222 to 224 (those Plume reads; OpenVDB 10 writes 224). Grids of
/// every registered type are checked down to their metadata and transform; the trees of float,
/// double, vec3s, vec3d, int32, int64, vec3i, bool and mask grids are walked to their last leaf
/// buffer (those of point grids are not). Streamed files (no grid offsets) are walked grid after
/// grid, as OpenVDB reads them; instance grids (sharing another grid's tree) end with their
/// transform.
#include <filesystem>

#include "util/error.h"

namespace plume::scene {

/// Throws InputError when the file at `path` is not a VDB file or its layout is damaged: the
/// message starts "the VDB file is truncated or corrupt: " (or "not a VDB file") and says what
/// is wrong at which byte; the context is `where` (its file defaulting to `path`) plus the grid
/// when one is involved. Reads the file front to back (the topology twice), decoding only the
/// topology's chunks; allocates 64 KB plus one internal node's values (at most 32³ of them),
/// whatever the file claims.
void checkVdbStructure(const std::filesystem::path& path, const ErrorContext& where = {});

}  // namespace plume::scene
