#include "gpu/shader_program.h"

#include <algorithm>
#include <utility>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <glad/gl.h>
#include <glm/gtc/type_ptr.hpp>

#include "gpu/shader_sources.h"
#include "util/error.h"

namespace plume::gpu {
namespace {

GLenum glStage(ShaderStage stage) {
  switch (stage) {
    case ShaderStage::Vertex: return GL_VERTEX_SHADER;
    case ShaderStage::Fragment: return GL_FRAGMENT_SHADER;
    case ShaderStage::Compute: return GL_COMPUTE_SHADER;
  }
  return GL_VERTEX_SHADER;
}

GLenum glType(GlslType type) {
  switch (type) {
    case GlslType::Float: return GL_FLOAT;
    case GlslType::Int: return GL_INT;
    case GlslType::Vec2: return GL_FLOAT_VEC2;
    case GlslType::Vec3: return GL_FLOAT_VEC3;
    case GlslType::Vec4: return GL_FLOAT_VEC4;
    case GlslType::Mat4: return GL_FLOAT_MAT4;
    case GlslType::Sampler2D: return GL_SAMPLER_2D;
  }
  return GL_FLOAT;
}

std::string shaderLog(GLuint shader) {
  GLint length = 0;
  glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
  std::string log(std::size_t(std::max(length, 1)), '\0');
  glGetShaderInfoLog(shader, GLsizei(log.size()), nullptr, log.data());
  log.resize(log.find('\0') == std::string::npos ? log.size() : log.find('\0'));
  return log;
}

std::string programLog(GLuint program) {
  GLint length = 0;
  glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
  std::string log(std::size_t(std::max(length, 1)), '\0');
  glGetProgramInfoLog(program, GLsizei(log.size()), nullptr, log.data());
  log.resize(log.find('\0') == std::string::npos ? log.size() : log.find('\0'));
  return log;
}

std::string_view embeddedSource(const ProgramDesc& desc, const std::string& file) {
  std::string_view source = embedded::shaders::find(file);
  if (source.empty())
    throw InternalError(
        fmt::format("shader program '{}': no embedded shader file '{}' (is it in shaders/?)", desc.name, file));
  return source;
}

/// Active uniforms or attributes of a linked program: (name, GL type).
std::vector<std::pair<std::string, GLenum>> activeResources(GLuint program, bool attributes) {
  GLint count = 0, maxLength = 0;
  glGetProgramiv(program, attributes ? GL_ACTIVE_ATTRIBUTES : GL_ACTIVE_UNIFORMS, &count);
  glGetProgramiv(program, attributes ? GL_ACTIVE_ATTRIBUTE_MAX_LENGTH : GL_ACTIVE_UNIFORM_MAX_LENGTH, &maxLength);
  std::vector<std::pair<std::string, GLenum>> out;
  std::string name(std::size_t(std::max(maxLength, 1)), '\0');
  for (GLint i = 0; i < count; ++i) {
    GLsizei length = 0;
    GLint size = 0;
    GLenum type = 0;
    if (attributes)
      glGetActiveAttrib(program, GLuint(i), GLsizei(name.size()), &length, &size, &type, name.data());
    else
      glGetActiveUniform(program, GLuint(i), GLsizei(name.size()), &length, &size, &type, name.data());
    std::string n(name.data(), std::size_t(length));
    if (n.starts_with("gl_")) continue;
    out.emplace_back(std::move(n), type);
  }
  return out;
}

}  // namespace

std::string_view glslTypeName(GlslType type) {
  switch (type) {
    case GlslType::Float: return "float";
    case GlslType::Int: return "int";
    case GlslType::Vec2: return "vec2";
    case GlslType::Vec3: return "vec3";
    case GlslType::Vec4: return "vec4";
    case GlslType::Mat4: return "mat4";
    case GlslType::Sampler2D: return "sampler2D";
  }
  return "?";
}

// === Shader

Shader::~Shader() {
  if (id_) glDeleteShader(id_);
}

Shader::Shader(Shader&& other) noexcept : id_(std::exchange(other.id_, 0)) {}

Shader& Shader::operator=(Shader&& other) noexcept {
  if (this != &other) {
    if (id_) glDeleteShader(id_);
    id_ = std::exchange(other.id_, 0);
  }
  return *this;
}

Shader Shader::compile(ShaderStage stage, std::string_view source, std::string_view name) {
  Shader shader;
  shader.id_ = glCreateShader(glStage(stage));
  if (!shader.id_) throw InternalError(fmt::format("glCreateShader failed for '{}'", name));
  const GLchar* text = source.data();
  const GLint length = GLint(source.size());
  glShaderSource(shader.id_, 1, &text, &length);
  glCompileShader(shader.id_);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader.id_, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE)
    throw InternalError(fmt::format("shader '{}' failed to compile:\n{}", name, shaderLog(shader.id_)));
  return shader;
}

// === ShaderProgram

ShaderProgram::~ShaderProgram() {
  if (id_) glDeleteProgram(id_);
}

ShaderProgram::ShaderProgram(ShaderProgram&& other) noexcept
    : id_(std::exchange(other.id_, 0)),
      desc_(std::exchange(other.desc_, {})),
      slots_(std::exchange(other.slots_, {})) {}

ShaderProgram& ShaderProgram::operator=(ShaderProgram&& other) noexcept {
  if (this != &other) {
    if (id_) glDeleteProgram(id_);
    id_ = std::exchange(other.id_, 0);
    desc_ = std::exchange(other.desc_, {});
    slots_ = std::exchange(other.slots_, {});
  }
  return *this;
}

ShaderProgram ShaderProgram::fromEmbedded(const ProgramDesc& desc) {
  return fromSources(desc, embeddedSource(desc, desc.vertexFile), embeddedSource(desc, desc.fragmentFile));
}

ShaderProgram ShaderProgram::fromSources(const ProgramDesc& desc, std::string_view vertexSource,
                                         std::string_view fragmentSource) {
  Shader vs = Shader::compile(ShaderStage::Vertex, vertexSource, desc.vertexFile);
  Shader fs = Shader::compile(ShaderStage::Fragment, fragmentSource, desc.fragmentFile);

  ShaderProgram program;
  program.desc_ = desc;
  program.id_ = glCreateProgram();
  if (!program.id_) throw InternalError(fmt::format("glCreateProgram failed for '{}'", desc.name));
  glAttachShader(program.id_, vs.id());
  glAttachShader(program.id_, fs.id());
  glLinkProgram(program.id_);
  glDetachShader(program.id_, vs.id());
  glDetachShader(program.id_, fs.id());
  GLint ok = GL_FALSE;
  glGetProgramiv(program.id_, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE)
    throw InternalError(fmt::format("shader program '{}' ({} + {}) failed to link:\n{}", desc.name, desc.vertexFile,
                                    desc.fragmentFile, programLog(program.id_)));

  const auto where = fmt::format("shader program '{}' ({} + {})", desc.name, desc.vertexFile, desc.fragmentFile);
  // (The names are copied out of the bindings: clang 14 does not capture structured bindings.)
  for (const auto& [activeName, type] : activeResources(program.id_, false)) {
    const std::string& name = activeName;
    auto it = std::find_if(desc.uniforms.begin(), desc.uniforms.end(), [&](const auto& u) { return u.name == name; });
    if (it == desc.uniforms.end())
      throw InternalError(fmt::format("{}: active uniform '{}' is not declared in its ProgramDesc", where, name));
    if (glType(it->type) != type)
      throw InternalError(fmt::format("{}: uniform '{}' is declared {} but has another type in GLSL", where, name,
                                      glslTypeName(it->type)));
  }
  for (const UniformDecl& u : desc.uniforms) {
    const GLint location = glGetUniformLocation(program.id_, u.name.c_str());
    if (location < 0)
      throw InternalError(
          fmt::format("{}: declared uniform '{}' is not an active uniform (missing or unused)", where, u.name));
    program.slots_.push_back({location, false});
  }
  for (const auto& [activeName, type] : activeResources(program.id_, true)) {
    const std::string& name = activeName;
    auto it =
        std::find_if(desc.attributes.begin(), desc.attributes.end(), [&](const auto& a) { return a.name == name; });
    if (it == desc.attributes.end())
      throw InternalError(fmt::format("{}: active attribute '{}' is not declared in its ProgramDesc", where, name));
    if (glType(it->type) != type)
      throw InternalError(fmt::format("{}: attribute '{}' is declared {} but has another type in GLSL", where, name,
                                      glslTypeName(it->type)));
  }
  for (const AttributeDecl& a : desc.attributes) {
    const GLint location = glGetAttribLocation(program.id_, a.name.c_str());
    if (location != a.location)
      throw InternalError(fmt::format("{}: attribute '{}' is declared at location {} but GLSL has {}", where, a.name,
                                      a.location, location));
  }
  return program;
}

ShaderProgram::Slot& ShaderProgram::slot(std::string_view name, GlslType type) {
  PLUME_CHECK(id_ != 0);
  for (std::size_t i = 0; i < desc_.uniforms.size(); ++i) {
    if (desc_.uniforms[i].name != name) continue;
    if (desc_.uniforms[i].type != type)
      throw InternalError(fmt::format("shader program '{}': uniform '{}' is {}, set as {}", desc_.name, name,
                                      glslTypeName(desc_.uniforms[i].type), glslTypeName(type)));
    slots_[i].assigned = true;
    return slots_[i];
  }
  throw InternalError(fmt::format("shader program '{}' declares no uniform '{}'", desc_.name, name));
}

void ShaderProgram::set(std::string_view name, float value) {
  glProgramUniform1f(id_, slot(name, GlslType::Float).location, value);
}

void ShaderProgram::set(std::string_view name, int value) {
  glProgramUniform1i(id_, slot(name, GlslType::Int).location, value);
}

void ShaderProgram::set(std::string_view name, const glm::vec2& value) {
  glProgramUniform2fv(id_, slot(name, GlslType::Vec2).location, 1, glm::value_ptr(value));
}

void ShaderProgram::set(std::string_view name, const glm::vec3& value) {
  glProgramUniform3fv(id_, slot(name, GlslType::Vec3).location, 1, glm::value_ptr(value));
}

void ShaderProgram::set(std::string_view name, const glm::vec4& value) {
  glProgramUniform4fv(id_, slot(name, GlslType::Vec4).location, 1, glm::value_ptr(value));
}

void ShaderProgram::set(std::string_view name, const glm::mat4& value) {
  glProgramUniformMatrix4fv(id_, slot(name, GlslType::Mat4).location, 1, GL_FALSE, glm::value_ptr(value));
}

void ShaderProgram::setSampler(std::string_view name, int unit) {
  glProgramUniform1i(id_, slot(name, GlslType::Sampler2D).location, unit);
}

void ShaderProgram::use() const {
  PLUME_CHECK(id_ != 0);
  std::vector<std::string_view> unset;
  for (std::size_t i = 0; i < slots_.size(); ++i)
    if (!slots_[i].assigned) unset.push_back(desc_.uniforms[i].name);
  if (!unset.empty())
    throw InternalError(
        fmt::format("shader program '{}' used before setting uniform(s) {}", desc_.name, fmt::join(unset, ", ")));
  glUseProgram(id_);
}

}  // namespace plume::gpu
