#pragma once
/// Plume scene files (JSON, schema in docs/formats.md) and the Blender exports of
/// ../shared/data (make_public_scenes.py's scene.json), read into the typed Scene.
#include <filesystem>
#include <string>

#include "scene/scene.h"
#include "util/json_reader.h"

namespace plume::scene {

/// Current version of the Plume scene-file schema (key "plume_scene").
inline constexpr int kSceneFileVersion = 1;
/// The most frames a scene's range may hold (11.5 hours at 24 fps): more is a damaged file.
inline constexpr int kMaxFrames = 1'000'000;

/// Reads a Plume scene file. Relative paths resolve against the file's folder. Unknown keys,
/// wrong types and degenerate cameras are InputErrors naming the file and key path.
Scene readSceneFile(const std::filesystem::path& file);

/// True when the JSON looks like a Blender export of the shared data (make_public_scenes.py).
bool isBlenderDataExport(const json::Json& j);

/// Converts a Blender data export (scene.json beside vdb/) into a Plume scene-file document:
/// per-frame cameras, sun and world lights, the VDB pattern with Mantaflow's missing domain
/// translation, velocity and temperature units, and the Principled Volume material.
/// The file pattern of a Blender export's `vdb_files` text: its first path token, without the
/// punctuation of the sentence around it ("vdb/x_NNNN.vdb, frames 1..12" → "vdb/x_NNNN.vdb").
std::string vdbPatternToken(const std::string& text);

json::Json convertBlenderDataExport(const json::Json& j, const std::filesystem::path& file);

/// Builds a Scene from a Plume scene-file document; `baseDir` resolves relative paths.
Scene sceneFromJson(const json::Json& doc, const std::string& file, const std::filesystem::path& baseDir);

}  // namespace plume::scene
