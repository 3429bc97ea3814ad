// GL tier: the GLSL pigment decode (PigmentModel::glslDecode) computes what the CPU decode does.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include <glad/gl.h>

#include "gl_fixture.h"
#include "gpu/gl_objects.h"
#include "gpu/shader_program.h"
#include "paint/pigment.h"
#include "util/image.h"

namespace plume {

TEST_SUITE("gl") {
  TEST_CASE("GLSL pigmentDecode matches PigmentModel::decode to 1e-4") {
    test::glContext();
    const auto& model = paint::PigmentModel::standard();
    const std::string vertex =
        "#version 450 core\n"
        "void main() {\n"
        "  vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);\n"
        "  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);\n"
        "}\n";
    const std::string fragment = "#version 450 core\n" + model.glslDecode() +
                                 "uniform vec4 uC;\n"
                                 "uniform vec3 uR;\n"
                                 "layout(location = 0) out vec4 outColor;\n"
                                 "void main() { outColor = vec4(pigmentDecode(uC, uR), 1.0); }\n";
    gpu::ProgramDesc desc{.name = "pigment_decode_test",
                          .vertexFile = "pigment_decode_test.vert",
                          .fragmentFile = "pigment_decode_test.frag",
                          .uniforms = {{"uC", gpu::GlslType::Vec4}, {"uR", gpu::GlslType::Vec3}},
                          .attributes = {}};
    gpu::ShaderProgram program = gpu::ShaderProgram::fromSources(desc, vertex, fragment);
    gpu::Framebuffer fb = gpu::Framebuffer::create(1, 1, {gpu::TextureFormat::Rgba32F});
    gpu::VertexArray vao = gpu::VertexArray::create();
    const glm::vec3 colors[] = {{0, 0, 0},         {1, 1, 1},          {1, 0, 0},          {0, 1, 0},
                                {0, 0, 1},         {0.2f, 0.5f, 0.8f}, {0.9f, 0.7f, 0.1f}, {0.05f, 0.02f, 0.3f},
                                {0.5f, 0.5f, 0.5f}};
    for (const glm::vec3& x : colors) {
      paint::PigmentLatent z = model.encode(x);
      for (int twist = 0; twist < 2; ++twist) {
        if (twist == 1) z = paint::lerp(z, model.encode({0.1f, 0.6f, 0.3f}), 0.4f);  // a mixed latent
        fb.bind();
        program.set("uC", glm::vec4(z.c[0], z.c[1], z.c[2], z.c[3]));
        program.set("uR", glm::vec3(z.residual[0], z.residual[1], z.residual[2]));
        program.use();
        vao.bind();
        glDrawArrays(GL_TRIANGLES, 0, 3);
        gpu::checkGlError("drawing the pigment decode");
        const Image out = fb.read();
        const glm::vec3 cpu = model.decode(z);
        CAPTURE(x.r);
        CAPTURE(x.g);
        CAPTURE(x.b);
        for (int c = 0; c < 3; ++c) CHECK(std::abs(out.at(0, 0, c) - cpu[c]) < 1e-4f);
      }
    }
  }
}

}  // namespace plume
