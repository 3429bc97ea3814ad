#pragma once
/// Surface sources: OBJ files (static with a transform, or one file per frame) and procedural
/// meshes used by the builtin scenes.
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "scene/scene.h"

namespace plume::scene {

/// An OBJ surface. `sequence`: `path` is a frame pattern (`mesh_####.obj`), file number =
/// frame + fileFrameOffset. Meshes are read on demand and cached per frame (static: once).
std::shared_ptr<const SurfaceSource> makeObjSurface(const std::string& path, const glm::dmat4& transform, bool sequence,
                                                    int fileFrameOffset);

/// A surface computed by a function of the frame (builtin scenes).
std::shared_ptr<const SurfaceSource> makeProceduralSurface(std::string description,
                                                           std::function<TriangleMesh(int frame)> meshAt,
                                                           bool animated);

/// UV sphere with `rings` latitude bands and `segments` longitude segments (outward winding).
TriangleMesh makeUvSphere(const glm::dvec3& center, double radius, int rings, int segments);
/// Axis-aligned box (outward winding).
TriangleMesh makeBox(const glm::dvec3& lo, const glm::dvec3& hi);

}  // namespace plume::scene
