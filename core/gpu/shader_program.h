#pragma once
/// Shader stages and linked programs, built from the embedded shaders/ files and checked
/// against a declared interface (ProgramDesc): every declared uniform and attribute must exist
/// in the linked program, every active one must be declared, and every declared uniform must be
/// set before the program is used for drawing. Interface mistakes therefore surface as an
/// InternalError naming the program, not as a silent black draw.
///
/// Like every GL object (gpu/gl_objects.h) these are move-only RAII owners and need the
/// creating share group's context current on the calling thread.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

namespace plume::gpu {

enum class ShaderStage { Vertex, Fragment, Compute };

/// GLSL types a uniform or attribute may be declared with.
enum class GlslType { Float, Int, Vec2, Vec3, Vec4, Mat4, Sampler2D };

/// Returns "vec4" etc.
std::string_view glslTypeName(GlslType type);

struct UniformDecl {
  std::string name;  ///< as in the GLSL source, e.g. "uColor"
  GlslType type = GlslType::Float;
};

struct AttributeDecl {
  std::string name;  ///< as in the GLSL source, e.g. "aPosition"
  int location = 0;  ///< the `layout(location = N)` the source gives it
  GlslType type = GlslType::Vec2;
};

/// The declared interface of a program: which embedded files make it and what it takes.
struct ProgramDesc {
  std::string name;          ///< for messages, e.g. "solid_color"
  std::string vertexFile;    ///< embedded file name in shaders/
  std::string fragmentFile;  ///< embedded file name in shaders/
  std::vector<UniformDecl> uniforms;
  std::vector<AttributeDecl> attributes;
};

/// One compiled shader stage.
class Shader {
 public:
  Shader() = default;
  ~Shader();
  Shader(Shader&& other) noexcept;
  Shader& operator=(Shader&& other) noexcept;
  Shader(const Shader&) = delete;
  Shader& operator=(const Shader&) = delete;

  /// Compiles `source`. Throws InternalError with `name` and the compiler's info log.
  static Shader compile(ShaderStage stage, std::string_view source, std::string_view name);

  std::uint32_t id() const { return id_; }
  explicit operator bool() const { return id_ != 0; }

 private:
  std::uint32_t id_ = 0;
};

/// A linked program with its declared interface and the uniform locations found at link time.
class ShaderProgram {
 public:
  ShaderProgram() = default;
  ~ShaderProgram();
  ShaderProgram(ShaderProgram&& other) noexcept;
  ShaderProgram& operator=(ShaderProgram&& other) noexcept;
  ShaderProgram(const ShaderProgram&) = delete;
  ShaderProgram& operator=(const ShaderProgram&) = delete;

  /// Compiles and links the files `desc` names from the embedded shaders, then checks the
  /// interface. Throws InternalError naming the program and file: missing file, compile or link
  /// error (with the info log), or an interface mismatch.
  static ShaderProgram fromEmbedded(const ProgramDesc& desc);
  /// As fromEmbedded, with the sources given directly (file names are used in messages only).
  static ShaderProgram fromSources(const ProgramDesc& desc, std::string_view vertexSource,
                                   std::string_view fragmentSource);

  /// Sets a declared uniform (no need to bind the program). Throws InternalError when `name`
  /// is not declared or has another type.
  void set(std::string_view name, float value);
  void set(std::string_view name, int value);
  void set(std::string_view name, const glm::vec2& value);
  void set(std::string_view name, const glm::vec3& value);
  void set(std::string_view name, const glm::vec4& value);
  void set(std::string_view name, const glm::mat4& value);
  /// Points a sampler uniform at texture unit `unit`.
  void setSampler(std::string_view name, int unit);

  /// Binds the program for drawing. Throws InternalError listing declared uniforms that were
  /// never set.
  void use() const;

  const ProgramDesc& desc() const { return desc_; }
  std::uint32_t id() const { return id_; }
  explicit operator bool() const { return id_ != 0; }

 private:
  struct Slot {
    int location = -1;
    bool assigned = false;
  };
  Slot& slot(std::string_view name, GlslType type);

  std::uint32_t id_ = 0;
  ProgramDesc desc_;
  std::vector<Slot> slots_;  ///< parallel to desc_.uniforms
};

}  // namespace plume::gpu
