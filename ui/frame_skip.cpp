#include "ui/frame_skip.h"

#include <cstring>

#include <imgui.h>

#include "util/hash.h"

namespace plume::ui {
namespace {

/// A word at a time (the draw data of a frame is a few hundred kilobytes).
std::uint64_t hashWords(const void* data, std::size_t size, std::uint64_t h) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::size_t i = 0;
  for (; i + 8 <= size; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, p + i, 8);
    h = (h ^ w) * 0x100000001B3ull;
    h ^= h >> 29;
  }
  return hashBytes(p + i, size - i, h);
}

}  // namespace

std::uint64_t drawDataHash(const ImDrawData& d) {
  std::uint64_t h = hashValues({std::uint64_t(d.Valid), std::uint64_t(d.CmdListsCount)});
  const float view[6] = {d.DisplayPos.x, d.DisplayPos.y, d.DisplaySize.x, d.DisplaySize.y, d.FramebufferScale.x,
                         d.FramebufferScale.y};
  h = hashBytes(view, sizeof(view), h);
  for (int n = 0; n < d.CmdListsCount; ++n) {
    const ImDrawList& list = *d.CmdLists[n];
    h = hashWords(list.VtxBuffer.Data, std::size_t(list.VtxBuffer.Size) * sizeof(ImDrawVert), h);
    h = hashWords(list.IdxBuffer.Data, std::size_t(list.IdxBuffer.Size) * sizeof(ImDrawIdx), h);
    for (const ImDrawCmd& c : list.CmdBuffer) {
      const float clip[4] = {c.ClipRect.x, c.ClipRect.y, c.ClipRect.z, c.ClipRect.w};
      h = hashBytes(clip, sizeof(clip), h);
      h = hashValues({h, std::uint64_t(reinterpret_cast<std::uintptr_t>(c.TextureId)), std::uint64_t(c.VtxOffset),
                      std::uint64_t(c.IdxOffset), std::uint64_t(c.ElemCount),
                      std::uint64_t(reinterpret_cast<std::uintptr_t>(c.UserCallback))});
    }
  }
  return h;
}

bool FrameSkip::needsDraw(const ImDrawData& data, glm::ivec2 framebuffer, std::uint64_t textureSerial, bool force) {
  const std::uint64_t hash = drawDataHash(data);
  const bool same = valid_ && !force && hash == hash_ && textureSerial == textures_ && framebuffer == size_;
  valid_ = true;
  hash_ = hash;
  textures_ = textureSerial;
  size_ = framebuffer;
  ++(same ? skipped_ : drawn_);
  return !same;
}

}  // namespace plume::ui
