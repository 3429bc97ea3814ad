#pragma once
/// The declared interfaces of Plume's shader programs (files in shaders/). Build one with
/// ShaderProgram::fromEmbedded(programs::solidRect()).
#include "gpu/shader_program.h"

namespace plume::gpu::programs {

/// A rectangle of one colour: fullscreen.vert.glsl + solid_color.frag.glsl, no attributes.
/// Draw 4 vertices as GL_TRIANGLE_STRIP with any vertex array bound. `uRect` is
/// (xmin, ymin, xmax, ymax) in normalised device coordinates; (-1,-1,1,1) covers the target.
const ProgramDesc& solidRect();

/// A rectangle showing a texture: fullscreen.vert.glsl + textured.frag.glsl. `uTexture` is
/// drawn upright: texture row 0 (an Image's top row) at the rectangle's top edge.
const ProgramDesc& texturedRect();

/// Flat-coloured 2D geometry: position.vert.glsl + solid_color.frag.glsl, attribute
/// `aPosition` (location 0, vec2, NDC), uniform `uColor`.
const ProgramDesc& flat2d();

}  // namespace plume::gpu::programs
