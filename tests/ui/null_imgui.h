#pragma once
// Dear ImGui with no window and no renderer, for the UI tests: a display size, a fixed time step
// and a built font atlas are all NewFrame needs.
#include <doctest/doctest.h>

#include <imgui.h>

namespace plume::test {

/// Dear ImGui with no window and no renderer: a display size, a fixed time step and a built
/// font atlas are all NewFrame needs.
class NullImGui {
 public:
  NullImGui() {
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.DisplaySize = ImVec2(1280, 800);
    io.DeltaTime = 1.0f / 60.0f;
    io.IniFilename = nullptr;
    unsigned char* pixels = nullptr;
    int w = 0, h = 0;
    io.Fonts->GetTexDataAsRGBA32(&pixels, &w, &h);
  }
  ~NullImGui() { ImGui::DestroyContext(); }
  NullImGui(const NullImGui&) = delete;
  NullImGui& operator=(const NullImGui&) = delete;

  template <typename Build>
  void frame(Build&& build) {
    ImGui::NewFrame();
    build();
    ImGui::Render();
    CHECK(ImGui::GetDrawData() != nullptr);
  }
};


}  // namespace plume::test
