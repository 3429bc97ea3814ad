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

const ProgramDesc& paintStroke() {
  static const ProgramDesc desc{
      .name = "paint_stroke",
      .vertexFile = "paint_stroke.vert.glsl",
      .fragmentFile = "paint_stroke.frag.glsl",
      .uniforms = {{"uCanvasToNdc", GlslType::Vec2},
                   {"uBrush", GlslType::Sampler2D},
                   {"uBrushHeight", GlslType::Sampler2D},
                   {"uPaper", GlslType::Sampler2D},
                   {"uAtlas", GlslType::Vec2},
                   {"uPixelsPerUnit", GlslType::Float},
                   {"uPaper3", GlslType::Vec3},
                   {"uPencilFactor", GlslType::Float},
                   {"uCharcoal", GlslType::Vec3},
                   {"uOpacity", GlslType::Float}},
      .attributes = {{"aPosition", 0, GlslType::Vec2},
                     {"aUv", 1, GlslType::Vec2},
                     {"aColor", 2, GlslType::Vec4},
                     {"aTile", 3, GlslType::Vec2},
                     {"aTangent", 4, GlslType::Vec2},
                     {"aPigment", 5, GlslType::Vec4}},
  };
  return desc;
}

const ProgramDesc& paintFinish() {
  static const ProgramDesc desc{
      .name = "paint_finish",
      .vertexFile = "fullscreen.vert.glsl",
      .fragmentFile = "paint_finish.frag.glsl",
      .uniforms = {{"uRect", GlslType::Vec4},
                   {"uColor", GlslType::Sampler2D},
                   {"uAux", GlslType::Sampler2D},
                   {"uUndercoat", GlslType::Sampler2D},
                   {"uPaper", GlslType::Sampler2D},
                   {"uHasUndercoat", GlslType::Int},
                   {"uBackground", GlslType::Vec4},
                   {"uUndercoatOpacity", GlslType::Float},
                   {"uPaperOpacity", GlslType::Float},
                   {"uCombine", GlslType::Vec3},
                   {"uTexStep", GlslType::Float},
                   {"uHeightScale", GlslType::Float},
                   {"uReliefNeutral", GlslType::Int},
                   {"uLight", GlslType::Vec3},
                   {"uVz", GlslType::Float},
                   {"uGlossiness", GlslType::Float},
                   {"uMaterial", GlslType::Vec3},
                   {"uIntensity", GlslType::Float},
                   {"uCanvasScale", GlslType::Float},
                   {"uCanvasUnits", GlslType::Vec2},
                   {"uPaper3", GlslType::Vec3},
                   {"uDarkening", GlslType::Float}},
  };
  return desc;
}

const ProgramDesc& paintLatentGround() {
  static const ProgramDesc desc{
      .name = "paint_latent_ground",
      .vertexFile = "fullscreen.vert.glsl",
      .fragmentFile = "paint_latent_ground.frag.glsl",
      .uniforms = {{"uRect", GlslType::Vec4},
                   {"uUnder0", GlslType::Sampler2D},
                   {"uUnder1", GlslType::Sampler2D},
                   {"uHasUndercoat", GlslType::Int},
                   {"uUndercoatOpacity", GlslType::Float},
                   {"uBackground0", GlslType::Vec4},
                   {"uBackground1", GlslType::Vec4}},
  };
  return desc;
}

const ProgramDesc& paintPigmentDecode() {
  static const ProgramDesc desc{
      .name = "paint_pigment_decode",
      .vertexFile = "fullscreen.vert.glsl",
      .fragmentFile = "paint_pigment_decode.frag.glsl",
      .uniforms = {{"uRect", GlslType::Vec4}, {"uLatent0", GlslType::Sampler2D}, {"uLatent1", GlslType::Sampler2D}},
  };
  return desc;
}

}  // namespace plume::gpu::programs
