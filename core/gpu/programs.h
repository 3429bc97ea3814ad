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

/// The painter's stroke pass (core/paint/painter.h): paint_stroke.vert.glsl +
/// paint_stroke.frag.glsl, whose fragment source needs paint_common.glsl spliced after its
/// #version line (paint::buildPaintProgram does it). Attributes: aPosition (0, vec2, canvas
/// units), aUv (1), aColor (2, vec4), aTile (3, vec2), aTangent (4, vec2), aPigment (5, vec4).
/// Two outputs (colour, aux); uStyle 0 oil, 1 pencil, 2 charcoal, 3 transparent.
const ProgramDesc& paintStroke();

/// The painter's lighting + compositing pass: fullscreen.vert.glsl + paint_finish.frag.glsl
/// (paint_common.glsl spliced in). Draw 4 vertices as GL_TRIANGLE_STRIP.
const ProgramDesc& paintFinish();

/// Transparent style, latent ground: fullscreen.vert.glsl + paint_latent_ground.frag.glsl, two
/// outputs (premultiplied latents).
const ProgramDesc& paintLatentGround();

/// Transparent style, decode: fullscreen.vert.glsl + paint_pigment_decode.frag.glsl with
/// paint::PigmentModel::glslDecode() spliced after the #version line.
const ProgramDesc& paintPigmentDecode();

}  // namespace plume::gpu::programs
