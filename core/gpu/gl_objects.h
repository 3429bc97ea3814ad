#pragma once
/// RAII owners of OpenGL objects: buffers, 2D textures, framebuffers, vertex arrays and fence
/// syncs. Each class is move-only; a moved-from object is empty (id() == 0) and its destructor
/// does nothing. Creating, using and destroying an object needs a current context of the share
/// group that made it, on the calling thread (see gpu/context.h); core never makes one current.
///
/// Image orientation: texture row 0 (t = 0) holds an Image's row 0, its *top* row, which is what
/// Dear ImGui expects when it draws a texture; readPixels() flips GL's bottom-up framebuffer rows
/// so the returned Image is top row first, like every Image in Plume.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "util/image.h"

namespace plume::gpu {

/// Texel formats Plume allocates.
enum class TextureFormat {
  Rgba8,    ///< 8-bit unsigned normalised RGBA (display images, brush textures)
  Rgba16F,  ///< 16-bit (half) float RGBA: 11-bit significand, integers exact up to 2048 (paint targets)
  Rgba32F,  ///< 32-bit float RGBA (feature and attribute maps)
  R32F,     ///< 32-bit float single channel
};

/// Number of channels of a format (4 or 1).
int channelCount(TextureFormat format);

/// A buffer object (vertex, index or uniform data), allocated with immutable-size storage on
/// upload.
class Buffer {
 public:
  Buffer() = default;
  ~Buffer();
  Buffer(Buffer&& other) noexcept;
  Buffer& operator=(Buffer&& other) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  /// Creates a buffer holding a copy of `bytes` (dynamic storage, so upload() may replace it).
  static Buffer create(std::span<const std::byte> bytes);
  /// Replaces the contents, reallocating when the size changes.
  void upload(std::span<const std::byte> bytes);

  /// Creates a buffer of `bytes` bytes with immutable storage mapped for writing for its whole
  /// life (persistent and coherent): the CPU writes vertex data straight into it, with no copy.
  /// The caller must not write while a draw reading it may still run (finish or read back first).
  static Buffer createMapped(std::size_t bytes);
  /// The mapping of a createMapped buffer (nullptr for others).
  std::byte* mapped() const { return mapped_; }

  std::uint32_t id() const { return id_; }
  std::size_t size() const { return size_; }
  explicit operator bool() const { return id_ != 0; }

 private:
  std::uint32_t id_ = 0;
  std::size_t size_ = 0;
  std::byte* mapped_ = nullptr;
};

/// Grows (on any thread) whenever a texture is created or uploaded to, or a framebuffer is bound
/// to render into: a UI frame whose draw data and this serial are the same as the last one
/// drawn shows the same picture and need not be drawn again.
std::uint64_t textureWriteSerial();

/// A 2D texture with one mip level, linear filtering and clamp-to-edge wrapping.
class Texture2D {
 public:
  Texture2D() = default;
  ~Texture2D();
  Texture2D(Texture2D&& other) noexcept;
  Texture2D& operator=(Texture2D&& other) noexcept;
  Texture2D(const Texture2D&) = delete;
  Texture2D& operator=(const Texture2D&) = delete;

  /// Allocates width × height texels of `format`, contents undefined. Throws InternalError on
  /// a non-positive size.
  static Texture2D create(int width, int height, TextureFormat format);
  /// Allocates a texture the size of `image` and uploads it (see upload()).
  static Texture2D fromImage(const Image& image, TextureFormat format);

  /// Uploads an image of the texture's size, top row to t = 0. Images with 1 channel fill
  /// RGB with the value and alpha with 1; 3 channels get alpha 1; 4 channels are copied. Rgba8
  /// textures clamp to [0,1] (no sRGB encoding). Throws InternalError on a size mismatch.
  void upload(const Image& image);
  /// Uploads RGBA8 texels (`w`·`h`·4 bytes, rows top first, tightly packed) into the rectangle
  /// of the texture whose top-left texel is (x, y) in image rows (row 0 at the top). Throws
  /// InternalError when the rectangle leaves the texture.
  void uploadRgba8(const std::uint8_t* rgba, int x, int y, int w, int h);

  std::uint32_t id() const { return id_; }
  int width() const { return width_; }
  int height() const { return height_; }
  TextureFormat format() const { return format_; }
  explicit operator bool() const { return id_ != 0; }

 private:
  std::uint32_t id_ = 0;
  int width_ = 0;
  int height_ = 0;
  TextureFormat format_ = TextureFormat::Rgba8;
};

/// A framebuffer object owning its colour attachments (textures, attachment i at
/// GL_COLOR_ATTACHMENT0 + i, all drawn to) and no depth buffer.
class Framebuffer {
 public:
  Framebuffer() = default;
  ~Framebuffer();
  Framebuffer(Framebuffer&& other) noexcept;
  Framebuffer& operator=(Framebuffer&& other) noexcept;
  Framebuffer(const Framebuffer&) = delete;
  Framebuffer& operator=(const Framebuffer&) = delete;

  /// Creates a complete framebuffer with one colour texture per entry of `formats`. Throws
  /// InternalError when the driver reports it incomplete or `formats` is empty.
  static Framebuffer create(int width, int height, std::vector<TextureFormat> formats);

  /// Binds for drawing and sets the viewport to the whole framebuffer.
  void bind() const;
  /// Reads colour attachment `index` as an Image (top row first, 4 channels, Rgba8 as [0,1]).
  Image read(int index = 0) const;

  const Texture2D& color(int index) const { return colors_.at(index); }
  int colorCount() const { return int(colors_.size()); }
  std::uint32_t id() const { return id_; }
  int width() const { return width_; }
  int height() const { return height_; }
  explicit operator bool() const { return id_ != 0; }

 private:
  std::uint32_t id_ = 0;
  int width_ = 0;
  int height_ = 0;
  std::vector<Texture2D> colors_;
};

/// Binds the default framebuffer (the window or the headless context's surface).
void bindDefaultFramebuffer(int width, int height);

/// Reads a width × height rectangle at the origin of a framebuffer as an RGBA float Image, top
/// row first: colour attachment `attachment` of a framebuffer object, or for `framebuffer` 0
/// the default framebuffer's back buffer (its only buffer when single-buffered, as OSMesa's).
Image readPixels(std::uint32_t framebuffer, int attachment, int width, int height);

/// A vertex array object recording attribute layouts and buffer bindings.
class VertexArray {
 public:
  VertexArray() = default;
  ~VertexArray();
  VertexArray(VertexArray&& other) noexcept;
  VertexArray& operator=(VertexArray&& other) noexcept;
  VertexArray(const VertexArray&) = delete;
  VertexArray& operator=(const VertexArray&) = delete;

  static VertexArray create();
  /// Feeds attribute `location` with `components` floats per vertex from `buffer`, starting at
  /// byte `offset` with `stride` bytes between vertices. The buffer must outlive its use here.
  void setFloatAttribute(int location, const Buffer& buffer, int components, int stride, std::size_t offset = 0);
  void bind() const;

  std::uint32_t id() const { return id_; }
  explicit operator bool() const { return id_ != 0; }

 private:
  std::uint32_t id_ = 0;
};

/// A fence in the GL command stream. Sync objects are shared between contexts of one share
/// group: a worker inserts a fence after uploading, the UI thread polls it before drawing.
class Fence {
 public:
  Fence() = default;
  ~Fence();
  Fence(Fence&& other) noexcept;
  Fence& operator=(Fence&& other) noexcept;
  Fence(const Fence&) = delete;
  Fence& operator=(const Fence&) = delete;

  /// Inserts a fence after the commands issued so far and flushes them, so that other contexts
  /// see it signal.
  static Fence insert();
  /// True once the GPU has executed every command before the fence. Never blocks.
  bool signalled() const;
  /// Waits at most `timeoutNs` nanoseconds; true when signalled.
  bool wait(std::uint64_t timeoutNs) const;

  explicit operator bool() const { return sync_ != nullptr; }

 private:
  void* sync_ = nullptr;  ///< GLsync
};

}  // namespace plume::gpu
