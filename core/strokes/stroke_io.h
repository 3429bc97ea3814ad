#pragma once
/// Files of the stroke stage (docs/strokes.md gives the byte layouts): the anchor state of a
/// frame, from which a render resumes (or a farm slice starts), and the strokes of a frame in a
/// flat layout (offsets + concatenated points, ~60 bytes per stroke instead of the released
/// per-stroke HDF5 groups' 2 KB). Both little-endian, versioned, written atomically; readers
/// throw InputError naming the file for a wrong magic, version, truncation or bad value.
#include <filesystem>

#include "strokes/generator.h"

namespace plume::strokes {

/// Writes `state` exactly (positions and randoms as stored, so a resumed render is identical).
void saveStrokeState(const std::filesystem::path& path, const StrokeState& state);
StrokeState loadStrokeState(const std::filesystem::path& path);

/// Writes a frame's strokes (draw order, canvas size, frame; not the stats).
void saveFrameStrokes(const std::filesystem::path& path, const FrameStrokes& strokes);
FrameStrokes loadFrameStrokes(const std::filesystem::path& path);

}  // namespace plume::strokes
