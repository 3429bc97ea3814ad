#include "gpu/gl_objects.h"

#include <algorithm>
#include <atomic>
#include <utility>

#include <fmt/format.h>
#include <glad/gl.h>

#include "util/error.h"

namespace plume::gpu {
namespace {

std::atomic<std::uint64_t> gTextureWrites{0};
void noteTextureWrite() { gTextureWrites.fetch_add(1, std::memory_order_relaxed); }

GLenum internalFormat(TextureFormat format) {
  switch (format) {
    case TextureFormat::Rgba8: return GL_RGBA8;
    case TextureFormat::Rgba16F: return GL_RGBA16F;
    case TextureFormat::Rgba32F: return GL_RGBA32F;
    case TextureFormat::R32F: return GL_R32F;
  }
  return GL_RGBA8;
}

}  // namespace

std::uint64_t textureWriteSerial() { return gTextureWrites.load(std::memory_order_relaxed); }

int channelCount(TextureFormat format) {
  return format == TextureFormat::R32F ? 1 : 4;
}

// === Buffer

Buffer::~Buffer() {
  if (id_) glDeleteBuffers(1, &id_);
}

Buffer::Buffer(Buffer&& other) noexcept
    : id_(std::exchange(other.id_, 0)), size_(std::exchange(other.size_, 0)), mapped_(std::exchange(other.mapped_, nullptr)) {}

Buffer& Buffer::operator=(Buffer&& other) noexcept {
  if (this != &other) {
    if (id_) glDeleteBuffers(1, &id_);  // deleting a buffer unmaps it
    id_ = std::exchange(other.id_, 0);
    size_ = std::exchange(other.size_, 0);
    mapped_ = std::exchange(other.mapped_, nullptr);
  }
  return *this;
}

Buffer Buffer::createMapped(std::size_t bytes) {
  Buffer buffer;
  glCreateBuffers(1, &buffer.id_);
  if (!buffer.id_) throw InternalError("glCreateBuffers returned no buffer");
  const GLbitfield flags = GL_MAP_WRITE_BIT | GL_MAP_PERSISTENT_BIT | GL_MAP_COHERENT_BIT;
  glNamedBufferStorage(buffer.id_, GLsizeiptr(std::max<std::size_t>(bytes, 1)), nullptr, flags);
  buffer.size_ = bytes;
  buffer.mapped_ = static_cast<std::byte*>(glMapNamedBufferRange(buffer.id_, 0, GLsizeiptr(std::max<std::size_t>(bytes, 1)), flags));
  if (!buffer.mapped_) throw InternalError(fmt::format("mapping a {}-byte buffer failed (GL error 0x{:x})", bytes, glGetError()));
  return buffer;
}

Buffer Buffer::create(std::span<const std::byte> bytes) {
  Buffer buffer;
  glCreateBuffers(1, &buffer.id_);
  if (!buffer.id_) throw InternalError("glCreateBuffers returned no buffer");
  buffer.upload(bytes);
  return buffer;
}

void Buffer::upload(std::span<const std::byte> bytes) {
  PLUME_CHECK(id_ != 0);
  PLUME_CHECK(mapped_ == nullptr);  // immutable storage
  glNamedBufferData(id_, GLsizeiptr(bytes.size()), bytes.data(), GL_DYNAMIC_DRAW);
  size_ = bytes.size();
}

// === Texture2D

Texture2D::~Texture2D() {
  if (id_) glDeleteTextures(1, &id_);
}

Texture2D::Texture2D(Texture2D&& other) noexcept
    : id_(std::exchange(other.id_, 0)),
      width_(std::exchange(other.width_, 0)),
      height_(std::exchange(other.height_, 0)),
      format_(other.format_) {}

Texture2D& Texture2D::operator=(Texture2D&& other) noexcept {
  if (this != &other) {
    if (id_) glDeleteTextures(1, &id_);
    id_ = std::exchange(other.id_, 0);
    width_ = std::exchange(other.width_, 0);
    height_ = std::exchange(other.height_, 0);
    format_ = other.format_;
  }
  return *this;
}

Texture2D Texture2D::create(int width, int height, TextureFormat format) {
  if (width <= 0 || height <= 0)
    throw InternalError(fmt::format("texture size must be positive, got {}x{}", width, height));
  Texture2D tex;
  glCreateTextures(GL_TEXTURE_2D, 1, &tex.id_);
  if (!tex.id_) throw InternalError("glCreateTextures returned no texture");
  tex.width_ = width;
  tex.height_ = height;
  tex.format_ = format;
  glTextureStorage2D(tex.id_, 1, internalFormat(format), width, height);
  noteTextureWrite();
  glTextureParameteri(tex.id_, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTextureParameteri(tex.id_, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTextureParameteri(tex.id_, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(tex.id_, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  return tex;
}

Texture2D Texture2D::fromImage(const Image& image, TextureFormat format) {
  Texture2D tex = create(image.width, image.height, format);
  tex.upload(image);
  return tex;
}

void Texture2D::uploadRgba8(const std::uint8_t* rgba, int x, int y, int w, int h) {
  PLUME_CHECK(id_ != 0);
  if (x < 0 || y < 0 || w < 0 || h < 0 || x + w > width_ || y + h > height_)
    throw InternalError(fmt::format("texture upload of {}x{} at ({}, {}) leaves the {}x{} texture", w, h, x, y, width_,
                                    height_));
  if (w == 0 || h == 0) return;
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTextureSubImage2D(id_, 0, x, y, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
  noteTextureWrite();
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
}

void Texture2D::upload(const Image& image) {
  PLUME_CHECK(id_ != 0);
  if (image.width != width_ || image.height != height_)
    throw InternalError(fmt::format("texture upload of a {}x{} image into a {}x{} texture", image.width, image.height,
                                    width_, height_));
  if (image.channels != 1 && image.channels != 3 && image.channels != 4)
    throw InternalError(fmt::format("texture upload needs 1, 3 or 4 channels, got {}", image.channels));
  const int out = channelCount(format_);
  const std::size_t texels = std::size_t(width_) * height_;
  std::vector<float> data(texels * out);
  for (std::size_t i = 0; i < texels; ++i) {
    const float* src = &image.pixels[i * image.channels];
    float* dst = &data[i * out];
    if (out == 1) {
      dst[0] = src[0];
    } else if (image.channels == 1) {
      dst[0] = dst[1] = dst[2] = src[0];
      dst[3] = 1.0f;
    } else {
      dst[0] = src[0];
      dst[1] = src[1];
      dst[2] = src[2];
      dst[3] = image.channels == 4 ? src[3] : 1.0f;
    }
  }
  if (format_ == TextureFormat::Rgba8)
    for (float& v : data) v = std::clamp(v, 0.0f, 1.0f);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTextureSubImage2D(id_, 0, 0, 0, width_, height_, out == 1 ? GL_RED : GL_RGBA, GL_FLOAT, data.data());
  noteTextureWrite();
}

// === Framebuffer

Framebuffer::~Framebuffer() {
  if (id_) glDeleteFramebuffers(1, &id_);
}

Framebuffer::Framebuffer(Framebuffer&& other) noexcept
    : id_(std::exchange(other.id_, 0)),
      width_(std::exchange(other.width_, 0)),
      height_(std::exchange(other.height_, 0)),
      colors_(std::exchange(other.colors_, {})) {}

Framebuffer& Framebuffer::operator=(Framebuffer&& other) noexcept {
  if (this != &other) {
    if (id_) glDeleteFramebuffers(1, &id_);
    id_ = std::exchange(other.id_, 0);
    width_ = std::exchange(other.width_, 0);
    height_ = std::exchange(other.height_, 0);
    colors_ = std::exchange(other.colors_, {});
  }
  return *this;
}

Framebuffer Framebuffer::create(int width, int height, std::vector<TextureFormat> formats) {
  if (formats.empty()) throw InternalError("a framebuffer needs at least one colour attachment");
  GLint maxAttachments = 0;
  glGetIntegerv(GL_MAX_COLOR_ATTACHMENTS, &maxAttachments);
  if (int(formats.size()) > maxAttachments)
    throw InternalError(
        fmt::format("{} colour attachments requested, the driver allows {}", formats.size(), maxAttachments));
  Framebuffer fb;
  glCreateFramebuffers(1, &fb.id_);
  if (!fb.id_) throw InternalError("glCreateFramebuffers returned no framebuffer");
  fb.width_ = width;
  fb.height_ = height;
  std::vector<GLenum> drawBuffers;
  for (std::size_t i = 0; i < formats.size(); ++i) {
    fb.colors_.push_back(Texture2D::create(width, height, formats[i]));
    glNamedFramebufferTexture(fb.id_, GLenum(GL_COLOR_ATTACHMENT0 + i), fb.colors_.back().id(), 0);
    drawBuffers.push_back(GLenum(GL_COLOR_ATTACHMENT0 + i));
  }
  glNamedFramebufferDrawBuffers(fb.id_, GLsizei(drawBuffers.size()), drawBuffers.data());
  const GLenum status = glCheckNamedFramebufferStatus(fb.id_, GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    throw InternalError(fmt::format("framebuffer {}x{} with {} attachments is incomplete (status 0x{:x})", width,
                                    height, formats.size(), status));
  return fb;
}

void Framebuffer::bind() const {
  PLUME_CHECK(id_ != 0);
  glBindFramebuffer(GL_FRAMEBUFFER, id_);
  glViewport(0, 0, width_, height_);
  noteTextureWrite();
}

Image Framebuffer::read(int index) const {
  PLUME_CHECK(id_ != 0);
  PLUME_CHECK_OP(index, <, colorCount());
  return readPixels(id_, index, width_, height_);
}

void bindDefaultFramebuffer(int width, int height) {
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glViewport(0, 0, width, height);
}

Image readPixels(std::uint32_t framebuffer, int attachment, int width, int height) {
  Image image(width, height, 4);
  if (width <= 0 || height <= 0) return image;
  std::vector<float> rows(std::size_t(width) * height * 4);
  GLint previous = 0;
  glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &previous);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer);
  if (framebuffer == 0) {
    GLboolean doubleBuffered = GL_FALSE;
    glGetBooleanv(GL_DOUBLEBUFFER, &doubleBuffered);
    glReadBuffer(doubleBuffered ? GL_BACK : GL_FRONT);
  } else {
    glReadBuffer(GLenum(GL_COLOR_ATTACHMENT0 + attachment));
  }
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_FLOAT, rows.data());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, GLuint(previous));
  const std::size_t rowFloats = std::size_t(width) * 4;
  for (int y = 0; y < height; ++y)
    std::copy_n(&rows[std::size_t(height - 1 - y) * rowFloats], rowFloats, &image.pixels[y * rowFloats]);
  return image;
}

// === VertexArray

VertexArray::~VertexArray() {
  if (id_) glDeleteVertexArrays(1, &id_);
}

VertexArray::VertexArray(VertexArray&& other) noexcept : id_(std::exchange(other.id_, 0)) {}

VertexArray& VertexArray::operator=(VertexArray&& other) noexcept {
  if (this != &other) {
    if (id_) glDeleteVertexArrays(1, &id_);
    id_ = std::exchange(other.id_, 0);
  }
  return *this;
}

VertexArray VertexArray::create() {
  VertexArray vao;
  glCreateVertexArrays(1, &vao.id_);
  if (!vao.id_) throw InternalError("glCreateVertexArrays returned no vertex array");
  return vao;
}

void VertexArray::setFloatAttribute(int location, const Buffer& buffer, int components, int stride,
                                    std::size_t offset) {
  PLUME_CHECK(id_ != 0);
  PLUME_CHECK(bool(buffer));
  const GLuint binding = GLuint(location);
  glVertexArrayVertexBuffer(id_, binding, buffer.id(), GLintptr(offset), stride);
  glVertexArrayAttribFormat(id_, GLuint(location), components, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribBinding(id_, GLuint(location), binding);
  glEnableVertexArrayAttrib(id_, GLuint(location));
}

void VertexArray::bind() const {
  PLUME_CHECK(id_ != 0);
  glBindVertexArray(id_);
}

// === Fence

Fence::~Fence() {
  if (sync_) glDeleteSync(static_cast<GLsync>(sync_));
}

Fence::Fence(Fence&& other) noexcept : sync_(std::exchange(other.sync_, nullptr)) {}

Fence& Fence::operator=(Fence&& other) noexcept {
  if (this != &other) {
    if (sync_) glDeleteSync(static_cast<GLsync>(sync_));
    sync_ = std::exchange(other.sync_, nullptr);
  }
  return *this;
}

Fence Fence::insert() {
  Fence fence;
  fence.sync_ = glFenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0);
  if (!fence.sync_) throw InternalError("glFenceSync returned no sync object");
  glFlush();
  return fence;
}

bool Fence::signalled() const {
  return wait(0);
}

bool Fence::wait(std::uint64_t timeoutNs) const {
  PLUME_CHECK(sync_ != nullptr);
  const GLenum r = glClientWaitSync(static_cast<GLsync>(sync_), 0, timeoutNs);
  return r == GL_ALREADY_SIGNALED || r == GL_CONDITION_SATISFIED;
}

}  // namespace plume::gpu
