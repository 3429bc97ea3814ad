#include "gpu/programs.h"

namespace plume::gpu::programs {

const ProgramDesc& solidRect() {
  static const ProgramDesc desc{
      .name = "solid_rect",
      .vertexFile = "fullscreen.vert.glsl",
      .fragmentFile = "solid_color.frag.glsl",
      .uniforms = {{"uRect", GlslType::Vec4}, {"uColor", GlslType::Vec4}},
  };
  return desc;
}

const ProgramDesc& texturedRect() {
  static const ProgramDesc desc{
      .name = "textured_rect",
      .vertexFile = "fullscreen.vert.glsl",
      .fragmentFile = "textured.frag.glsl",
      .uniforms = {{"uRect", GlslType::Vec4}, {"uTexture", GlslType::Sampler2D}},
  };
  return desc;
}

const ProgramDesc& flat2d() {
  static const ProgramDesc desc{
      .name = "flat_2d",
      .vertexFile = "position.vert.glsl",
      .fragmentFile = "solid_color.frag.glsl",
      .uniforms = {{"uColor", GlslType::Vec4}},
      .attributes = {{"aPosition", 0, GlslType::Vec2}},
  };
  return desc;
}

}  // namespace plume::gpu::programs
