#include "paint/painter.h"

#include <algorithm>
#include <chrono>
#include <initializer_list>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>

#include <glad/gl.h>

#include "gpu/context.h"
#include "gpu/gl_objects.h"
#include "gpu/programs.h"
#include "gpu/shader_program.h"
#include "gpu/shader_sources.h"
#include "paint/brush_textures.h"
#include "paint/pigment.h"
#include "paint/stroke_batch.h"
#include "util/error.h"
#include "util/parallel.h"

namespace plume::paint {
namespace {

using gpu::Framebuffer;
using gpu::ShaderProgram;
using gpu::Texture2D;
using gpu::TextureFormat;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string_view embeddedShader(std::string_view file) {
  const std::string_view source = embedded::shaders::find(file);
  if (source.empty()) throw InternalError(fmt::format("shader {} is not embedded", file));
  return source;
}

/// `source` with `insert` placed right after its #version line.
std::string splice(std::string_view source, std::string_view insert) {
  const std::size_t eol = source.find('\n');
  PLUME_CHECK(source.starts_with("#version") && eol != std::string_view::npos);
  return std::string(source.substr(0, eol + 1)) + std::string(insert) + std::string(source.substr(eol + 1));
}

ShaderProgram buildProgram(const gpu::ProgramDesc& desc, std::string_view insert) {
  return ShaderProgram::fromSources(desc, embeddedShader(desc.vertexFile),
                                    splice(embeddedShader(desc.fragmentFile), insert));
}

int styleIndex(PaintStyle style) {
  return int(style);
}

bool contains(std::initializer_list<std::string_view> names, std::string_view name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

/// `desc` without the uniforms and attributes that `style`'s specialisation (STYLE = style) of
/// the stroke and finish shaders does not use (GL drops them, and ShaderProgram checks that every
/// declared one is active).
gpu::ProgramDesc styleDesc(gpu::ProgramDesc desc, PaintStyle style) {
  const bool oil = style == PaintStyle::Oil, pencil = style == PaintStyle::Pencil;
  const bool charcoal = style == PaintStyle::Charcoal, transparent = style == PaintStyle::Transparent;
  const bool paper = pencil || charcoal;
  auto unused = [&](std::string_view n) {
    if (n == "uBrushHeight" || n == "uCombine" || n == "uTexStep" || n == "uHeightScale" || n == "uReliefNeutral")
      return !oil;
    if (n == "uAux") return !(oil || charcoal);
    if (n == "uPixelsPerUnit" || n == "uPaper" || n == "uPaper3" || n == "uPaperOpacity" || n == "uCanvasUnits")
      return !paper;
    if (n == "uPencilFactor" || n == "aTangent") return !pencil;
    if (n == "uCharcoal" || n == "uDarkening") return !charcoal;
    if (n == "uOpacity" || n == "aPigment") return !transparent;
    if (contains({"uLight", "uVz", "uGlossiness", "uMaterial", "uIntensity", "uCanvasScale"}, n)) return transparent;
    return false;
  };
  std::erase_if(desc.uniforms, [&](const gpu::UniformDecl& u) { return unused(u.name); });
  std::erase_if(desc.attributes, [&](const gpu::AttributeDecl& a) { return unused(a.name); });
  return desc;
}

bool declares(const ShaderProgram& p, std::string_view name) {
  const auto& u = p.desc().uniforms;
  return std::any_of(u.begin(), u.end(), [&](const gpu::UniformDecl& d) { return d.name == name; });
}

/// Sets the uniform when the program's specialisation uses it.
template <typename T>
void setUsed(ShaderProgram& p, std::string_view name, const T& value) {
  if (declares(p, name)) p.set(name, value);
}

void setSamplerUsed(ShaderProgram& p, std::string_view name, int unit) {
  if (declares(p, name)) p.setSampler(name, unit);
}

/// A texture of the style: the user's file when given, else the builtin.
Image styleTexture(const std::string& file, BuiltinTexture builtin, const char* key) {
  if (file.empty()) return loadBuiltinTexture(builtin);
  try {
    return loadTextureFile(file);
  } catch (const InputError& e) {
    throw InputError(e.message(), {.file = file, .key = key});
  }
}

void checkAtlas(const Image& image, const PaintSettings& s, const std::string& file, const char* key) {
  const int columns = (1 << s.brushLevels) - 1;
  if (image.width % columns != 0 || image.height % s.brushVariants != 0)
    throw InputError(fmt::format("brush atlas {}×{} does not divide into {} variant(s) × {} tile widths", image.width,
                                 image.height, s.brushVariants, columns),
                     {.file = file, .key = key});
}

/// sRGB straight RGBA (1, 3 or 4 channels) → linear premultiplied RGBA. Throws InputError for a
/// non-finite value.
Image linearPremultiplied(const Image& srgb, const RunContext& ctx) {
  if (srgb.empty() || srgb.width <= 0 || srgb.height <= 0)
    throw InputError("the undercoat image is empty", {.key = "undercoat"});
  if (srgb.channels != 1 && srgb.channels != 3 && srgb.channels != 4)
    throw InputError(fmt::format("the undercoat has {} channels (1, 3 or 4 expected)", srgb.channels),
                     {.key = "undercoat"});
  for (float v : srgb.pixels)
    if (!std::isfinite(v)) throw InputError("the undercoat has non-finite values", {.key = "undercoat"});
  const Image rgba = toRgba(srgb);
  Image out(rgba.width, rgba.height, 4);
  parallelFor(ctx, 0, rgba.height, [&](std::int64_t y) {
    for (int x = 0; x < rgba.width; ++x) {
      const float a = std::clamp(rgba.at(x, int(y), 3), 0.0f, 1.0f);
      for (int c = 0; c < 3; ++c)
        out.at(x, int(y), c) = srgbToLinear(std::clamp(rgba.at(x, int(y), c), 0.0f, 1.0f)) * a;
      out.at(x, int(y), 3) = a;
    }
  });
  return out;
}

/// The two premultiplied latent images of a linear premultiplied image (transparent style).
std::pair<Image, Image> latentImages(const Image& premultiplied, const PigmentModel& model, const RunContext& ctx) {
  Image l0(premultiplied.width, premultiplied.height, 4), l1(premultiplied.width, premultiplied.height, 4);
  parallelFor(ctx, 0, premultiplied.height, [&](std::int64_t yy) {
    const int y = int(yy);
    for (int x = 0; x < premultiplied.width; ++x) {
      const float a = premultiplied.at(x, y, 3);
      if (a <= 0.0f) continue;
      const glm::vec3 rgb(premultiplied.at(x, y, 0) / a, premultiplied.at(x, y, 1) / a, premultiplied.at(x, y, 2) / a);
      const PigmentLatent z = model.encode(rgb);
      for (int c = 0; c < 3; ++c) {
        l0.at(x, y, c) = z.c[c] * a;
        l1.at(x, y, c) = z.residual[c] * a;
      }
      l0.at(x, y, 3) = l1.at(x, y, 3) = a;
    }
  });
  return {std::move(l0), std::move(l1)};
}

void drawQuad() {
  glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
}

void bindTexture(int unit, const Texture2D& texture) {
  glBindTextureUnit(GLuint(unit), texture.id());
}

}  // namespace

struct Painter::Impl {
  PaintSettings settings;
  PaintTimings timings;
  const PigmentModel* pigments = nullptr;
  ShaderProgram strokeProgram, finishProgram, groundProgram, decodeProgram;
  Texture2D brush, heightBrush, paper, blank;
  Framebuffer strokeTarget, output;
  gpu::VertexArray strokeVao, emptyVao;
  gpu::Buffer vertices, indices;  ///< persistently mapped; the stroke batch is written straight into them
  int strokeVaoStride = 0;
  bool painted = false;  ///< a paint() has filled strokeTarget

  explicit Impl(const PaintSettings& s) : settings(s) {
    settings.validate();
    GLint maxSize = 0, viewport[2] = {0, 0};
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxSize);
    glGetIntegerv(GL_MAX_VIEWPORT_DIMS, viewport);
    const int limit = std::min({int(maxSize), int(viewport[0]), int(viewport[1])});
    if (settings.canvasWidth > limit || settings.canvasHeight > limit)
      throw InputError(fmt::format("canvas {}×{} exceeds this GL context's limit of {} pixels per side",
                                   settings.canvasWidth, settings.canvasHeight, limit),
                       {.key = settings.canvasWidth > limit ? "canvas_width" : "canvas_height"});
    loadTextures();
    const std::string insert =
        fmt::format("#define STYLE {}\n{}", styleIndex(settings.style), embeddedShader("paint_common.glsl"));
    strokeProgram = buildProgram(styleDesc(gpu::programs::paintStroke(), settings.style), insert);
    if (settings.style != PaintStyle::Transparent)
      finishProgram = buildProgram(styleDesc(gpu::programs::paintFinish(), settings.style), insert);
    if (settings.style == PaintStyle::Transparent) {
      pigments = &PigmentModel::standard();
      groundProgram = buildProgram(gpu::programs::paintLatentGround(), "");
      decodeProgram = buildProgram(gpu::programs::paintPigmentDecode(), pigments->glslDecode());
    }
    // Half floats for the stroke targets: half the blending bandwidth of 32F. Precision: colour
    // and pigment latents in [0, 1] keep 11 significant bits (~5e-4, below an 8-bit step); the oil
    // overlap count k/256 is exact for k ≤ 2048; brush heights come from 8-bit textures.
    strokeTarget = Framebuffer::create(settings.canvasWidth, settings.canvasHeight,
                                       {TextureFormat::Rgba16F, TextureFormat::Rgba16F});
    output = Framebuffer::create(settings.canvasWidth, settings.canvasHeight, {TextureFormat::Rgba32F});
    strokeVao = gpu::VertexArray::create();
    emptyVao = gpu::VertexArray::create();
    gpu::checkGlError("creating the painter");
  }

  void loadTextures() {
    blank = Texture2D::fromImage(Image(1, 1, 4, 1.0f), TextureFormat::Rgba8);
    const PaintStyle style = settings.style;
    const BuiltinTexture brushKind = style == PaintStyle::Pencil     ? BuiltinTexture::PencilBrush
                                     : style == PaintStyle::Charcoal ? BuiltinTexture::CharcoalBrush
                                                                     : BuiltinTexture::OilColor;
    const Image brushImage = styleTexture(settings.brushFile, brushKind, "brush_file");
    checkAtlas(brushImage, settings, settings.brushFile, "brush_file");
    brush = Texture2D::fromImage(brushImage, TextureFormat::Rgba8);
    if (style == PaintStyle::Oil) {
      // A user brush without its own height map is its own height map (RGB = height).
      const Image height = !settings.brushFile.empty() && settings.heightBrushFile.empty()
                               ? brushImage
                               : styleTexture(settings.heightBrushFile, BuiltinTexture::OilHeight, "height_brush_file");
      checkAtlas(height, settings, settings.heightBrushFile, "height_brush_file");
      heightBrush = Texture2D::fromImage(height, TextureFormat::Rgba8);
    }
    if (style == PaintStyle::Pencil || style == PaintStyle::Charcoal) {
      const BuiltinTexture paperKind =
          style == PaintStyle::Pencil ? BuiltinTexture::PencilPaper : BuiltinTexture::CharcoalPaper;
      paper = Texture2D::fromImage(styleTexture(settings.paperFile, paperKind, "paper_file"), TextureFormat::Rgba8);
      glTextureParameteri(paper.id(), GL_TEXTURE_WRAP_S, GL_REPEAT);
      glTextureParameteri(paper.id(), GL_TEXTURE_WRAP_T, GL_REPEAT);
    }
  }

  bool hasPaper() const { return settings.style == PaintStyle::Pencil || settings.style == PaintStyle::Charcoal; }

  float pixelsPerUnit() const { return float(std::max(settings.canvasWidth, settings.canvasHeight)); }

  /// (repeats, difference step in canvas units, height scale) of the paper.
  glm::vec3 paperParams() const {
    const float texels = paper ? float(std::max(paper.width(), paper.height())) : 1.0f;
    return {float(settings.paperRepeats), float(settings.paperTexStep / (texels * settings.paperRepeats)),
            float(settings.paperHeightScale)};
  }

  glm::vec4 backgroundPremultiplied() const {
    const float a = float(settings.backgroundA);
    return {srgbToLinear(float(settings.backgroundR)) * a, srgbToLinear(float(settings.backgroundG)) * a,
            srgbToLinear(float(settings.backgroundB)) * a, a};
  }

  /// Makes the mapped vertex and index buffers hold at least `layout` (growing them by a quarter
  /// more than asked, so a shot's slowly growing stroke count reallocates rarely) and the VAO
  /// describe them. The previous paint() finished (glFinish + readback), so no draw still reads them.
  void reserveStrokeBuffers(const StrokeBatchLayout& layout) {
    const int stride = layout.floatsPerVertex * int(sizeof(float));
    const std::size_t vertexBytes = layout.vertexCount * std::size_t(stride);
    const std::size_t indexBytes = layout.indexCount * sizeof(std::uint32_t);
    bool rebuilt = false;
    if (!vertices || vertices.size() < vertexBytes) {
      vertices = gpu::Buffer::createMapped(vertexBytes + vertexBytes / 4);
      rebuilt = true;
    }
    if (!indices || indices.size() < indexBytes) {
      indices = gpu::Buffer::createMapped(indexBytes + indexBytes / 4);
      rebuilt = true;
    }
    if (!rebuilt && strokeVaoStride == stride) return;
    strokeVao = gpu::VertexArray::create();
    strokeVao.setFloatAttribute(0, vertices, 2, stride, 0);
    strokeVao.setFloatAttribute(1, vertices, 2, stride, 2 * sizeof(float));
    strokeVao.setFloatAttribute(2, vertices, 4, stride, 4 * sizeof(float));
    strokeVao.setFloatAttribute(3, vertices, 2, stride, 8 * sizeof(float));
    strokeVao.setFloatAttribute(4, vertices, 2, stride, 10 * sizeof(float));
    if (layout.floatsPerVertex == kPigmentVertexFloats)
      strokeVao.setFloatAttribute(5, vertices, 4, stride, 12 * sizeof(float));
    glVertexArrayElementBuffer(strokeVao.id(), indices.id());
    strokeVaoStride = stride;
  }

  void setBlending() {
    glEnable(GL_BLEND);
    glBlendEquation(GL_FUNC_ADD);
    glColorMaski(0, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glColorMaski(1, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glBlendFuncSeparatei(0, GL_ONE, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    switch (settings.style) {
      case PaintStyle::Oil:
        glBlendFuncSeparatei(1, GL_ONE, GL_ONE, GL_ONE, GL_ZERO);
        break;  // count += 1/256, top height
      case PaintStyle::Pencil: glColorMaski(1, GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE); break;
      case PaintStyle::Charcoal: glBlendFuncSeparatei(1, GL_ONE, GL_ONE, GL_ONE, GL_ONE); break;
      case PaintStyle::Transparent:
        glBlendFuncSeparatei(1, GL_ONE, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
        break;
    }
  }

  void drawStrokes(const StrokeBatchLayout& batch) {
    if (batch.vertexCount == 0) return;
    ShaderProgram& p = strokeProgram;
    const float m = pixelsPerUnit();
    setUsed(p, "uCanvasToNdc", glm::vec2(2.0f * m / float(settings.canvasWidth), 2.0f * m / float(settings.canvasHeight)));
    setSamplerUsed(p, "uBrush", 0);
    setSamplerUsed(p, "uBrushHeight", 1);
    setSamplerUsed(p, "uPaper", 2);
    setUsed(p, "uAtlas", glm::vec2(float(settings.brushVariants), float(settings.brushLevels)));
    setUsed(p, "uPixelsPerUnit", m);
    setUsed(p, "uPaper3", paperParams());
    setUsed(p, "uPencilFactor", float(settings.pencilFactor));
    setUsed(p, "uCharcoal",
          glm::vec3(float(settings.charcoalTooth), float(settings.charcoalSoftness), float(settings.charcoalSmudge)));
    setUsed(p, "uOpacity", float(settings.opacity));
    p.use();
    bindTexture(0, brush);
    bindTexture(1, heightBrush ? heightBrush : blank);
    bindTexture(2, paper ? paper : blank);
    setBlending();
    strokeVao.bind();
    glDrawElements(GL_TRIANGLES, GLsizei(batch.indexCount), GL_UNSIGNED_INT, nullptr);
    glDisable(GL_BLEND);
    glColorMaski(1, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  }

  void finish(const Texture2D* undercoat) {
    output.bind();
    ShaderProgram& p = finishProgram;
    const PaintSettings& s = settings;
    setUsed(p, "uRect", glm::vec4(-1.0f, -1.0f, 1.0f, 1.0f));
    setSamplerUsed(p, "uColor", 0);
    setSamplerUsed(p, "uAux", 1);
    setSamplerUsed(p, "uUndercoat", 2);
    setSamplerUsed(p, "uPaper", 3);
    setUsed(p, "uHasUndercoat", undercoat ? 1 : 0);
    setUsed(p, "uBackground", backgroundPremultiplied());
    setUsed(p, "uUndercoatOpacity", float(s.undercoatOpacity));
    setUsed(p, "uPaperOpacity", hasPaper() ? float(s.paperOpacity) : 0.0f);
    setUsed(p, "uCombine", glm::vec3(float(s.topFactor), float(s.additiveFactor), float(s.additiveLogFactor)));
    setUsed(p, "uTexStep", float(s.texStep));
    setUsed(p, "uHeightScale", float(s.heightScale));
    setUsed(p, "uReliefNeutral", s.reliefNeutral ? 1 : 0);
    setUsed(p, "uLight", glm::vec3(float(s.lx), float(s.ly), float(s.lz)));
    setUsed(p, "uVz", float(s.vz));
    setUsed(p, "uGlossiness", float(s.glossiness));
    setUsed(p, "uMaterial", glm::vec3(float(s.kd), float(s.ks), float(s.ka)));
    setUsed(p, "uIntensity", float(s.lightIntensity));
    setUsed(p, "uCanvasScale", float(s.canvasScale));
    const float m = pixelsPerUnit();
    setUsed(p, "uCanvasUnits", glm::vec2(float(s.canvasWidth) / m, float(s.canvasHeight) / m));
    setUsed(p, "uPaper3", paperParams());
    setUsed(p, "uDarkening", float(s.charcoalDarkening));
    p.use();
    bindTexture(0, strokeTarget.color(0));
    bindTexture(1, strokeTarget.color(1));
    bindTexture(2, undercoat ? *undercoat : blank);
    bindTexture(3, paper ? paper : blank);
    emptyVao.bind();
    drawQuad();
  }

  /// Transparent style: latent ground, strokes into the latents, decode into the output.
  void paintTransparent(const StrokeBatchLayout& batch, const std::optional<Image>& undercoat, const RunContext& ctx) {
    std::optional<Texture2D> under0, under1;
    if (undercoat) {
      auto [l0, l1] = latentImages(*undercoat, *pigments, ctx);
      under0 = Texture2D::fromImage(l0, TextureFormat::Rgba32F);
      under1 = Texture2D::fromImage(l1, TextureFormat::Rgba32F);
    }
    const glm::vec4 bg = backgroundPremultiplied();
    glm::vec4 bg0(0.0f), bg1(0.0f);
    if (bg.a > 0.0f) {
      const PigmentLatent z = pigments->encode(glm::vec3(bg) / bg.a);
      bg0 = glm::vec4(z.c[0], z.c[1], z.c[2], 1.0f) * bg.a;
      bg1 = glm::vec4(z.residual[0], z.residual[1], z.residual[2], 1.0f) * bg.a;
    }
    strokeTarget.bind();
    ShaderProgram& g = groundProgram;
    g.set("uRect", glm::vec4(-1.0f, -1.0f, 1.0f, 1.0f));
    g.setSampler("uUnder0", 0);
    g.setSampler("uUnder1", 1);
    g.set("uHasUndercoat", undercoat ? 1 : 0);
    g.set("uUndercoatOpacity", float(settings.undercoatOpacity));
    g.set("uBackground0", bg0);
    g.set("uBackground1", bg1);
    g.use();
    bindTexture(0, under0 ? *under0 : blank);
    bindTexture(1, under1 ? *under1 : blank);
    emptyVao.bind();
    glDisable(GL_BLEND);
    drawQuad();
    drawStrokes(batch);
    output.bind();
    ShaderProgram& d = decodeProgram;
    d.set("uRect", glm::vec4(-1.0f, -1.0f, 1.0f, 1.0f));
    d.setSampler("uLatent0", 0);
    d.setSampler("uLatent1", 1);
    d.use();
    bindTexture(0, strokeTarget.color(0));
    bindTexture(1, strokeTarget.color(1));
    emptyVao.bind();
    drawQuad();
  }

  Image paint(const std::vector<strokes::Stroke>& strokes, const Image* undercoat, const RunContext& ctx) {
    timings = {};
    ctx.cancel.check();
    auto start = Clock::now();
    ctx.report(0.0, "painting: strokes");
    const StrokeBatchLayout batch = planStrokeBatch(strokes, settings, ctx);
    double buildSeconds = secondsSince(start);
    start = Clock::now();
    reserveStrokeBuffers(batch);
    const double reserveSeconds = secondsSince(start);
    start = Clock::now();
    if (batch.vertexCount > 0)
      writeStrokeBatch(strokes, settings, pigments, batch, reinterpret_cast<float*>(vertices.mapped()),
                       reinterpret_cast<std::uint32_t*>(indices.mapped()), ctx);
    std::optional<Image> under;
    if (undercoat) under = linearPremultiplied(*undercoat, ctx);
    timings.build = buildSeconds + secondsSince(start);
    ctx.cancel.check();

    start = Clock::now();
    std::optional<Texture2D> underTexture;
    if (under && settings.style != PaintStyle::Transparent)
      underTexture = Texture2D::fromImage(*under, TextureFormat::Rgba32F);
    timings.upload = reserveSeconds + secondsSince(start);

    start = Clock::now();
    ctx.report(0.4, "painting: GL passes");
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    if (settings.style == PaintStyle::Transparent) {
      paintTransparent(batch, under, ctx);
    } else {
      strokeTarget.bind();
      glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
      glClear(GL_COLOR_BUFFER_BIT);
      drawStrokes(batch);
      finish(underTexture ? &*underTexture : nullptr);
    }
    glFinish();
    painted = true;
    timings.draw = secondsSince(start);
    gpu::checkGlError("painting strokes");

    start = Clock::now();
    Image image = output.read(0);
    timings.read = secondsSince(start);
    gpu::checkGlError("reading the painting back");
    ctx.report(1.0, "painting: done");
    return image;
  }
};

Painter::Painter(const PaintSettings& settings) : impl_(std::make_unique<Impl>(settings)) {}
Painter::~Painter() = default;
Painter::Painter(Painter&&) noexcept = default;
Painter& Painter::operator=(Painter&&) noexcept = default;

Image Painter::paint(const std::vector<strokes::Stroke>& strokes, const Image* undercoat, const RunContext& ctx) {
  return impl_->paint(strokes, undercoat, ctx);
}

Image Painter::strokeLayer() const {
  if (!impl_->painted) return {};
  Image layer = impl_->strokeTarget.read(0);
  gpu::checkGlError("reading the stroke layer back");
  return layer;
}

const PaintSettings& Painter::settings() const {
  return impl_->settings;
}
const PaintTimings& Painter::lastTimings() const {
  return impl_->timings;
}

Image unpremultiply(const Image& premultiplied) {
  PLUME_CHECK_OP(premultiplied.channels, ==, 4);
  Image out = premultiplied;
  for (std::size_t i = 0; i + 3 < out.pixels.size(); i += 4) {
    const float a = out.pixels[i + 3];
    for (int c = 0; c < 3; ++c)
      out.pixels[i + std::size_t(c)] = a > 0.0f ? std::min(1.0f, out.pixels[i + std::size_t(c)] / a) : 0.0f;
  }
  return out;
}

}  // namespace plume::paint
