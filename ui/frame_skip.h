#pragma once
/// Skipping UI frames that would show the same picture as the last one drawn.
///
/// Under llvmpipe every drawn frame is shaded on the CPU: a 1500 × 920 window with the canvas's
/// layers costs more than a core at 60 Hz, taken from the retrain, the previews and the timeline.
/// Most frames while the artist waits are identical to the last one, so the app builds every
/// frame (ImGui's state and the replay advance as usual) but draws and presents it only when its
/// picture can differ: the draw data (every vertex, index and command), the framebuffer's size or
/// a texture (gpu::textureWriteSerial()) changed, or a redraw is forced (a screenshot, the
/// window exposed again).
#include <cstdint>

#include <glm/vec2.hpp>

struct ImDrawData;

namespace plume::ui {

/// A hash of everything ImGui's renderer reads from the draw data.
std::uint64_t drawDataHash(const ImDrawData& data);

class FrameSkip {
 public:
  /// True when this frame must be drawn and presented; remembers it as the last one drawn.
  bool needsDraw(const ImDrawData& data, glm::ivec2 framebuffer, std::uint64_t textureSerial, bool force = false);
  /// The next frame is drawn whatever it holds (the window was exposed or resized).
  void invalidate() { valid_ = false; }
  std::uint64_t drawn() const { return drawn_; }
  std::uint64_t skipped() const { return skipped_; }

 private:
  bool valid_ = false;
  std::uint64_t hash_ = 0, textures_ = 0;
  glm::ivec2 size_{0, 0};
  std::uint64_t drawn_ = 0, skipped_ = 0;
};

}  // namespace plume::ui
