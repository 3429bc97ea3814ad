// GL tier: RAII objects, embedded shader programs and readback under the headless context.
// Every drawing test checks exact 8-bit values in known regions and that GL raised no error.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <string>

#include <glad/gl.h>

#include "gl_fixture.h"
#include "gpu/gl_objects.h"
#include "gpu/programs.h"
#include "gpu/shader_program.h"
#include "gpu/shader_sources.h"

namespace plume {
namespace {

using gpu::Framebuffer;
using gpu::ShaderProgram;
using gpu::TextureFormat;

int byteAt(const Image& image, int x, int y, int c) {
  return int(std::lround(image.at(x, y, c) * 255.0f));
}

/// Checks that pixel (x, y) holds `rgba` exactly (as 8-bit values).
void checkPixel(const Image& image, int x, int y, std::array<int, 4> rgba) {
  CAPTURE(x);
  CAPTURE(y);
  for (int c = 0; c < 4; ++c) {
    CAPTURE(c);
    CHECK(byteAt(image, x, y, c) == rgba[std::size_t(c)]);
  }
}

glm::vec4 bytesToColor(std::array<int, 4> rgba) {
  return glm::vec4(float(rgba[0]), float(rgba[1]), float(rgba[2]), float(rgba[3])) / 255.0f;
}

/// An empty vertex array: core profiles need one bound to draw even without attributes.
struct BoundEmptyVertexArray {
  gpu::VertexArray vao = gpu::VertexArray::create();
  BoundEmptyVertexArray() { vao.bind(); }
};

}  // namespace

TEST_SUITE("gl") {
  TEST_CASE("the headless context offers OpenGL 4.5 core") {
    gpu::Context& ctx = test::glContext();
    const std::string description = ctx.describe();
    MESSAGE(description);
    CHECK(description.find("OSMesa") != std::string::npos);
    CHECK(description.find("OpenGL") != std::string::npos);
    GLint major = 0, minor = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    CHECK(major * 10 + minor >= 45);
    gpu::checkGlError("querying the version");
  }

  TEST_CASE("a solid rectangle covers exactly its quarter of the framebuffer, top row first") {
    test::glContext();
    constexpr std::array<int, 4> kClear{0, 0, 255, 255};
    constexpr std::array<int, 4> kFill{255, 128, 0, 255};
    Framebuffer fb = Framebuffer::create(8, 4, {TextureFormat::Rgba8});
    fb.bind();
    const glm::vec4 clear = bytesToColor(kClear);
    glClearColor(clear.r, clear.g, clear.b, clear.a);
    glClear(GL_COLOR_BUFFER_BIT);

    ShaderProgram program = ShaderProgram::fromEmbedded(gpu::programs::solidRect());
    program.set("uRect", glm::vec4(-1.0f, 0.0f, 0.0f, 1.0f));  // left half, upper half in NDC
    program.set("uColor", bytesToColor(kFill));
    program.use();
    BoundEmptyVertexArray vao;
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    gpu::checkGlError("drawing the solid rectangle");

    const Image image = fb.read();
    gpu::checkGlError("reading the framebuffer back");
    REQUIRE(image.width == 8);
    REQUIRE(image.height == 4);
    REQUIRE(image.channels == 4);
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 8; ++x) checkPixel(image, x, y, x < 4 && y < 2 ? kFill : kClear);
  }

  TEST_CASE("triangles from a vertex buffer fill the right half") {
    test::glContext();
    constexpr std::array<int, 4> kClear{10, 20, 30, 255};
    constexpr std::array<int, 4> kFill{0, 255, 64, 255};
    Framebuffer fb = Framebuffer::create(6, 6, {TextureFormat::Rgba8});
    fb.bind();
    const glm::vec4 clear = bytesToColor(kClear);
    glClearColor(clear.r, clear.g, clear.b, clear.a);
    glClear(GL_COLOR_BUFFER_BIT);

    const std::array<float, 12> quad{0, -1, 1, -1, 1, 1, 0, -1, 1, 1, 0, 1};
    gpu::Buffer buffer = gpu::Buffer::create(std::as_bytes(std::span(quad)));
    CHECK(buffer.size() == sizeof(quad));
    gpu::VertexArray vao = gpu::VertexArray::create();
    vao.setFloatAttribute(0, buffer, 2, 2 * sizeof(float));
    vao.bind();
    ShaderProgram program = ShaderProgram::fromEmbedded(gpu::programs::flat2d());
    program.set("uColor", bytesToColor(kFill));
    program.use();
    glDrawArrays(GL_TRIANGLES, 0, 6);
    gpu::checkGlError("drawing from a vertex buffer");

    const Image image = fb.read();
    for (int y = 0; y < 6; ++y)
      for (int x = 0; x < 6; ++x) checkPixel(image, x, y, x >= 3 ? kFill : kClear);
    gpu::checkGlError("reading back");
  }

  TEST_CASE("an image survives upload, a textured draw and readback unchanged and upright") {
    test::glContext();
    Image source(5, 3, 4);
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 5; ++x) {
        source.at(x, y, 0) = float(40 * x) / 255.0f;
        source.at(x, y, 1) = float(100 * y) / 255.0f;
        source.at(x, y, 2) = float(17 * (x + 5 * y)) / 255.0f;
        source.at(x, y, 3) = 1.0f;
      }
    gpu::Texture2D texture = gpu::Texture2D::fromImage(source, TextureFormat::Rgba8);
    Framebuffer fb = Framebuffer::create(5, 3, {TextureFormat::Rgba8});
    fb.bind();
    glClearColor(0, 0, 0, 0);
    glClear(GL_COLOR_BUFFER_BIT);
    ShaderProgram program = ShaderProgram::fromEmbedded(gpu::programs::texturedRect());
    program.set("uRect", glm::vec4(-1, -1, 1, 1));
    program.setSampler("uTexture", 0);
    program.use();
    glBindTextureUnit(0, texture.id());
    BoundEmptyVertexArray vao;
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    gpu::checkGlError("drawing the texture");

    const Image image = fb.read();
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 5; ++x) checkPixel(image, x, y, {40 * x, 100 * y, 17 * (x + 5 * y), 255});
    gpu::checkGlError("reading back");
  }

  TEST_CASE("a framebuffer with an RGBA8 and an RGBA32F attachment keeps both") {
    test::glContext();
    Framebuffer fb = Framebuffer::create(3, 2, {TextureFormat::Rgba8, TextureFormat::Rgba32F});
    REQUIRE(fb.colorCount() == 2);
    CHECK(fb.color(1).format() == TextureFormat::Rgba32F);
    const std::array<float, 4> low{64 / 255.0f, 0, 1, 1};
    const std::array<float, 4> wide{0.125f, -2.5f, 1000.0f, 0.3f};
    glClearNamedFramebufferfv(fb.id(), GL_COLOR, 0, low.data());
    glClearNamedFramebufferfv(fb.id(), GL_COLOR, 1, wide.data());
    gpu::checkGlError("clearing both attachments");

    const Image a = fb.read(0);
    const Image b = fb.read(1);
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 3; ++x) {
        checkPixel(a, x, y, {64, 0, 255, 255});
        for (int c = 0; c < 4; ++c) CHECK(b.at(x, y, c) == wide[std::size_t(c)]);
      }
    gpu::checkGlError("reading both attachments");
  }

  TEST_CASE("the default framebuffer reads back like an FBO") {
    test::glContext();
    gpu::bindDefaultFramebuffer(16, 16);
    glClearColor(0.0f, 1.0f, 0.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glEnable(GL_SCISSOR_TEST);
    glScissor(0, 12, 4, 4);  // GL's bottom-up rows 12..15 are the Image's top rows 0..3
    glClearColor(1.0f, 0.0f, 0.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glDisable(GL_SCISSOR_TEST);
    const Image image = gpu::readPixels(0, 0, 16, 16);
    gpu::checkGlError("reading the default framebuffer");
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x)
        checkPixel(image, x, y,
                   x < 4 && y < 4 ? std::array<int, 4>{255, 0, 0, 255} : std::array<int, 4>{0, 255, 0, 255});
  }

  TEST_CASE("GL handles are move-only owners; the moved-from handle is empty and nothing is deleted twice") {
    test::glContext();
    SUBCASE("texture") {
      gpu::Texture2D a = gpu::Texture2D::create(4, 4, TextureFormat::Rgba32F);
      const GLuint id = a.id();
      REQUIRE(id != 0);
      gpu::Texture2D b = std::move(a);
      CHECK(a.id() == 0);
      CHECK(!a);
      CHECK(b.id() == id);
      CHECK(b.width() == 4);
      gpu::Texture2D c;
      c = std::move(b);
      CHECK(b.id() == 0);
      CHECK(glIsTexture(id) == GL_TRUE);
      c = gpu::Texture2D();
      CHECK(glIsTexture(id) == GL_FALSE);
    }
    SUBCASE("buffer") {
      const std::array<float, 3> data{1, 2, 3};
      gpu::Buffer a = gpu::Buffer::create(std::as_bytes(std::span(data)));
      const GLuint id = a.id();
      gpu::Buffer b(std::move(a));
      CHECK(a.id() == 0);
      CHECK(a.size() == 0);
      CHECK(b.id() == id);
      { gpu::Buffer sink = std::move(b); }
      CHECK(glIsBuffer(id) == GL_FALSE);
    }
    SUBCASE("framebuffer and its attachments") {
      Framebuffer a = Framebuffer::create(2, 2, {TextureFormat::Rgba8});
      const GLuint id = a.id();
      const GLuint texture = a.color(0).id();
      Framebuffer b = std::move(a);
      CHECK(a.id() == 0);
      CHECK(a.colorCount() == 0);
      CHECK(b.id() == id);
      b = Framebuffer();
      CHECK(glIsFramebuffer(id) == GL_FALSE);
      CHECK(glIsTexture(texture) == GL_FALSE);
    }
    SUBCASE("vertex array") {
      gpu::VertexArray a = gpu::VertexArray::create();
      const GLuint id = a.id();
      gpu::VertexArray b = std::move(a);
      CHECK(a.id() == 0);
      b = gpu::VertexArray();
      CHECK(glIsVertexArray(id) == GL_FALSE);
    }
    SUBCASE("shader program") {
      ShaderProgram a = ShaderProgram::fromEmbedded(gpu::programs::solidRect());
      const GLuint id = a.id();
      ShaderProgram b = std::move(a);
      CHECK(a.id() == 0);
      CHECK(b.desc().name == "solid_rect");
      b = ShaderProgram();
      CHECK(glIsProgram(id) == GL_FALSE);
    }
    SUBCASE("fence") {
      gpu::Fence a = gpu::Fence::insert();
      CHECK(a.wait(1'000'000'000));
      gpu::Fence b = std::move(a);
      CHECK(!a);
      CHECK(b.signalled());
    }
    gpu::checkGlError("moving handles");
  }

  TEST_CASE("shader programs report errors with the shader's name, the info log and the interface") {
    test::glContext();
    const gpu::ProgramDesc& solid = gpu::programs::solidRect();
    SUBCASE("a compile error names the file") {
      const std::string broken = "#version 450 core\nout vec4 c;\nvoid main() { c = vec4(undeclared); }\n";
      try {
        ShaderProgram::fromSources(solid, embedded::shaders::find(solid.vertexFile), broken);
        FAIL("expected a compile error");
      } catch (const InternalError& e) {
        const std::string what = e.what();
        CHECK(what.find("solid_color.frag.glsl") != std::string::npos);
        CHECK(what.find("undeclared") != std::string::npos);
      }
    }
    SUBCASE("an undeclared active uniform is refused") {
      gpu::ProgramDesc desc = solid;
      desc.uniforms.pop_back();
      CHECK_THROWS_WITH_AS(ShaderProgram::fromEmbedded(desc), doctest::Contains("uColor"), InternalError);
    }
    SUBCASE("a declared uniform the shader lacks is refused") {
      gpu::ProgramDesc desc = solid;
      desc.uniforms.push_back({"uMissing", gpu::GlslType::Float});
      CHECK_THROWS_WITH_AS(ShaderProgram::fromEmbedded(desc), doctest::Contains("uMissing"), InternalError);
    }
    SUBCASE("a wrong attribute location is refused") {
      gpu::ProgramDesc desc = gpu::programs::flat2d();
      desc.attributes[0].location = 3;
      CHECK_THROWS_WITH_AS(ShaderProgram::fromEmbedded(desc), doctest::Contains("aPosition"), InternalError);
    }
    SUBCASE("a missing embedded file is named") {
      gpu::ProgramDesc desc = solid;
      desc.fragmentFile = "no_such.frag.glsl";
      CHECK_THROWS_WITH_AS(ShaderProgram::fromEmbedded(desc), doctest::Contains("no_such.frag.glsl"), InternalError);
    }
    SUBCASE("drawing before every uniform is set is refused") {
      ShaderProgram program = ShaderProgram::fromEmbedded(solid);
      program.set("uRect", glm::vec4(-1, -1, 1, 1));
      CHECK_THROWS_WITH_AS(program.use(), doctest::Contains("uColor"), InternalError);
      CHECK_THROWS_WITH_AS(program.set("uColor", 1.0f), doctest::Contains("vec4"), InternalError);
      CHECK_THROWS_AS(program.set("uNope", 1.0f), InternalError);
    }
    gpu::checkGlError("building programs");
  }
}

}  // namespace plume
